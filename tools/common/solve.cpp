#include "solve.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "ikspes/atomic_file.hpp"
#include "ikspes/io/run_writer.hpp"

namespace ikspes::pipeline {

namespace fs = std::filesystem;

namespace {

const char* kind_name(StageKind k) {
  return k == StageKind::Balance ? "balance" : k == StageKind::Excavate ? "excavate" : "run";
}

std::string summary_json(const Scene& scene, const Solved& s) {
  nlohmann::ordered_json j;
  j["scene"] = scene.source;
  j["particles"] = s.particles;
  j["steps"] = s.steps;
  j["wall_time_s"] = s.seconds;
  j["steps_per_second"] = s.seconds > 0 ? double(s.steps) / s.seconds : 0.0;
  j["particle_steps_per_second"] =
      s.seconds > 0 ? double(s.steps) * double(s.particles) / s.seconds : 0.0;
  j["threads"] = s.threads;
  j["failures"] = {{"tensile", s.tensile}, {"shear", s.shear}, {"total", s.tensile + s.shear}};
  auto& stages = j["stages"] = nlohmann::ordered_json::array();
  for (const auto& r : s.stages) {
    nlohmann::ordered_json st;
    st["name"] = r.name;
    st["kind"] = kind_name(r.kind);
    st["first_step"] = r.first_step;
    st["steps"] = r.steps;
    if (r.kind == StageKind::Balance) st["stopped_early"] = r.stopped_early;
    if (r.kind == StageKind::Excavate) st["excavated_particles"] = r.excavated;
    st["wall_time_s"] = r.seconds;
    st["failures"] = {{"tensile", r.tensile}, {"shear", r.shear}};
    st["wall_convergence_m"] = r.convergence;
    if (!r.ground_reaction.empty()) {
      auto& g = st["ground_reaction"] = nlohmann::ordered_json::array();
      for (const auto& [p, u] : r.ground_reaction)
        g.push_back({{"support_pressure_pa", p}, {"convergence_m", u}});
    }
    stages.push_back(st);
  }
  return j.dump(2) + "\n";
}

}  // namespace

Solved solve(const Scene& scene, Particles particles, const fs::path& dir) {
  std::vector<Field> fields;
  for (const auto& name : scene.output.fields)
    if (auto f = find_field(name)) fields.push_back(*f);
  std::vector<std::string> regions;
  for (const auto& b : scene.boundaries) regions.push_back(b.name);
  io::RunWriter writer(dir, fields, regions);
  Solver solver(scene, std::move(particles));
  Solved out;
  out.particles = solver.particles().size();
  out.threads = omp_get_max_threads();
  const bool tty = cli::stdout_is_terminal();
  const auto t0 = std::chrono::steady_clock::now();

  SolverHooks hooks;
  hooks.frame = [&](const std::string& stage) {
    writer.frame(solver.particles(), solver.step_count(), solver.time(), stage);
  };
  hooks.history = [&](const HistoryRow& r) { writer.history(r); };
  if (tty) {
    auto stage_t0 = std::chrono::steady_clock::now();
    const StageSpec* current = nullptr;
    hooks.progress = [&, stage_t0](const Progress& p) mutable {
      if (p.stage != current) current = p.stage, stage_t0 = std::chrono::steady_clock::now();
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_t0).count();
      const double eta =
          p.stage_step > 0 ? el * double(p.stage_steps - p.stage_step) / double(p.stage_step) : 0.0;
      std::printf(
          "\r  %-12s step %7ld/%-7ld t = %.4g s  ETA %5.0f s  failures %zu tensile %zu "
          "shear   ",
          p.stage->name.c_str(), p.stage_step, p.stage_steps, p.time, eta, p.tensile, p.shear);
      std::fflush(stdout);
    };
    hooks.stage_end = [](const StageResult&) { std::printf("\n"); };
  }
  out.stages = solver.run(hooks);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.steps = solver.step_count();
  out.tensile = solver.tensile_failures();
  out.shear = solver.shear_failures();
  write_text_file(dir / "summary.json", summary_json(scene, out));
  return out;
}

void print_solved(const Solved& s, const fs::path& dir) {
  std::printf("Solved %zu particles, %ld steps in %.1f s (%.3g particle-steps/s, %d threads)\n",
              s.particles, s.steps, s.seconds,
              s.seconds > 0 ? double(s.steps) * double(s.particles) / s.seconds : 0.0, s.threads);
  for (const auto& r : s.stages) {
    std::printf("  %-12s %-8s %7ld steps%s  failures: %zu tensile, %zu shear", r.name.c_str(),
                kind_name(r.kind), r.steps,
                r.kind == StageKind::Balance && r.stopped_early ? " (at rest early)" : "",
                r.tensile, r.shear);
    if (r.kind == StageKind::Excavate) std::printf(", %zu particles excavated", r.excavated);
    std::printf("\n");
  }
  std::printf("Failures at the end: %zu tensile, %zu shear, %zu in all\n", s.tensile, s.shear,
              s.tensile + s.shear);
  std::printf("Wrote %s/{result.pvd,frames/,history.csv,summary.json}\n", dir.string().c_str());
}

}  // namespace ikspes::pipeline
