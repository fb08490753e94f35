// Reinitialisation: a distorted SDF becomes a distance function (| |grad phi| - 1 | small
// in the band) while the zero level set stays within a fraction of a voxel.
#include "support/test_grids.h"
#include "levelset/base/error.h"
#include "support/analytic_shapes.h"
#include "levelset/numerics/diagnostics.h"
#include "levelset/numerics/reinitialize.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace levelset;
using namespace levelset::numerics;
using namespace levelset::testing;
using levelset::test::centred_grid;

namespace {

/// A sphere's SDF multiplied by a smooth positive factor in [0.5, 1.7]: same zero set,
/// |grad phi| far from 1.
class DistortedSphere final : public SdfSource {
public:
  DistortedSphere(double radius, double h) : sphere_(Vec3(0.0), radius, h) {}
  [[nodiscard]] const std::vector<Vec3>& seed_points() const override { return sphere_.seed_points(); }
  [[nodiscard]] double signed_distance(const Vec3& p) const override {
    const double factor = 1.1 + 0.6 * std::sin(3 * p.x + 1) * std::cos(2 * p.y - 0.5 * p.z);
    return sphere_.distance(p) * factor;
  }

private:
  SphereShape sphere_;
};

struct Outcome {
  GradientError before, after;
  double displacement; ///< max | |x| - R | over the zero crossings after, in voxels
};

template <typename Real>
Outcome reinit_distorted(const ReinitOptions& options, double h = 1.0 / 32, double half_width = 4.0) {
  const double R = 0.55;
  const DistortedSphere source(R, h);
  auto phi = LevelSetT<Real>::from_source(centred_grid(h, 0.8), half_width, source);
  Outcome o;
  const double within = (half_width - 1.5) * h;
  o.before = gradient_error(phi, within);
  reinitialize(phi, options);
  o.after = gradient_error(phi, within);
  const RadiusStats s = radius_stats(zero_crossings(phi), Vec3(0.0));
  o.displacement = std::max(std::abs(s.max - R), std::abs(s.min - R)) / h;
  EXPECT_EQ(check_level_set(phi), "");
  return o;
}

} // namespace

template <typename T>
class Reinitialize : public ::testing::Test {};
using ValueTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Reinitialize, ValueTypes);

TYPED_TEST(Reinitialize, DistortedSdfBecomesADistanceWithoutMovingTheInterface) {
  ReinitOptions opt;
  opt.iterations = 60;
  const Outcome o = reinit_distorted<TypeParam>(opt);
  std::printf("subcell fix: |grad|-1 before max %.3f, after max %.4f mean %.5f; displacement %.4f voxels\n",
              o.before.max_error, o.after.max_error, o.after.mean_error, o.displacement);
  EXPECT_GT(o.before.max_error, 0.3); // the input really was distorted
  EXPECT_LT(o.after.max_error, 0.05);
  EXPECT_LT(o.displacement, 0.1);
  EXPECT_GT(o.after.count, 1000u);
}

TEST(Reinitialize, SubcellFixMovesTheInterfaceLessThanTheSmoothedSignAlone) {
  ReinitOptions fix;
  fix.iterations = 60;
  ReinitOptions plain = fix;
  plain.subcell_fix = false;
  const Outcome with_fix = reinit_distorted<double>(fix);
  const Outcome without = reinit_distorted<double>(plain);
  std::printf("interface displacement: subcell fix %.4f voxels, smoothed sign only %.4f voxels\n",
              with_fix.displacement, without.displacement);
  EXPECT_LT(with_fix.displacement, without.displacement);
}

TEST(Reinitialize, ExactDistanceStaysPut) {
  const double h = 1.0 / 32, R = 0.5;
  const SphereShape sphere(Vec3(0.01, 0.02, -0.03), R, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.8), 3.0, sphere);
  const auto before = phi.grid().values();
  reinitialize(phi);
  double max_change = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i)
    if (std::abs(before[i]) < 1.5 * h) max_change = std::max(max_change, double(std::abs(phi.grid().values()[i] - before[i])));
  EXPECT_LT(max_change, 0.02 * h);
  const RadiusStats s = radius_stats(zero_crossings(phi), Vec3(0.01, 0.02, -0.03));
  EXPECT_NEAR(s.mean, R, 0.01 * h);
}

TEST(Reinitialize, RepeatedCallsKeepADistanceFunction) {
  // An evolution reinitialises a field that is already nearly a distance, call after call.
  // With forward Euler in pseudo-time the WENO5 Hamiltonian roughened it further every
  // call: after 8 calls the front had moved 3.7e-6 and its rms deviation was 9.9e-6; with
  // TVD-RK3, 2.1e-7 and 2.2e-6.
  const double h = 1.0 / 32, R = 0.9165;
  const SphereShape sphere(Vec3(0.0), R, h);
  auto phi = LevelSetT<double>::from_source(centred_grid(h, 1.25), 5.0, sphere);
  const double before = radius_stats(zero_crossings(phi), Vec3(0.0)).mean;
  for (int call = 0; call < 8; ++call) reinitialize(phi);
  const RadiusStats after = radius_stats(zero_crossings(phi), Vec3(0.0));
  std::printf("8 calls: front moved %.2e, rms deviation %.2e\n", after.mean - before, after.rms_deviation);
  EXPECT_LT(std::abs(after.mean - before), 6e-7);
  EXPECT_LT(after.rms_deviation, 5e-6);
}

TEST(Reinitialize, NeverChangesASign) {
  const double h = 1.0 / 16;
  const DistortedSphere source(0.5, h);
  auto phi = LevelSet::from_source(centred_grid(h, 0.8), 3.0, source);
  const auto before = phi.grid().values();
  ReinitOptions opt;
  opt.iterations = 10;
  opt.scheme = SpatialScheme::Eno2;
  reinitialize(phi, opt);
  for (std::size_t i = 0; i < before.size(); ++i) ASSERT_EQ(before[i] < 0, phi.grid().values()[i] < 0) << i;
  opt.cfl = 2.0;
  EXPECT_THROW(reinitialize(phi, opt), levelset::Error);
}
