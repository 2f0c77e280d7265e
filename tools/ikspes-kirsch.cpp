// ikspes-kirsch: an elastic circular excavation (a run folder) against Kirsch (SPEC §7).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "cli.hpp"
#include "ikspes/atomic_file.hpp"
#include "ikspes/error.hpp"
#include "ikspes/io/vtk_files.hpp"
#include "ikspes/scene.hpp"
#include "kirsch.hpp"
#include "pipeline.hpp"
#include "python.hpp"

using namespace ikspes;
namespace fs = std::filesystem;

namespace {

struct FrameRow {
  std::string file, stage;
};

std::vector<FrameRow> read_frames(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open (not a finished run folder?)");
  std::vector<FrameRow> rows;
  std::string line;
  std::getline(in, line);
  for (int n = 2; std::getline(in, line); ++n) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != 5)
      throw InputError(file.string() + ":" + std::to_string(n) + ": expected 5 fields");
    rows.push_back({f[0], f[3]});
  }
  if (rows.empty()) throw InputError(file.string() + ": lists no frame");
  return rows;
}

double number(const std::string& opt, const std::string& v) {
  try {
    std::size_t used = 0;
    const double d = std::stod(v, &used);
    if (used == v.size()) return d;
  } catch (...) {
  }
  throw UsageError("--" + opt + ": expected a number, got '" + v + "'");
}

}  // namespace

