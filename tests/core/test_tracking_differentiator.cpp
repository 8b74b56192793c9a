#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "grindforce/core/random.hpp"
#include "grindforce/core/tracking_differentiator.hpp"
#include "support/property.hpp"

namespace grindforce {
namespace {

TrackingDifferentiator make_ntd(double r, double h = 0.01, double ts = 0.001) {
  TrackingDifferentiator ntd;
  ntd.configure(TrackingDifferentiatorParams{r, h, ts});
  return ntd;
}

// the reference values of the issue: constant input 3, ts = 1 ms, h = 0.01
TEST(TrackingDifferentiator, MatchesReferenceValuesR500) {
  TrackingDifferentiator ntd = make_ntd(500.0);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(ntd.update(3.0), Status::ok);
  EXPECT_NEAR(ntd.reference(), 2.155972030, 1e-9);
  EXPECT_NEAR(ntd.reference_rate(), 26.110442180, 1e-9);
}

TEST(TrackingDifferentiator, MatchesReferenceValuesR100) {
  TrackingDifferentiator ntd = make_ntd(100.0);
  for (int k = 0; k < 200; ++k) ntd.update(3.0);
  EXPECT_NEAR(ntd.reference(), 1.901910920, 1e-9);
}

// |fhan| <= r for arbitrary states, parameters and inputs
TEST(TrackingDifferentiator, FhanIsBoundedByR) {
  RandomEngine rng(20231);
  for (int i = 0; i < grindforce::test::property_cases(100000); ++i) {
    const double r = 1.0 + 1000.0 * uniform_open01(rng);
    const double h = 0.001 + 0.05 * uniform_open01(rng);
    const double x1 = 200.0 * (uniform_open01(rng) - 0.5);
    const double x2 = 2000.0 * (uniform_open01(rng) - 0.5);
    const double fh = fhan(x1, x2, r, h);
    ASSERT_TRUE(std::isfinite(fh));
    ASSERT_LE(std::abs(fh), r * (1.0 + 1e-12)) << "x1=" << x1 << " x2=" << x2 << " r=" << r << " h=" << h;
  }
}

TEST(TrackingDifferentiator, StepUpdatesStayBoundedOnRandomInputs) {
  TrackingDifferentiator ntd = make_ntd(300.0);
  RandomEngine rng(7);
  for (int k = 0; k < 20000; ++k) {
    ntd.update(20.0 * (uniform_open01(rng) - 0.5));
    ASSERT_LE(std::abs(ntd.state().fh), 300.0 * (1.0 + 1e-12));
  }
}

// a step reaches 99 % of its size in about 2*sqrt(A/r) (plus a few h in the linear layer), never overshooting
TEST(TrackingDifferentiator, StepHasNoOvershootAndTakesAboutTwoRootAOverR) {
  for (const double r : {100.0, 500.0, 2000.0}) {
    for (const double a : {1.0, 5.0, -3.0}) {
      TrackingDifferentiator ntd = make_ntd(r);
      double peak = 0.0;
      int reached = -1;
      for (int k = 0; k < 5000; ++k) {
        ntd.update(a);
        peak = a > 0 ? std::max(peak, ntd.reference()) : std::min(peak, ntd.reference());
        if (reached < 0 && std::abs(ntd.reference() - a) < 1e-2 * std::abs(a)) reached = k;
      }
      EXPECT_LE((peak - a) / a, 1e-9) << "r=" << r << " A=" << a;
      const double expected = 2.0 * std::sqrt(std::abs(a) / r);
      ASSERT_GE(reached, 0);
      EXPECT_NEAR(reached * 0.001, expected, 0.2 * expected + 3 * 0.01) << "r=" << r << " A=" << a;
      EXPECT_NEAR(ntd.reference(), a, 1e-9);
    }
  }
}

// a constant input equal to the state is tracked exactly
TEST(TrackingDifferentiator, TracksConstantExactly) {
  TrackingDifferentiator ntd = make_ntd(100.0);
  ntd.reset(4.0);
  for (int k = 0; k < 1000; ++k) ntd.update(4.0);
  EXPECT_EQ(ntd.reference(), 4.0);
  EXPECT_EQ(ntd.reference_rate(), 0.0);
}

TEST(TrackingDifferentiator, NonFiniteInputLeavesStateUnchanged) {
  TrackingDifferentiator ntd = make_ntd(100.0);
  for (int k = 0; k < 50; ++k) ntd.update(5.0);
  const auto before = ntd.state();
  EXPECT_EQ(ntd.update(std::nan("")), Status::non_finite_input);
  EXPECT_EQ(ntd.update(INFINITY), Status::non_finite_input);
  EXPECT_EQ(ntd.state().x1, before.x1);
  EXPECT_EQ(ntd.state().x2, before.x2);
}

TEST(TrackingDifferentiator, ValidateNamesFieldValueAndRange) {
  auto message = [](TrackingDifferentiatorParams p) {
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({100.0, 0.01, 0.001}), "");
  const std::string r = message({-1.0, 0.01, 0.001});
  EXPECT_NE(r.find("TrackingDifferentiatorParams.r = -1"), std::string::npos) << r;
  EXPECT_NE(r.find("r > 0"), std::string::npos) << r;
  const std::string h = message({100.0, 0.0005, 0.001});
  EXPECT_NE(h.find("h = 0.0005"), std::string::npos) << h;
  EXPECT_NE(h.find("h >= 0.001"), std::string::npos) << h;
  EXPECT_NE(message({100.0, 0.01, 0.0}).find("ts"), std::string::npos);
  EXPECT_NE(message({std::nan(""), 0.01, 0.001}).find("nan"), std::string::npos);
}

}  // namespace
}  // namespace grindforce
