// The default rock shows its scene's strengths at the tunnel model's resolution (issue 15 item
// 3 and 7): virtual specimens of the default scene (damage model, random field) at dx = 0.5 m
// with the default strength factors (kDefaultRock..., ikspes-calibrate's table for this rock,
// the tensile factor fitted to the Brazilian disc), the calibration's twelve verification
// realisations (seeds 1002-1013). docs/CALIBRATION.md gives the figures: 152.5 MPa in
// compression, 14.66 MPa on the Brazilian disc, and 7.34 MPa in direct tension (reported,
// not a target: the weakest patch of the whole prism breaks first).
#include <gtest/gtest.h>

#include <string>

#include "ikspes/post/calibration.hpp"
#include "ikspes/scene.hpp"

namespace {

using Specimen = ikspes::calibration::Test;

double mean_peak(Specimen test) {
  const ikspes::Scene rock = ikspes::default_scene();
  EXPECT_DOUBLE_EQ(rock.heterogeneity.ucs_factor, ikspes::kDefaultRockUcsFactor);
  EXPECT_DOUBLE_EQ(rock.heterogeneity.tensile_factor, ikspes::kDefaultRockTensileFactor);
  double sum = 0.0;
  for (std::uint64_t seed = 1002; seed <= 1013; ++seed) {
    const auto sc = ikspes::calibration::specimen_scene(
        rock, test, 0.5, seed, rock.heterogeneity.ucs_factor, rock.heterogeneity.tensile_factor);
    sum += ikspes::calibration::run_specimen(sc, test, 1).peak;
  }
  return sum / 12.0;
}

// The tolerance (within 10 % of the scene's strength), and the documented figure within
// 3 %, so that a change of the model or of the factors shows.
TEST(DefaultRock, UniaxialPeakIsTheScenesUcsAtTheTunnelSpacing) {
  const double peak = mean_peak(Specimen::Compression);
  const double ucs = ikspes::default_scene().material.ucs;
  EXPECT_NEAR(peak / ucs, 1.0, 0.10) << peak;
  EXPECT_NEAR(peak / 152.5e6, 1.0, 0.03) << peak;
}

TEST(DefaultRock, BrazilianDiscShowsTheScenesTensileStrengthAtTheTunnelSpacing) {
  const double peak = mean_peak(Specimen::Brazilian);
  const double st = ikspes::default_scene().material.tensile_strength;
  EXPECT_NEAR(peak / st, 1.0, 0.10) << peak;
  EXPECT_NEAR(peak / 14.66e6, 1.0, 0.03) << peak;
}

// Direct tension is not the strength the rock is calibrated to: pinned at its figure, about
// half the Brazilian disc's.
TEST(DefaultRock, DirectTensionFindsTheWeakestPatch) {
  const double peak = mean_peak(Specimen::Tension);
  EXPECT_NEAR(peak / 7.34e6, 1.0, 0.03) << peak;
  EXPECT_LT(peak, 0.7 * ikspes::default_scene().material.tensile_strength) << peak;
}

}  // namespace
