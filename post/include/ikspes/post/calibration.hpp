// The calibration of a rock (ikspes-calibrate, docs/CALIBRATION.md "The damage model's rock"):
// virtual specimens of the scene's rock at the given particle spacings, loaded in uniaxial
// compression and in direct tension between bonded platens, give the peak strengths the rock
// shows with its particle-level strengths as drawn; the factors that make the mean peaks the
// scene's material.ucs and tensile_strength go into a table (calibration.json) that a scene
// names as heterogeneity.calibration. A second set of specimens with the factors (other
// realisations) verifies the calibration against the targets.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ikspes/scene.hpp"

namespace ikspes::calibration {

enum class Test { Compression, Tension };
std::string to_string(Test t);

// The specimen: W = max(10 m, 5 l) wide and 2 W high between platens 3 spacings (at least
// 1.5 m) thick, the bottom one fixed, the top one moving (down: compression; up: tension) at a
// strain rate that takes the specimen to a strain of 0.005 (tension 0.0008) in 57 P-wave
// transits of its height (ramped over 4 % of that); local damping 0.7. The rock's material,
// heterogeneity (seed `seed`), fracture model and kernel; factors as given.
Scene specimen_scene(const Scene& rock, Test test, double spacing, std::uint64_t seed,
                     double ucs_factor, double tensile_factor);

struct Run {
  Test test = Test::Compression;
  double spacing = 0.0;
  std::uint64_t seed = 0;
  bool calibrated = false;   // with the table's factors (a verification run)
  int fit = 0;               // 0 as drawn, k the k-th iteration, -1 the verification
  double peak = 0.0;         // [Pa], compression or tension positive
  double peak_strain = 0.0;  // [1]
  std::size_t particles = 0;
  double seconds = 0.0;                // wall time of the solver
  std::vector<double> strain, stress;  // the curve, one point per history row
};

// Runs one specimen (in this process, `threads` OpenMP threads; 0: the default).
Run run_specimen(const Scene& specimen, Test test, int threads);

struct Options {
  std::vector<double> spacings{0.5, 0.25};
  int seeds = 3;       // realisations per spacing and test (calibration; as many to verify)
  int iterations = 2;  // fixed-point iterations of the factors after the rock as drawn
  int threads = 0;     // of each specimen run
  bool plots = true;
};

struct Result {
  double ucs_factor = 1.0, tensile_factor = 1.0;
  std::vector<Run> runs;
  bool targets_met = false;
};

// Calibrates `rock` and writes OUT/calibration.json (the table), calibration.csv (every run's
// curve), calibration.md (the report) and calibration.png (the curves).
Result calibrate(const Scene& rock, const std::filesystem::path& out, const Options& options);

}  // namespace ikspes::calibration
