// Kernels: iso radius, Lipschitz constants and derivative, against analytic values.
#include <gtest/gtest.h>

#include "field_math.h"

using namespace blot::blobtree;

TEST(Kernel, WyvillIsoRadiusMatchesDesign) {
  // DESIGN.md: an isolated point primitive's surface is at 0.4542 R.
  EXPECT_NEAR(kernelIsoRadius(Kernel::Wyvill), 0.4542, 1e-4);
  double dg;
  double t = kernelIsoRadius(Kernel::Wyvill);
  EXPECT_NEAR(detail::wyvillKernel(t * t, dg), 0.5, 1e-12);
}

TEST(Kernel, SoftObjectIsHalfAtHalfRadius) {
  double dg;
  EXPECT_NEAR(detail::softKernel(0.25, dg), 0.5, 1e-12);
  EXPECT_NEAR(kernelIsoRadius(Kernel::SoftObject), 0.5, 0);
}

TEST(Kernel, EndpointsAndCompactSupport) {
  for (Kernel k : {Kernel::Wyvill, Kernel::SoftObject}) {
    double dg;
    EXPECT_DOUBLE_EQ(detail::kernel(k, 0.0, dg), 1.0);
    EXPECT_NEAR(detail::kernel(k, 1.0, dg), 0.0, 1e-12);
    EXPECT_NEAR(dg, 0.0, 1e-12);  // C1 at the support boundary
    EXPECT_EQ(detail::kernel(k, 1.5, dg), 0.0);
    EXPECT_EQ(dg, 0.0);
  }
}

TEST(Kernel, DerivativeMatchesDifferences) {
  for (Kernel k : {Kernel::Wyvill, Kernel::SoftObject}) {
    for (double t2 = 0.01; t2 < 0.99; t2 += 0.07) {
      double dg, d0, d1;
      detail::kernel(k, t2, dg);
      double h = 1e-6;
      double num = (detail::kernel(k, t2 + h, d0) - detail::kernel(k, t2 - h, d1)) / (2 * h);
      EXPECT_NEAR(dg, num, 1e-6) << "t2=" << t2;
    }
  }
}

TEST(Kernel, LipschitzConstantIsMaxSlope) {
  // max over t of |dg/dt| = |2 t dg/d(t^2)|, sampled finely, is below the constant and close.
  for (Kernel k : {Kernel::Wyvill, Kernel::SoftObject}) {
    double best = 0;
    for (int i = 1; i < 100000; ++i) {
      double t = i / 100000.0, dg;
      detail::kernel(k, t * t, dg);
      best = std::max(best, std::abs(2 * t * dg));
    }
    EXPECT_LE(best, kernelLipschitz(k));
    EXPECT_GT(best, kernelLipschitz(k) - 1e-3);
  }
}
