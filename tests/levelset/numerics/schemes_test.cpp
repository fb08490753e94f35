// Finite-difference kernels: exactness on polynomials and observed order on smooth data.
#include "levelset/numerics/schemes.h"
#include "levelset/base/error.h"
#include "levelset/numerics/time_integration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace levelset;
using namespace levelset::numerics;

namespace {

using Kernel = std::function<void(const double*, double, double&, double&)>;

/// max over sample points of |D^- - f'| and |D^+ - f'| for f sampled with spacing h.
double kernel_error(const Kernel& k, const std::function<double(double)>& f,
                    const std::function<double(double)>& df, double h) {
  double err = 0.0;
  for (double x0 : {0.1, 0.37, 0.8, 1.3}) {
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = f(x0 + (i - 3) * h);
    double dm, dp;
    k(v, 1.0 / h, dm, dp);
    err = std::max({err, std::abs(dm - df(x0)), std::abs(dp - df(x0))});
  }
  return err;
}

struct Case {
  const char* name;
  Kernel kernel;
  double order;
};

const Case kCases[] = {
    {"upwind1", [](const double* v, double ih, double& m, double& p) { upwind1_derivatives(v, ih, m, p); }, 1.0},
    {"eno2", [](const double* v, double ih, double& m, double& p) { eno2_derivatives(v, ih, m, p); }, 2.0},
    {"eno3", [](const double* v, double ih, double& m, double& p) { eno3_derivatives(v, ih, m, p); }, 3.0},
    {"weno5", [](const double* v, double ih, double& m, double& p) { weno5_derivatives(v, ih, m, p); }, 5.0},
};

} // namespace

TEST(Schemes, ObservedOrderOnASmoothFunction) {
  auto f = [](double x) { return std::sin(2 * x) + 0.3 * std::exp(x); };
  auto df = [](double x) { return 2 * std::cos(2 * x) + 0.3 * std::exp(x); };
  for (const Case& c : kCases) {
    const double e1 = kernel_error(c.kernel, f, df, 0.02), e2 = kernel_error(c.kernel, f, df, 0.01);
    const double order = std::log2(e1 / e2);
    EXPECT_GT(order, c.order - 0.3) << c.name << " e1=" << e1 << " e2=" << e2;
    EXPECT_LT(e2, 0.05) << c.name;
  }
}

TEST(Schemes, ExactOnPolynomialsOfTheirDegree) {
  // upwind1 exact for lines, ENO2 for parabolas, ENO3 for cubics.
  auto line = [](double x) { return 3 * x - 1; };
  auto parabola = [](double x) { return 2 * x * x - x + 4; };
  auto cubic = [](double x) { return x * x * x - 2 * x * x + 0.5 * x; };
  const double h = 0.1, x0 = 0.7;
  double v[7], dm, dp;
  for (int i = 0; i < 7; ++i) v[i] = line(x0 + (i - 3) * h);
  upwind1_derivatives(v, 1 / h, dm, dp);
  EXPECT_NEAR(dm, 3.0, 1e-12);
  EXPECT_NEAR(dp, 3.0, 1e-12);
  for (int i = 0; i < 7; ++i) v[i] = parabola(x0 + (i - 3) * h);
  eno2_derivatives(v, 1 / h, dm, dp);
  EXPECT_NEAR(dm, 4 * x0 - 1, 1e-11);
  EXPECT_NEAR(dp, 4 * x0 - 1, 1e-11);
  for (int i = 0; i < 7; ++i) v[i] = cubic(x0 + (i - 3) * h);
  eno3_derivatives(v, 1 / h, dm, dp);
  EXPECT_NEAR(dm, 3 * x0 * x0 - 4 * x0 + 0.5, 1e-11);
  EXPECT_NEAR(dp, 3 * x0 * x0 - 4 * x0 + 0.5, 1e-11);
}

