// `surfeltex evolve` end to end on the shared sphere model: output SFL (same surfels and
// attributes, moved onto the evolved surface), STATS.json, state reuse, error handling.
#include "levelset/numerics/evolved_state.h"

#include <unistd.h>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sfl/sfl.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kSphere = std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/sphere.sfl";

struct Outcome {
  int code = -1;
  std::string err;
};

class EvolveCli : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("surfeltex_evolve_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  Outcome run(const std::string& args) const {
    const std::string err = path("stderr.txt");
    const std::string cmd = std::string("'") + SURFELTEX_EXE + "' evolve " + args + " >/dev/null 2>'" + err + "'";
    const int status = std::system(cmd.c_str());
    Outcome r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    r.err = ss.str();
    return r;
  }

  fs::path dir_;
};

/// n surfels on the sphere of radius R about the origin (Fibonacci points, outward normals,
/// radius 1.4 x the mean spacing), as an SFL file.
void write_sphere(const std::string& path, std::size_t n, double R) {
  sfl::Scene scene =
      sfl::make_scene(sfl::PropertySet({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius}), n);
  sfl::Resolution& r = scene.sets[0].mutable_default_resolution();
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double spacing = std::sqrt(4.0 * std::numbers::pi / double(n)) * R;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n), s = std::sqrt(1.0 - z * z);
    const double x = s * std::cos(golden * double(i)), y = s * std::sin(golden * double(i));
    r.mutable_positions()[i] = {float(R * x), float(R * y), float(R * z)};
    r.mutable_normals()[i] = {float(x), float(y), float(z)};
    r.mutable_radii()[i] = float(1.4 * spacing);
  }
  sfl::write_file(path, scene);
}

