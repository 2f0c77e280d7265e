// ikspes-uniaxial: the uniaxial compression test of a run folder (a specimen between a moving
// loading platen and a fixed one): the stress-strain curve, peak strength, moduli and failures.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "ikspes/atomic_file.hpp"
#include "ikspes/error.hpp"
#include "ikspes/io/vtk_files.hpp"
#include "ikspes/scene.hpp"
#include "python.hpp"
#include "specimen.hpp"

using namespace ikspes;
namespace fs = std::filesystem;

namespace {

// The last frame of frames.csv (file,step,time,stage,in_pvd), relative to the run folder.
fs::path last_frame(const fs::path& run) {
  const fs::path index = run / "frames.csv";
  std::ifstream in(index);
  if (!in) throw InputError(index.string() + ": cannot open (not a finished run folder?)");
  std::string line, last;
  std::getline(in, line);
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.empty()) throw InputError(index.string() + ": lists no frame");
  return last.substr(0, last.find(','));
}

// The failure pattern of the last frame: x,y,mode (0 intact, 1 tensile, 2 shear, 3 platen).
std::string pattern_csv(const Particles& p) {
  std::ostringstream s;
  s << "x,y,mode\n";
  const auto x = p.real(Field::Position, 0), y = p.real(Field::Position, 1);
  const auto mode = p.uint8(Field::FailureMode);
  char line[96];
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int m = p.state(i) == ParticleState::Boundary ? 3 : mode[i];
    std::snprintf(line, sizeof line, "%.9g,%.9g,%d\n", x[i], y[i], m);
    s << line;
  }
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  cli::Parser p("ikspes-uniaxial",
                "the stress-strain curve of a uniaxial compression run: peak strength, elastic "
                "modulus, failure counts",
                "RUN_DIR [-o DIR] [--platen NAME] [--base NAME] [--no-plots]");
  p.positional("RUN_DIR", "a run folder (scene.json, history.csv) of a specimen between platens",
               true)
      .option("output", 'o', "DIR",
              "where uniaxial.csv, uniaxial.json, uniaxial_pattern.csv, uniaxial.png go (RUN_DIR)")
      .option("platen", 0, "NAME", "the moving loading platen's boundary name (top)")
      .option("base", 0, "NAME", "the fixed platen's boundary name (bottom)")
      .flag("no-plots", 0, "no PNG plot (it needs Debian's python3-matplotlib)");
  p.example("ikspes run examples/article/uniaxial.json -o u && ikspes-uniaxial u",
            "run the calibration scene, then post-process it")
      .note(
          "Stress = the platen's reaction (history.csv <platen>_fy, N/m) / the specimen width, "
          "compression positive; strain = the platens' approach (<base>_uy - <platen>_uy) / the "
          "specimen height between them. Tangent modulus: least squares over 10-50 % of the peak "
          "on the rising branch; secant modulus at 50 % of the peak.");

  return cli::run_tool("ikspes-uniaxial", [&] {
    const cli::Args a = p.parse(argc, argv);
    const fs::path run = a.positional.front();
    const fs::path out = a.get("output").value_or(run.string());
    const std::string platen = a.get("platen").value_or("top");
    const std::string base = a.get("base").value_or("bottom");
    const Scene sc = load_scene(run / "scene.json");
    const auto r = specimen::analyse_uniaxial(sc, run / "history.csv", platen, base);
    if (r.curve.size() < 3)
      throw InputError((run / "history.csv").string() + ": fewer than 3 rows: not a loading run");

    std::error_code ec;
    fs::create_directories(out, ec);
    specimen::write_stress_strain_csv(out / "uniaxial.csv", r);
    const fs::path frame = last_frame(run);
    write_text_file(out / "uniaxial_pattern.csv", pattern_csv(io::read_particles_vtu(run / frame)));
    const double e_ps =
        sc.material.youngs_modulus / (1.0 - sc.material.poisson_ratio * sc.material.poisson_ratio);
    nlohmann::ordered_json j;
    j["run"] = run.string();
    j["width_m"] = r.width;
    j["height_m"] = r.height;
    j["peak_stress_pa"] = r.peak_stress;
    j["peak_strain"] = r.peak_strain;
    j["tangent_modulus_pa"] = r.tangent_modulus;
    j["tangent_range_of_peak"] = {r.fit_lo, r.fit_hi};
    j["secant_modulus_pa"] = r.secant_modulus;
    j["plane_strain_modulus_pa"] = e_ps;
    j["ucs_pa"] = sc.material.ucs;
    j["ucs_is"] = sc.heterogeneity.ucs_is == WeibullParameter::Scale ? "scale" : "mean";
    j["weibull_modulus"] = sc.heterogeneity.enabled ? sc.heterogeneity.weibull_modulus : 0.0;
    j["peak_over_ucs"] = r.peak_stress / sc.material.ucs;
    j["failures_at_peak"] = {{"tensile", r.tensile_at_peak}, {"shear", r.shear_at_peak}};
    j["failures_final"] = {{"tensile", r.tensile}, {"shear", r.shear}};
    j["softened_after_peak"] = r.softened;
    j["pattern_frame"] = frame.generic_string();
    write_text_file(out / "uniaxial.json", j.dump(2) + "\n");

    std::printf("Uniaxial compression of %s: specimen %g mm x %g mm, %zu rows\n", run.c_str(),
                1e3 * r.width, 1e3 * r.height, r.curve.size());
    std::printf("  peak stress %.4g MPa at strain %.4g (%.3f of material.ucs = %.4g MPa, %s)\n",
                1e-6 * r.peak_stress, r.peak_strain, r.peak_stress / sc.material.ucs,
                1e-6 * sc.material.ucs, j["ucs_is"].get<std::string>().c_str());
    std::printf(
        "  tangent modulus (10-50 %% of peak) %.4g GPa, secant at 50 %% %.4g GPa; "
        "plane strain E/(1-nu^2) = %.4g GPa\n",
        1e-9 * r.tangent_modulus, 1e-9 * r.secant_modulus, 1e-9 * e_ps);
    std::printf(
        "  failures at the peak: %zu tensile, %zu shear; at the end: %zu tensile, %zu "
        "shear%s\n",
        r.tensile_at_peak, r.shear_at_peak, r.tensile, r.shear,
        r.softened ? "; the stress fell below 80 % of the peak after it" : "");
    std::printf("Wrote %s, %s and %s (failure pattern of %s)\n", (out / "uniaxial.csv").c_str(),
                (out / "uniaxial.json").c_str(), (out / "uniaxial_pattern.csv").c_str(),
                frame.c_str());
    if (!a.has("no-plots")) {
      const std::string py = python::interpreter();
      if (!python::have_matplotlib(py))
        throw InputError("matplotlib not found by " + py +
                         " (Debian: apt-get install python3-matplotlib); pass --no-plots");
      const fs::path script = python::find_script("uniaxial_plot.py", "IKSPES_UNIAXIAL_PLOT");
      const fs::path png = out / "uniaxial.png", tmp = temporary_path_for(png);
      const int rc = python::run(
          {py, script.string(), (out / "uniaxial.csv").string(), (out / "uniaxial.json").string(),
           (out / "uniaxial_pattern.csv").string(), tmp.string()},
          false);
      if (rc != 0) {
        fs::remove(tmp, ec);
        throw InputError(script.string() + ": the plot script failed (exit " + std::to_string(rc) +
                         ")");
      }
      fs::rename(tmp, png);
      std::printf("Wrote %s\n", png.c_str());
    }
    return cli::kExitOk;
  });
}