TEST(Schemes, EnoAndWenoDoNotOscillateAtAKink) {
  // phi = |x| sampled around x = 0.05: the one-sided derivatives must stay within [-1, 1].
  const double h = 0.1;
  double v[7];
  for (int i = 0; i < 7; ++i) v[i] = std::abs(0.05 + (i - 3) * h);
  double dm, dp;
  eno3_derivatives(v, 1 / h, dm, dp);
  EXPECT_LE(std::abs(dm), 1.0 + 1e-12);
  EXPECT_LE(std::abs(dp), 1.0 + 1e-12);
  weno5_derivatives(v, 1 / h, dm, dp);
  EXPECT_LE(std::abs(dm), 1.05);
  EXPECT_LE(std::abs(dp), 1.05);
  // and on constant data (float): finite zeros, no 0/0
  float c[7] = {2, 2, 2, 2, 2, 2, 2}, fm, fp;
  weno5_derivatives(c, 10.0f, fm, fp);
  EXPECT_EQ(fm, 0.0f);
  EXPECT_EQ(fp, 0.0f);
}

TEST(Schemes, GodunovPicksTheUpwindSide) {
  // expanding front (F > 0) at a node with phi decreasing to the left, increasing to the right:
  // a local minimum; both one-sided slopes point away so |grad| = max(dm^+, dp^-) = 0.
  EXPECT_EQ(godunov_axis_sqr(true, -1.0, 1.0), 0.0);
  EXPECT_EQ(godunov_axis_sqr(false, -1.0, 1.0), 1.0);
  EXPECT_EQ(godunov_axis_sqr(true, 1.0, 1.0), 1.0);
  EXPECT_EQ(godunov_axis_sqr(true, 2.0, -3.0), 9.0);
  EXPECT_EQ(upwind_select(1.0, 0.2, 0.7), 0.2);
  EXPECT_EQ(upwind_select(-1.0, 0.2, 0.7), 0.7);
}

TEST(Schemes, CurvatureOfASphereAndACylinder) {
  // sphere of radius R: kappa = 2/R; cylinder: 1/R (mean curvature = sum of principal curvatures)
  const double R = 0.6, h = 0.01;
  auto box = [&](auto&& f, const double x, const double y, const double z, double* b) {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          b[(dz + 1) * 9 + (dy + 1) * 3 + dx + 1] = f(x + dx * h, y + dy * h, z + dz * h);
  };
  double b[27];
  box([&](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - R; }, 0.3, 0.4, 0.35, b);
  EXPECT_NEAR(box_curvature(b, 1 / h), 2 / std::sqrt(0.09 + 0.16 + 0.1225), 1e-3);
  box([&](double x, double y, double) { return std::sqrt(x * x + y * y) - R; }, 0.3, 0.4, 0.35, b);
  EXPECT_NEAR(box_curvature(b, 1 / h), 1 / 0.5, 1e-3);
}

TEST(Schemes, NamesRoundTrip) {
  for (SpatialScheme s : {SpatialScheme::Upwind1, SpatialScheme::Eno2, SpatialScheme::Eno3, SpatialScheme::Weno5})
    EXPECT_EQ(spatial_scheme_from_string(to_string(s)), s);
  EXPECT_THROW((void)spatial_scheme_from_string("eno4"), levelset::Error);
  for (TimeScheme s : {TimeScheme::Euler, TimeScheme::TvdRk2, TimeScheme::TvdRk3})
    EXPECT_EQ(time_scheme_from_string(to_string(s)), s);
  EXPECT_EQ(stage_count(TimeScheme::TvdRk3), 3);
  // TVD-RK weights are convex combinations
  for (TimeScheme s : {TimeScheme::Euler, TimeScheme::TvdRk2, TimeScheme::TvdRk3})
    for (int k = 0; k < stage_count(s); ++k) EXPECT_DOUBLE_EQ(rk_stage(s, k).alpha + rk_stage(s, k).beta, 1.0);
}
