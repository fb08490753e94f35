// The surface check: closed genus-0 models pass (no false refusals on the bundled scans, a
// noisy or unevenly sampled sphere), tori, several spheres, open surfaces and degenerate
// samplings are refused with what was found.
#include "levelset/surfelgraph/surface_check.h"

#include "levelset/surfels/xyzn.h"
#include "support/surface_samples.h"

#include <gtest/gtest.h>

namespace {

using levelset::surfelgraph::build_surface_fans;
using levelset::surfelgraph::check_surface;
using levelset::surfelgraph::Spread;
using levelset::surfelgraph::SurfaceCheck;
using levelset::surfels::SurfelCloud;
namespace ss = surface_samples;

SurfaceCheck check(const SurfelCloud& m) {
  return check_surface(build_surface_fans(m.positions, m.normals), m.positions, m.normals);
}

TEST(SurfaceCheck, SphereIsOneClosedGenus0Surface) {
  const SurfaceCheck c = check(mapping_test::fibonacci_sphere(2000));
  EXPECT_TRUE(c.closed_genus0()) << c.summary();
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.summary(), "one closed genus-0 surface");
}

TEST(SurfaceCheck, NoisyAndUnevenSpheresPass) {
  // Noise of 0.3 spacings makes small spurious handles in the rotation system; they close
  // within a face or two and are not counted.
  for (unsigned seed : {1u, 2u, 3u}) {
    const SurfaceCheck noisy = check(ss::noisy_sphere(3000, 0.3, seed));
    EXPECT_TRUE(noisy.closed_genus0()) << "seed " << seed << ": " << noisy.summary();
    const SurfaceCheck uneven = check(ss::uneven_sphere(6000, seed));
    EXPECT_TRUE(uneven.closed_genus0()) << "seed " << seed << ": " << uneven.summary();
  }
}

TEST(SurfaceCheck, BundledModelsPass) {
  for (const char* name : {"bunny_coarse", "camel", "cow", "hand", "sphere", "spot", "star", "triceratops"}) {
    const SurfelCloud m = levelset::surfels::read_xyzn(mapping_test::test_model(std::string(name) + ".xyzn"));
    const SurfaceCheck c = check(m);
    EXPECT_TRUE(c.closed_genus0()) << name << ": " << c.summary();
  }
}

TEST(SurfaceCheck, TorusHasGenus1) {
  for (const SurfelCloud& m : {ss::torus(), ss::torus(120, 12, 1.0, 0.15)}) {
    const SurfaceCheck c = check(m);
    EXPECT_FALSE(c.closed_genus0());
    EXPECT_EQ(c.handles, 1u) << c.summary();
    EXPECT_EQ(c.summary(), "genus 1");
  }
}

TEST(SurfaceCheck, TwoDisjointSpheresAreTwoComponents) {
  const SurfaceCheck c = check(ss::two_spheres());
  EXPECT_FALSE(c.closed_genus0());
  EXPECT_EQ(c.components, 2u);
  EXPECT_EQ(c.summary(), "2 components");
}

TEST(SurfaceCheck, StraySurfelsAreNotAComponent) {
  SurfelCloud m = mapping_test::fibonacci_sphere(2000);
  ss::add(m, levelset::Vec3(5.0, 0.0, 0.0), levelset::Vec3(1.0, 0.0, 0.0)); // an outlier of a scan
  const SurfaceCheck c = check(m);
  EXPECT_TRUE(c.closed_genus0()) << c.summary();
  EXPECT_EQ(c.stray_surfels, 1u);
}

TEST(SurfaceCheck, HemisphereIsOpen) {
  const SurfaceCheck c = check(ss::hemisphere());
  EXPECT_FALSE(c.closed_genus0());
  EXPECT_EQ(c.holes, 1u) << c.summary();
  EXPECT_GE(c.boundary_edges, 30u);
  EXPECT_EQ(c.summary().rfind("open: ", 0), 0u) << c.summary();
}

TEST(SurfaceCheck, DegenerateSamplings) {
  const SurfaceCheck disc = check(ss::disc());
  EXPECT_EQ(disc.spread, Spread::Plane);
  EXPECT_EQ(disc.summary(), "all surfels on a plane");
  const SurfaceCheck line = check(ss::line());
  EXPECT_EQ(line.spread, Spread::Line);
  EXPECT_EQ(line.summary(), "all surfels on a line");
  for (std::size_t n : {2u, 3u}) {
    const SurfaceCheck c = check(ss::few(n));
    EXPECT_TRUE(c.too_few());
    EXPECT_FALSE(c.closed_genus0());
    EXPECT_EQ(c.summary(), std::to_string(n) + " surfels: too few (at least 16)");
  }
  SurfelCloud spot;
  for (int i = 0; i < 20; ++i) ss::add(spot, levelset::Vec3(1.0), levelset::Vec3(0.0, 0.0, 1.0));
  EXPECT_EQ(check(spot).summary(), "all surfels on one spot");
}

} // namespace
