// Running the solver on a run folder: frames, result.pvd, history.csv and, for a finished run,
// summary.json. Shared by ikspes-solve and the driver.
#pragma once

#include <filesystem>
#include <vector>

#include "ikspes/particles.hpp"
#include "ikspes/scene.hpp"
#include "ikspes/solver.hpp"

namespace ikspes::pipeline {

struct Solved {
  std::vector<StageResult> stages;
  double seconds = 0.0;
  long steps = 0;
  std::size_t particles = 0, tensile = 0, shear = 0;
  int threads = 1;
};

// Runs every stage of the scene from `particles`, writing into dir. Progress goes to stdout
// when it is a terminal. On a blow-up the last state is written as a frame, then BlowUpError.
Solved solve(const Scene& scene, Particles particles, const std::filesystem::path& dir);

void print_solved(const Solved& s, const std::filesystem::path& dir);

}  // namespace ikspes::pipeline
