// ikspes-report: a finished run folder to its report (report.md, report.json, PNG plots).
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "ikspes/error.hpp"
#include "ikspes/post/report.hpp"
#include "pipeline.hpp"

using namespace ikspes;

int main(int argc, char** argv) {
  cli::Parser p("ikspes-report",
                "a run folder to its report: failures by mode and against the step, the damage "
                "in physical units (failed and damaged areas in m^2, the energy dissipated in "
                "J/m), damage zone depth per clock direction, deepest damage against the "
                "in-situ principal stresses, wall convergence, run statistics",
                "RUN_DIR [-o DIR] [options]");
  p.positional("RUN_DIR", "a finished run folder (ikspes run / ikspes-solve)", true)
      .option("output", 'o', "DIR",
              "write report.md, report.json, failures.png, damage_rose.png here (default: "
              "RUN_DIR)")
      .flag("no-plots", 0, "skip the PNG plots (no matplotlib needed)")
      .option("fissure-hops", 0, "N",
              "a chain of damage may cross at most N consecutive fissure particles (default 2; "
              "0: fissures block chains)");
  p.option("link-factor", 0, "F",
           "damage is linked below F * dx (default 1.5: nearest lattice neighbours; 2.5 also "
           "bridges one intact particle)");
  p.note(
      "Damage is the failed particles (tensile or shear) outside the openings. The damage zone of "
      "a tunnel is the damage linked to its opening through failed particles closer than 1.5 dx; "
      "depth is the distance from the tunnel outline; other damage is reported as clusters near "
      "fissures or isolated. With the damage model, the damaged zone (damage D > 0 or failed, "
      "linked the same way) has its own area and depth per clock direction (docs/REPORT.md). "
      "Plots use /usr/bin/python3 with matplotlib "
      "($IKSPES_PYTHON overrides the interpreter).");
  p.example("ikspes-report out", "out/report.md, out/report.json and the plots");

  return cli::run_tool("ikspes-report", [&] {
    const cli::Args a = p.parse(argc, argv);
    if (a.positional.size() != 1) throw UsageError("expected one RUN_DIR");
    const std::filesystem::path run = a.positional.front();
    const std::filesystem::path out = a.get("output").value_or(run.string());
    report::Options o;
    if (a.has("no-plots")) o.plots = report::Plots::None;
    if (auto h = a.get("fissure-hops")) {
      char* end = nullptr;
      const long v = std::strtol(h->c_str(), &end, 10);
      if (h->empty() || *end != '\0' || v < 0 || v > 1000)
        throw UsageError("--fissure-hops: expected a count from 0 to 1000, got '" + *h + "'");
      o.fissure_hops = static_cast<int>(v);
    }
    if (auto f = a.get("link-factor")) {
      char* end = nullptr;
      const double v = std::strtod(f->c_str(), &end);
      if (f->empty() || *end != '\0' || !(v >= 1.0 && v <= 10.0))
        throw UsageError("--link-factor: expected a number from 1 to 10, got '" + *f + "'");
      o.link_factor = v;
    }
    pipeline::check_output_dir(out);
    report::Report r = report::analyse_run(run, o);
    const auto files = report::write_report(r, out, o);
    std::cout << report::brief(r);
    for (const auto& n : r.notes) std::cout << "  note: " << n << "\n";
    pipeline::print_written(files);
    return cli::kExitOk;
  });
}
