// The calibration of a rock (ikspes-calibrate, docs/CALIBRATION.md "The damage model's rock"):
// virtual specimens of the scene's rock at the given particle spacings, loaded in uniaxial
// compression and in a tensile test (a Brazilian disc, or direct tension) between bonded
// platens, give the peak strengths the rock shows with its particle-level strengths as drawn;
// the factors that make the mean peaks the scene's material.ucs and tensile_strength go into a
// table (calibration.json) that a scene names as heterogeneity.calibration. A second set of
// specimens with the factors (other realisations, all three tests) verifies the calibration
// against the targets.
#pragma once

#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "ikspes/scene.hpp"

namespace ikspes::calibration {

enum class Test { Compression, Tension, Brazilian };
std::string to_string(Test t);

// The Brazilian disc's flats: 2 alpha = 20 degrees of arc (the flattened disc, Wang et al.
// 2004: from about 20 degrees on the split starts at the centre), loaded by bonded platens.
constexpr double kBrazilianFlatAngle = 20.0 * std::numbers::pi / 180.0;
// The indirect tensile strength sigma_t = k 2 P / (pi D) of a peak load P per unit thickness:
// k = (sin 2 alpha - alpha) / alpha, the tension at the centre of a disc loaded by a uniform
// pressure over the arcs 2 alpha (Hondros 1959); 0.9596 for 20 degrees.
double brazilian_factor();

// The specimen: W = max(10 m, 5 l) wide and 2 W high between platens 3 spacings (at least
// 1.5 m) thick, the bottom one fixed, the top one moving (down: compression; up: tension) at a
// strain rate that takes the specimen to a strain of 0.005 (tension 0.0008) in 57 P-wave
// transits of its height (ramped over 4 % of that); local damping 0.7. The Brazilian disc: a
// diameter of 2 W with flats of kBrazilianFlatAngle, the platens on the flats, loaded as the
// compression specimen (a diametral strain of 0.005 in 57 P-wave transits of the diameter);
// the lattice outside the disc is cut away by an excavation before the load. The rock's
// material, heterogeneity (seed `seed`), fracture model and kernel; factors as given.
Scene specimen_scene(const Scene& rock, Test test, double spacing, std::uint64_t seed,
                     double ucs_factor, double tensile_factor);

struct Run {
  Test test = Test::Compression;
  double spacing = 0.0;
  std::uint64_t seed = 0;
  bool calibrated = false;   // with the table's factors (a verification run)
  int fit = 0;               // 0 as drawn, k the k-th iteration, -1 the verification
  double peak = 0.0;         // [Pa], compression or tension positive; the disc: k 2 P / (pi D)
  double peak_strain = 0.0;  // [1]; the disc: the platens' approach over D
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
  // The tensile test whose mean peak the tensile factor is fitted to: the Brazilian disc (as a
  // lab's tensile strength usually is) or direct tension (the verification runs both).
  Test tension = Test::Brazilian;
  bool verify = false;  // no fit: verify the scene's own factors (heterogeneity.*_factor)
  // Also write every specimen's scene, as run, to OUT/scenes/ (TEST_dxS_seedK.json; fit passes
  // TEST_dxS_seedK_fitF.json), so that one specimen can be run again with `ikspes run`.
  bool scenes = false;
};

struct Result {
  double ucs_factor = 1.0, tensile_factor = 1.0;
  std::vector<Run> runs;
  bool targets_met = false;
};

// Calibrates `rock` and writes OUT/calibration.json (the table), calibration.csv (every run's
// curve), calibration.md (the report) and calibration.png (the curves); with options.scenes
// also OUT/scenes/*.json.
Result calibrate(const Scene& rock, const std::filesystem::path& out, const Options& options);

}  // namespace ikspes::calibration
