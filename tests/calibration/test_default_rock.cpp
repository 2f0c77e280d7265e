// The default rock shows its scene's strengths at the tunnel model's resolution (issue 15 item
// 3 and 7): virtual specimens of the default scene (damage model, random field) at dx = 0.5 m
// with the default strength factors (kDefaultRock..., ikspes-calibrate's table for this rock,
// with the accurate defaults: wall layers, the bounded kernel correction), the calibration's
// twelve verification realisations (seeds 1002-1013). docs/CALIBRATION.md gives the figures:
// 158.4 MPa in compression and 14.4 MPa in tension.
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
  EXPECT_NEAR(peak / 158.4e6, 1.0, 0.03) << peak;
}

TEST(DefaultRock, TensilePeakIsTheScenesTensileStrengthAtTheTunnelSpacing) {
  const double peak = mean_peak(Specimen::Tension);
  const double st = ikspes::default_scene().material.tensile_strength;
  EXPECT_NEAR(peak / st, 1.0, 0.10) << peak;
  EXPECT_NEAR(peak / 14.4e6, 1.0, 0.03) << peak;
}

}  // namespace