/// Mean distance of the surfels from the origin and (max - min) of it.
struct RadiusSpread {
  double mean = 0.0, spread = 0.0;
};
RadiusSpread radius_spread(const sfl::Resolution& r) {
  double sum = 0.0, lo = 1e300, hi = 0.0;
  for (const sfl::Vec3f& p : r.positions()) {
    const double d = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    sum += d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {sum / double(r.size()), hi - lo};
}

// The spheres of the numerics' acceptance: 20 k surfels at --resolution 128 in the Release
// build; under the sanitizers (about ten times slower) 5 k surfels at --resolution 64.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kSphereSurfels = 5000;
constexpr const char* kSphereResolution = "64";
#else
constexpr std::size_t kSphereSurfels = 20000;
constexpr const char* kSphereResolution = "128";
#endif

double mean_radius(const sfl::Resolution& r) {
  double sum = 0.0;
  for (const sfl::Vec3f& p : r.positions()) sum += std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
  return sum / double(r.size());
}

TEST_F(EvolveCli, MovesEverySurfelOntoTheEvolvedSurface) {
  const Outcome r = run("'" + kSphere + "' -o '" + path("out.sfl") + "' --steps 8 --stats '" + path("stats.json") +
                    "' --state '" + path("state.bin") + "' --tracked-text '" + path("tracked.txt") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const sfl::Scene in = sfl::read_file(kSphere);
  const sfl::Scene out = sfl::read_file(path("out.sfl"));
  ASSERT_EQ(out.sets.size(), in.sets.size());
  const sfl::Resolution& a = in.sets[0].default_resolution();
  const sfl::Resolution& b = out.sets[0].default_resolution();
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(out.sets[0].properties(), in.sets[0].properties());
  EXPECT_EQ(b.columns(), a.columns());
  EXPECT_EQ(out.header, in.header);
  for (std::size_t i = 0; i < a.size(); ++i) { // attributes other than position / normal unchanged
    EXPECT_EQ(b.radii()[i], a.radii()[i]);
    EXPECT_EQ(b.diffuse_colors()[i], a.diffuse_colors()[i]);
  }

  // STATS.json has the documented keys and agrees with the output
  std::ifstream stats_file(path("stats.json"));
  const nlohmann::json stats = nlohmann::json::parse(stats_file);
  for (const char* key : {"steps", "time", "dt_last", "grid", "active_voxels_mean", "seconds_sdf", "seconds_evolve",
                          "ns_per_voxel_step", "surfels_in", "surfels_out", "peak_rss_mb"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_EQ(stats["steps"], 8);
  EXPECT_EQ(stats["surfels_in"], a.size());
  EXPECT_EQ(stats["surfels_out"], a.size());
  EXPECT_EQ(stats["resumed_from_state"], false);

  // On the evolved surface: |phi| < 0.1 h at every output position (float-rounded),
  // and the sphere shrank by the curvature-flow law R^2 = R0^2 - 4 t.
  const levelset::numerics::EvolvedState state = levelset::numerics::load_state(path("state.bin"));
  ASSERT_TRUE(state.level_set.has_value());
  const auto field = state.level_set->sampler();
  const double h = state.level_set->geometry().spacing;
  EXPECT_DOUBLE_EQ(double(stats["grid"]["spacing"]), h);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const levelset::Vec3 p(b.positions()[i].x, b.positions()[i].y, b.positions()[i].z);
    EXPECT_LT(std::abs(field.value(p)), 0.1 * h) << "surfel " << i;
    const levelset::Vec3 q(a.positions()[i].x, a.positions()[i].y, a.positions()[i].z);
    if (glm::length(p - q) > 1e-3 * h) ++moved;
  }
  EXPECT_EQ(moved, b.size());
  const double t = stats["time"];
  EXPECT_GT(t, 0.0);
  EXPECT_NEAR(mean_radius(b), std::sqrt(mean_radius(a) * mean_radius(a) - 4.0 * t), 0.25 * h);

  std::ifstream tracked(path("tracked.txt"));
  std::string line;
  std::size_t lines = 0;
  while (std::getline(tracked, line)) lines += line.empty() || line[0] == '#' ? 0 : 1;
  EXPECT_EQ(lines, a.size());

  // A second run with the same state evolves nothing and writes the same surfels.
  const Outcome again = run("'" + kSphere + "' -o '" + path("out2.sfl") + "' --steps 8 --stats '" + path("stats2.json") +
                        "' --state '" + path("state.bin") + "' -q");
  ASSERT_EQ(again.code, 0) << again.err;
  std::ifstream stats2_file(path("stats2.json"));
  const nlohmann::json stats2 = nlohmann::json::parse(stats2_file);
  EXPECT_EQ(stats2["resumed_from_state"], true);
  EXPECT_EQ(stats2["steps"], 8);
  const sfl::Scene out2 = sfl::read_file(path("out2.sfl"));
  const auto p1 = b.positions();
  const auto p2 = out2.sets[0].default_resolution().positions();
  ASSERT_EQ(p2.size(), p1.size());
  for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_EQ(p2[i], p1[i]);
}

TEST_F(EvolveCli, CurvatureByExtensionFollowsTheShrinkingSphere) {
  const Outcome r = run("'" + kSphere + "' -o '" + path("out.sfl") + "' --steps 8 --curvature-speed extension --stats '" +
                        path("stats.json") + "' --state '" + path("state.bin") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream stats_file(path("stats.json"));
  const nlohmann::json stats = nlohmann::json::parse(stats_file);
  EXPECT_EQ(stats["curvature_speed"], "extension");
  EXPECT_EQ(stats["unconverged"], 0);
  const levelset::numerics::EvolvedState state = levelset::numerics::load_state(path("state.bin"));
  ASSERT_TRUE(state.level_set.has_value());
  EXPECT_EQ(state.level_set->half_width(), 5.0);
  const double h = state.level_set->geometry().spacing, t = stats["time"];
  const sfl::Scene in = sfl::read_file(kSphere);
  const sfl::Scene out = sfl::read_file(path("out.sfl"));
  const sfl::Resolution& a = in.sets[0].default_resolution();
  const sfl::Resolution& b = out.sets[0].default_resolution();
  ASSERT_EQ(b.size(), a.size());
  EXPECT_GT(t, 0.0);
  EXPECT_NEAR(mean_radius(b), std::sqrt(mean_radius(a) * mean_radius(a) - 4.0 * t), 0.25 * h);
  // curvature must be the only motion term
  EXPECT_EQ(run("'" + kSphere + "' -o '" + path("n.sfl") + "' --steps 2 --speed 1 --curvature-speed extension").code, 2);
  EXPECT_FALSE(fs::exists(path("n.sfl")));
  // a state evolved on the node scheme's 3-voxel band cannot continue with the extension
  const std::string node_state = " --state '" + path("node.bin") + "' -q";
  ASSERT_EQ(run("'" + kSphere + "' -o '" + path("node.sfl") + "' --steps 2 --curvature-speed node" + node_state).code, 0);
  const Outcome narrow =
      run("'" + kSphere + "' -o '" + path("ext.sfl") + "' --steps 4 --curvature-speed extension" + node_state);
  EXPECT_EQ(narrow.code, 1);
  EXPECT_NE(narrow.err.find("node.bin: the state's band is 3 voxels wide"), std::string::npos)
      << narrow.err;
  EXPECT_FALSE(fs::exists(path("ext.sfl")));
  // ... while auto continues it on the node scheme
  const Outcome resumed = run("'" + kSphere + "' -o '" + path("auto.sfl") + "' --steps 4 --no-topology --stats '" +
                              path("auto.json") + "'" + node_state);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  std::ifstream auto_file(path("auto.json"));
  EXPECT_EQ(nlohmann::json::parse(auto_file)["curvature_speed"], "node");
}

TEST_F(EvolveCli, CurvatureSpeedAutoTakesTheExtensionWithoutTopologyPreservation) {
  const Outcome kept = run("'" + kSphere + "' -o '" + path("k.sfl") + "' --steps 2 --stats '" + path("k.json") + "' -q");
  ASSERT_EQ(kept.code, 0) << kept.err;
  std::ifstream kept_file(path("k.json"));
  EXPECT_EQ(nlohmann::json::parse(kept_file)["curvature_speed"], "node"); // topology preservation is on by default
  const Outcome r = run("'" + kSphere + "' -o '" + path("out.sfl") + "' --steps 2 --no-topology --stats '" +
                        path("s.json") + "' --state '" + path("s.bin") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream stats_file(path("s.json"));
  EXPECT_EQ(nlohmann::json::parse(stats_file)["curvature_speed"], "extension");
  EXPECT_EQ(levelset::numerics::load_state(path("s.bin")).level_set->half_width(), 5.0);
  const Outcome normal = run("'" + kSphere + "' -o '" + path("n.sfl") + "' --motion normal --speed 1 --steps 2 --stats '" +
                             path("n.json") + "' -q");
  ASSERT_EQ(normal.code, 0) << normal.err;
  std::ifstream normal_file(path("n.json"));
  EXPECT_EQ(nlohmann::json::parse(normal_file)["curvature_speed"], "node");
}

TEST_F(EvolveCli, BandSetsTheHalfWidthOfTheEvolvedState) {
  // --band 6 with the default reinitialisation every 5 steps: the node scheme's second-order
  // configuration (docs/numerics.md)
  const Outcome r = run("'" + kSphere + "' -o '" + path("out.sfl") + "' --steps 2 --band 6 --state '" +
                        path("s.bin") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(levelset::numerics::load_state(path("s.bin")).level_set->half_width(), 6.0);
  const std::string out = " -o '" + path("thin.sfl") + "' --steps 2";
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --band 2").code, 2);
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --band 100").code, 2); // beyond what a level set holds
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --band 3 --curvature-speed extension --no-topology").code, 2);
  EXPECT_FALSE(fs::exists(path("thin.sfl")));
}

TEST_F(EvolveCli, ShrinkingSphereFollowsTheCurvatureFlowLaw) {
  // R^2 = R0^2 - 4 t (b = 1, mean curvature 2/R), the defaults otherwise: TVD-RK2, topology
  // preserved, every surfel tracked. To t = 0.0025: R 0.5 -> 0.48990, 492 steps at 128.
  write_sphere(path("sphere.sfl"), kSphereSurfels, 0.5);
  const double t = 0.0025;
  const Outcome r = run("'" + path("sphere.sfl") + "' -o '" + path("out.sfl") + "' --resolution " + kSphereResolution +
                        " --time 0.0025 --stats '" + path("stats.json") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream stats_file(path("stats.json"));
  const nlohmann::json stats = nlohmann::json::parse(stats_file);
  EXPECT_EQ(stats["surfels_out"], kSphereSurfels);
  EXPECT_EQ(stats["unconverged"], 0);
  EXPECT_DOUBLE_EQ(double(stats["time"]), t);
  const sfl::Scene out = sfl::read_file(path("out.sfl"));
  const sfl::Resolution& b = out.sets[0].default_resolution();
  ASSERT_EQ(b.size(), kSphereSurfels);
  const double exact = std::sqrt(0.25 - 4.0 * t);
  const RadiusSpread rs = radius_spread(b);
  EXPECT_LT(std::abs(rs.mean - exact) / exact, 5e-4) << rs.mean << " vs " << exact; // 0.05 %
  EXPECT_LT(rs.spread / exact, 2e-3) << rs.spread;                                 // 0.2 %
  std::printf("shrinking sphere: %zu surfels, %d steps, mean radius error %.2e, spread %.2e (relative)\n",
              kSphereSurfels, int(stats["steps"]), std::abs(rs.mean - exact) / exact, rs.spread / exact);
}

TEST_F(EvolveCli, ExpandingSphereStaysInsideItsGrid) {
  // R = R0 + a t: R 0.5 -> 0.6 under speed 1, beyond the input's bounding box; the grid is
  // sized from the motion's reach, so the front never meets the boundary.
  write_sphere(path("sphere.sfl"), kSphereSurfels, 0.5);
  const Outcome r = run("'" + path("sphere.sfl") + "' -o '" + path("out.sfl") + "' --motion normal --speed 1 --time 0.1 " +
                        "--resolution " + kSphereResolution + " --stats '" + path("stats.json") + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream stats_file(path("stats.json"));
  const nlohmann::json stats = nlohmann::json::parse(stats_file);
  EXPECT_EQ(stats["surfels_out"], kSphereSurfels);
  EXPECT_EQ(stats["unconverged"], 0);
  const double h = stats["grid"]["spacing"];
  for (int a = 0; a < 3; ++a) EXPECT_LE(double(stats["grid"]["origin"][a]), -0.6 - 4 * h);
  const sfl::Scene out = sfl::read_file(path("out.sfl"));
  const sfl::Resolution& b = out.sets[0].default_resolution();
  ASSERT_EQ(b.size(), kSphereSurfels);
  const RadiusSpread rs = radius_spread(b);
  EXPECT_LT(std::abs(rs.mean - 0.6) / 0.6, 5e-4) << rs.mean;
  EXPECT_LT(rs.spread / 0.6, 2e-3) << rs.spread;
  std::printf("expanding sphere: %zu surfels, %d steps, mean radius error %.2e, spread %.2e (relative)\n",
              kSphereSurfels, int(stats["steps"]), std::abs(rs.mean - 0.6) / 0.6, rs.spread / 0.6);
}

TEST_F(EvolveCli, AFrontThatWouldLeaveTheGridIsAnError) {
  // Camel drifting along x until star-shaped, which translation never makes it: the grid,
  // sized without a stop time, cannot hold that, and the run stops with an error naming the
  // input and the place, without writing the output.
  const std::string camel = std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/camel.sfl";
  const Outcome r = run("'" + camel + "' -o '" + path("out.sfl") + "' --motion convection --velocity 2 0 0 " +
                        "--until star-shaped --voxel-size 0.03");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("surfeltex: error: " + camel + ": evolution: the front came within 3 voxels of the grid's boundary", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("give --time or --steps"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.sfl")));
}

TEST_F(EvolveCli, UsageErrorsExitTwo) {
  const std::string out = " -o '" + path("out.sfl") + "'";
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --time 1 --steps 2").code, 2);
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --motion normal").code, 2); // no stop criterion
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --motion sideways").code, 2);
  EXPECT_EQ(run("'" + kSphere + "'" + out + " --voxel-size 0.5 --resolution 10").code, 2);
  EXPECT_EQ(run("'" + kSphere + "'").code, 2); // no -o
  EXPECT_FALSE(fs::exists(path("out.sfl")));
}

TEST_F(EvolveCli, BadInputExitsOneAndWritesNothing) {
  { std::ofstream(path("bad.sfl")) << "not an SFL file"; }
  Outcome r = run("'" + path("bad.sfl") + "' -o '" + path("out.sfl") + "' --steps 1");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("surfeltex: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("bad.sfl"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.sfl")));

  // a corrupt state file is an error, and the output is not written
  { std::ofstream(path("state.bin")) << "SLTXEVST garbage"; }
  r = run("'" + kSphere + "' -o '" + path("out.sfl") + "' --steps 1 --state '" + path("state.bin") + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("state.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out.sfl")));
}

} // namespace
