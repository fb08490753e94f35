// surfeltex refuses, before any work, what it cannot map: models that are not one closed
// genus-0 surface (unless --allow-open), non-finite or out-of-range options (exit 2),
// degenerate anchors (exit 1), each with what was found.
#include "bounded_run.h"
#include "levelset/surfels/xyzn.h"
#include "support/surface_samples.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace fs = std::filesystem;
namespace ss = surface_samples;

namespace {

using bounded_run::Result;

class Refusals : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("surfeltex_refusals_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `surfeltex ARGS -q` in the test folder (bounded_run::run).
  Result run(const std::string& args) const { return bounded_run::run(dir_, SURFELTEX_EXE, args + " -q"); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const levelset::surfels::SurfelCloud& m) const {
    levelset::surfels::write_xyzn(m, path(name));
    return path(name);
  }
  std::string write_text(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  static std::string texture() { return std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/bricks.png"; }

  fs::path dir_;
};

/// Exit 1, the finding in the message, no output written.
void expect_refused(const Result& r, const std::string& finding, const std::string& output) {
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(finding), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(output)) << output;
}

TEST_F(Refusals, ModelsThatAreNotOneClosedGenus0Surface) {
  const struct {
    const char* name;
    levelset::surfels::SurfelCloud model;
    const char* finding;
  } cases[] = {
      {"torus", ss::torus(), "genus 1"},
      {"two_spheres", ss::two_spheres(), "2 components"},
      {"hemisphere", ss::hemisphere(), "open: "},
      {"disc", ss::disc(), "on a plane"},
      {"line", ss::line(), "on a line"},
      {"two", ss::few(2), "2 surfels: too few"},
      {"three", ss::few(3), "3 surfels: too few"},
  };
  // run refuses as parameterize does (the same pipeline): one case suffices.
  expect_refused(run("run " + write("t.xyzn", ss::torus()) + " -t 0=" + texture() + " -o " + path("t.sfl")), "genus 1",
                 path("t.sfl"));
  for (const auto& c : cases) {
    const std::string in = write(std::string(c.name) + ".xyzn", c.model), out = path(std::string(c.name) + ".sfl");
    SCOPED_TRACE(c.name);
    const Result r = run("parameterize " + in + " -o " + out);
    expect_refused(r, c.finding, out);
    EXPECT_NE(r.err.find("--allow-open"), std::string::npos) << r.err;
  }
}

TEST_F(Refusals, AllowOpenMapsATorusAndQualityStrictFailsOnIt) {
  const std::string in = write("torus.xyzn", ss::torus(30, 16)), out = path("torus.sfl");
  ASSERT_EQ(run("parameterize " + in +
                " --allow-open --first-evolution none --no-repair --no-tutte-fallback --no-hierarchical-fallback --no-harmonic-fallback -o " +
                out)
                .code,
            0);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(run("quality " + out).code, 0); // reports, does not judge
  const Result strict = run("quality --strict " + out);
  EXPECT_EQ(strict.code, 1);
  EXPECT_NE(strict.err.find("genus 1"), std::string::npos) << strict.err;
}

TEST_F(Refusals, ASphereIsMapped) {
  const std::string in = write("sphere.xyzn", mapping_test::fibonacci_sphere(1500)), out = path("sphere.sfl");
  EXPECT_EQ(run("parameterize " + in + " -o " + out).code, 0);
  EXPECT_EQ(run("quality --strict " + out).code, 0);
}

TEST_F(Refusals, NonFiniteOrAbsurdOptionsAreUsageErrors) {
  const std::string in = write("sphere.xyzn", mapping_test::fibonacci_sphere(500)), out = path("o.sfl");
  for (const char* option : {"--center nan,0,0", "--center 1e300,nan,0", "--pole 0,nan,1", "--zero inf,0,0"}) {
    const Result r = run("parameterize " + in + " " + option + " -o " + out);
    EXPECT_EQ(r.code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find("finite"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << option;
  }
  for (const char* option : {"--speed nan", "--b inf", "--velocity 0 nan 0", "--cfl nan", "--time nan"}) {
    const Result r = run("evolve " + in + " " + option + " --steps 1 -o " + out);
    EXPECT_EQ(r.code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find("finite"), std::string::npos) << option << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << option;
  }
  EXPECT_EQ(run("map " + in + " -t 0=" + texture() + " --background 0,nan,1 -o " + out).code, 2);
  // A centre outside the model is refused once the model is read (a batch goes on).
  for (const char* option : {"--center 1e300,0,0", "--center 0,0,5"}) {
    const Result r = run("parameterize " + in + " " + option + " -o " + out);
    EXPECT_NE(r.code, 0) << option;
    EXPECT_NE(r.err.find("outside the model's bounding box"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << option;
  }
}

/// A latitude-longitude sphere with an equator ring of 40 surfels (indices 1 + 9 * 40 ...).
levelset::surfels::SurfelCloud ring_sphere() {
  levelset::surfels::SurfelCloud m;
  ss::add(m, levelset::Vec3(0.0, 0.0, 1.0), levelset::Vec3(0.0, 0.0, 1.0));
  for (int k = 1; k < 20; ++k)
    for (int j = 0; j < 40; ++j) {
      const double theta = std::numbers::pi * k / 20.0, phi = 2.0 * std::numbers::pi * (j + 0.5 * (k % 2)) / 40.0;
      const levelset::Vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      ss::add(m, d, d);
    }
  ss::add(m, levelset::Vec3(0.0, 0.0, -1.0), levelset::Vec3(0.0, 0.0, -1.0));
  return m;
}

TEST_F(Refusals, DegenerateAnchorsNamed) {
  const std::string in = write("rings.xyzn", ring_sphere()), out = path("o.sfl");
  const int equator = 1 + 9 * 40; // first surfel of ring k = 10
  const std::string on_circle = write_text(
      "circle.json", "[{\"surfel\": " + std::to_string(equator) + ", \"uv\": [0, 0]}, {\"surfel\": " +
                         std::to_string(equator + 10) + ", \"uv\": [1, 0]}, {\"surfel\": " +
                         std::to_string(equator + 20) + ", \"uv\": [1, 1]}]");
  const Result circle = run("run " + in + " -t 0=" + texture() + " -a " + on_circle + " -o " + out);
  expect_refused(circle, "great circle", out);
  EXPECT_NE(circle.err.find("anchor 0 to anchor 2"), std::string::npos) << circle.err;

  const std::string same = write_text(
      "same.json", "[{\"surfel\": 5, \"uv\": [0, 0]}, {\"surfel\": 90, \"uv\": [1, 0]}, {\"surfel\": 5, \"uv\": [1, 1]}]");
  const Result twice = run("run " + in + " -t 0=" + texture() + " -a " + same + " -o " + out);
  expect_refused(twice, "anchor 0 and anchor 2 are on one surfel", out);

  const std::string huge = write_text(
      "huge.json", "[{\"surfel\": 5, \"uv\": [1e308, 0]}, {\"surfel\": 90, \"uv\": [1, 0]}, {\"surfel\": 200, \"uv\": [1, 1]}]");
  const Result far = run("run " + in + " -t 0=" + texture() + " -a " + huge + " -o " + out);
  expect_refused(far, "anchor 0: uv", out);
}

} // namespace