int main(int argc, char** argv) {
  cli::Parser p("ikspes-kirsch",
                "compare an elastic excavation of a circular tunnel with Kirsch's solution",
                "RUN_DIR [-o DIR] [--max-l2 F] [--max-peak-error F] [--max-angle-error DEG]");
  p.positional("RUN_DIR", "a finished run folder (scene.json, frames.csv, frames/)", true)
      .option("output", 'o', "DIR", "where kirsch.csv and kirsch.json go (default RUN_DIR)")
      .option("max-l2", 0, "F", "largest L2 error of sigma_theta on [a, 3a] / |s1| (0.03)")
      .option("max-peak-error", 0, "F", "largest relative error of the wall hoop peak (0.05)")
      .option("max-angle-error", 0, "DEG", "largest error of the peak's angle (5)")
      .flag("no-plots", 0, "no PNG plots (they need Debian's python3-matplotlib)");
  p.example("ikspes run examples/kirsch.json -o k && ikspes-kirsch k --max-l2 0.1",
            "run the elastic validation scene, then compare; exit 0 if within the thresholds")
      .note(
          "Stresses are compared at the last frame, displacements since the frame written "
          "just before the last excavation began. Exit 0: within the thresholds; 1: not, or bad "
          "input.");

  return cli::run_tool("ikspes-kirsch", [&] {
    const cli::Args a = p.parse(argc, argv);
    const fs::path run = a.positional.front();
    const fs::path out = a.get("output").value_or(run.string());
    kirsch::Thresholds th;
    if (auto v = a.get("max-l2")) th.max_l2 = number("max-l2", *v);
    if (auto v = a.get("max-peak-error")) th.max_peak_error = number("max-peak-error", *v);
    if (auto v = a.get("max-angle-error")) th.max_angle_error = number("max-angle-error", *v);

    const Scene sc = load_scene(run / "scene.json");
    if (sc.tunnels.size() != 1 || sc.tunnels[0].shape != TunnelShape::Circular)
      throw InputError((run / "scene.json").string() +
                       ": tunnels: Kirsch needs exactly one circular tunnel");
    if (sc.solver.fracture)
      std::fprintf(stderr,
                   "ikspes-kirsch: warning: fracture was on in this run; Kirsch is "
                   "elastic\n");
    const auto frames = read_frames(run / "frames.csv");
    // The reference for displacements is the state just before the (last) excavation began:
    // the frame before that stage's first frame (for a sudden excavation the same positions as
    // its own frame; for a gradual one the start of the ramp).
    auto is_excavation = [&](const std::string& stage) {
      return std::any_of(sc.stages.begin(), sc.stages.end(), [&](const StageSpec& st) {
        return st.kind == StageKind::Excavate && st.name == stage;
      });
    };
    std::size_t first = frames.size();
    for (std::size_t k = frames.size(); k-- > 0;) {
      if (!is_excavation(frames[k].stage)) continue;
      first = k;
      while (first > 0 && frames[first - 1].stage == frames[k].stage) --first;
      break;
    }
    if (first == frames.size() || first == 0)
      throw InputError((run / "frames.csv").string() +
                       ": no frame before an excavate stage's frames");
    const std::string ref_file = frames[first - 1].file;
    const Particles ref = io::read_particles_vtu(run / ref_file);
    const Particles res = io::read_particles_vtu(run / frames.back().file);
    if (ref.size() != res.size())
      throw InputError(run.string() + ": the reference and final frames differ in size");

    kirsch::FarField f;
    f.sxx = -sc.in_situ.sxx, f.syy = -sc.in_situ.syy, f.sxy = -sc.in_situ.sxy;
    f.szz = -sc.in_situ.szz;
    f.shear_modulus = sc.material.shear_modulus();
    f.poisson_ratio = sc.material.poisson_ratio;
    const double radius = sc.tunnels[0].diameter / 2;
    const Vec2 c = sc.tunnels[0].center;
    const auto cmp = kirsch::compare(res, ref, f, radius, c.x, c.y, sc.discretisation.spacing,
                                     sc.discretisation.smoothing_length());
    bool pass = false;
    const std::string line = kirsch::verdict(cmp, th, &pass);

    nlohmann::ordered_json j;
    j["run"] = run.string();
    j["radius_m"] = radius;
    j["spacing_m"] = cmp.dx;
    auto ring_json = [](const kirsch::RingError& r) {
      return nlohmann::ordered_json{{"r_over_a", {r.r0, r.r1}},
                                    {"particles", r.particles},
                                    {"l2_srr", r.rr},
                                    {"l2_stt", r.tt},
                                    {"l2_srt", r.rt},
                                    {"l2_szz", r.zz},
                                    {"l2_ur", r.ur},
                                    {"l2_ut", r.ut}};
    };
    for (const auto& r : cmp.rings) j["rings"].push_back(ring_json(r));
    for (const auto& r : cmp.bands) j["bands"].push_back(ring_json(r));
    j["l2_stt_1_3"] = cmp.tt_l2_1_3;
    j["wall"] = {{"particles", cmp.wall_particles},
                 {"peak_pa", cmp.peak_sph},
                 {"peak_angle_deg", cmp.peak_angle_sph},
                 {"exact_peak_pa", cmp.peak_exact},
                 {"exact_peak_angle_deg", cmp.peak_angle_exact},
                 {"exact_wall_peak_pa", cmp.peak_wall},
                 {"exact_wall_peak_angle_deg", cmp.peak_angle_wall},
                 {"convergence_m", cmp.convergence_sph},
                 {"exact_convergence_m", cmp.convergence_exact}};
    const auto pr = kirsch::principal(f);
    j["far_field_pa"] = {{"sxx", f.sxx}, {"syy", f.syy}, {"sxy", f.sxy}, {"szz", f.szz}};
    j["far_field_principal"] = {{"sigma1_pa", pr[0]},
                                {"sigma3_pa", pr[1]},
                                {"sigma1_angle_deg", pr[2] * 180.0 / std::numbers::pi}};
    j["verdict"] = line;
    j["pass"] = pass;
    std::error_code ec;
    fs::create_directories(out, ec);
    write_text_file(out / "kirsch.csv", kirsch::particle_csv(res, ref, f, radius, c.x, c.y));
    write_text_file(out / "kirsch.json", j.dump(2) + "\n");

    std::printf("Kirsch comparison of %s (a = %g m, dx = %g m)\n", run.c_str(), radius, cmp.dx);
    std::printf(
        "  ring r/a     particles  srr     stt     srt     szz     ur      ut   "
        "(rms error: stresses / |s1|, displacements / max |u_r| at the wall)\n");
    for (const auto& r : cmp.rings)
      std::printf("  [%.1f, %.1f)  %9zu  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%\n",
                  r.r0, r.r1, r.particles, 100 * r.rr, 100 * r.tt, 100 * r.rt, 100 * r.zz,
                  100 * r.ur, 100 * r.ut);
    for (const auto& r : cmp.bands)
      std::printf(
          "  band [%.3f, %.3f)  %5zu  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%  %5.2f%%%s\n",
          r.r0, r.r1, r.particles, 100 * r.rr, 100 * r.tt, 100 * r.rt, 100 * r.zz, 100 * r.ur,
          100 * r.ut, &r == &cmp.bands.front() ? "  (the surface: r < a + 2h)" : "");
    std::printf("  wall convergence (first ring, outward): SPH %.4g mm, exact %.4g mm\n",
                1e3 * cmp.convergence_sph, 1e3 * cmp.convergence_exact);
    std::printf("Wrote %s and %s\n", (out / "kirsch.csv").c_str(), (out / "kirsch.json").c_str());
    if (!a.has("no-plots")) {
      const std::string py = python::interpreter();
      if (!python::have_matplotlib(py))
        throw InputError("matplotlib not found by " + py +
                         " (Debian: apt-get install python3-matplotlib); pass --no-plots");
      const fs::path script = python::find_script("kirsch_plots.py", "IKSPES_KIRSCH_PLOTS");
      const fs::path wall = out / "kirsch_wall.png", radial = out / "kirsch_radial.png";
      const fs::path wt = temporary_path_for(wall), rt = temporary_path_for(radial);
      const int rc = python::run({py, script.string(), (out / "kirsch.csv").string(),
                                  (out / "kirsch.json").string(), wt.string(), rt.string()},
                                 false);
      if (rc != 0) {
        fs::remove(wt, ec), fs::remove(rt, ec);
        throw InputError(script.string() + ": the plot script failed (exit " + std::to_string(rc) +
                         ")");
      }
      fs::rename(wt, wall);
      fs::rename(rt, radial);
      std::printf("Wrote %s and %s\n", wall.c_str(), radial.c_str());
    }
    std::printf("%s\n", line.c_str());
    return pass ? cli::kExitOk : cli::kExitFailure;
  });
}
