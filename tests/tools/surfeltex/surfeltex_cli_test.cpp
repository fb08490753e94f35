// surfeltex end to end: help, exit codes, demo, import -> parameterize -> quality -> map ->
// render, batch mode with a failing input, error messages.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sfl/sfl.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SurfeltexCli : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("surfeltex_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) const {
    const std::string cmd = std::string(SURFELTEX_EXE) + " " + args + " >" + (dir_ / "stdout").string() + " 2>" +
                            (dir_ / "stderr").string();
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout");
    r.err = slurp(dir_ / "stderr");
    return r;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string model(const std::string& name) { return std::string(SURFELTEX_TEST_DATA_DIR) + "/models/" + name; }
  static std::string texture(const std::string& name) {
    return std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/" + name;
  }

  fs::path dir_;
};

} // namespace

TEST_F(SurfeltexCli, HelpForEverySubcommand) {
  for (const char* sub : {"parameterize", "map", "run", "quality", "render", "import", "demo"}) {
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << ": " << r.out;
  }
}

TEST_F(SurfeltexCli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("parameterize --no-such-option x").code, 2);
  EXPECT_EQ(run("render " + model("sphere.xyzn") + " --view sideways").code, 2);
  const Result two = run("parameterize " + model("sphere.xyzn") + " " + model("star.xyzn") + " -o " + path("x.sfl"));
  EXPECT_EQ(two.code, 2);
  EXPECT_NE(two.err.find("--out-dir"), std::string::npos) << two.err;
  EXPECT_EQ(run("map " + model("sphere.xyzn") + " -o " + path("m.sfl")).code, 2); // no --texture
}

TEST_F(SurfeltexCli, DemoWritesTexturedModelAndRenders) {
  const Result r = run("demo -q --size 200x200 --out-dir " + path("out"));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"star_textured.sfl", "star.param.sfl", "star_front.png", "star_35_20.png", "anchors.json",
                        "stats.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  EXPECT_NE(r.out.find("star_front.png"), std::string::npos); // says where the outputs are
  const auto stats = nlohmann::json::parse(slurp(dir_ / "out" / "stats.json"));
  EXPECT_EQ(stats["succeeded"], 1);
  EXPECT_EQ(stats["inputs"][0]["quality"]["mapped"], stats["inputs"][0]["quality"]["surfels"]);
  EXPECT_GT(stats["inputs"][0]["mapping"]["surfels_per_texture"][1].get<int>(), 0); // the anchored patch
  // The star is star-shaped: its radial map is one-to-one, and the one fold test says so.
  EXPECT_EQ(stats["inputs"][0]["quality"]["folded"], 0);
  EXPECT_EQ(stats["inputs"][0]["parameterization"]["projection"], "radial");
}

// No result depends on the machine: the whole pipeline (first evolution, repair, a fallback,
// the map) gives the same bytes on one thread and on two.
TEST_F(SurfeltexCli, SameBytesOnOneAndTwoThreads) {
  for (const char* threads : {"1", "2"}) {
    const Result r = run("run -q " + model("bunny_coarse.xyzn") + " --texture 0=" + texture("bricks.png") +
                         " --max-steps 30 --threads " + threads + " -o " + path(std::string("t") + threads + ".sfl") + " --stats " +
                         path(std::string("t") + threads + ".json"));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const std::string one = slurp(dir_ / "t1.sfl"), two = slurp(dir_ / "t2.sfl");
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == two) << "the SFL files differ between 1 and 2 threads";
  const auto stats = nlohmann::json::parse(slurp(dir_ / "t1.json"))["inputs"][0]["parameterization"];
  EXPECT_GT(stats["steps"].get<int>(), 0);        // the first evolution ran
  EXPECT_TRUE(stats.contains("repair"));          // and the repair
  EXPECT_TRUE(stats.contains("tutte_fallback")); // and a fallback
}

// The choices are the library's: every projection with its description in --help.
TEST_F(SurfeltexCli, HelpListsTheLibrarysChoices) {
  const Result r = run("run --help");
  ASSERT_EQ(r.code, 0);
  for (const char* choice : {"radial (", "raycast (", "normal (", "harmonic (", "tutte (", "hierarchical (",
                             "theta-phi (", "phi-theta (", "repeat (", "clamp (", "mipmap (", "bilinear (",
                             "auto (", "star ("})
    EXPECT_NE(r.out.find(choice), std::string::npos) << choice;
  EXPECT_EQ(run("run " + model("sphere.xyzn") + " --texture 0=" + texture("bricks.png") + " --projection gauss").code,
            2);
}

TEST_F(SurfeltexCli, HarmonicProjectionNeedsNoFirstEvolution) {
  const Result r = run("parameterize -q --projection harmonic --harmonic-resolution 48 " + model("sphere.xyzn") +
                       " -o " + path("sphere.param.sfl") + " --mesh " + model("sphere.off") + " --stats " +
                       path("stats.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "stats.json"))["inputs"][0];
  const auto& p = stats["parameterization"];
  EXPECT_EQ(p["projection"], "harmonic");
  EXPECT_EQ(p["first_evolution"], "none"); // auto: the field lines need no star-shaped surface
  EXPECT_EQ(p["harmonic"]["grid"]["dims"][0], 48 + 7);
  EXPECT_GT(p["harmonic"]["unknowns"].get<int>(), 0);
  EXPECT_EQ(p["harmonic"]["stalled"], 0);
  EXPECT_EQ(stats["quality"]["mesh"]["flipped"], 0);
  EXPECT_EQ(stats["quality"]["mapped"], stats["quality"]["surfels"]);
}

// spot (legs, ears, horns) is not star-shaped; the Tutte embedding maps it without a level set.
TEST_F(SurfeltexCli, TutteProjectionNeedsNoFirstEvolution) {
  const Result r = run("parameterize -q --projection tutte --no-repair " + model("spot.xyzn") + " -o " +
                       path("spot.param.sfl") + " --mesh " + model("spot.off") + " --stats " + path("stats.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "stats.json"))["inputs"][0];
  const auto& p = stats["parameterization"];
  EXPECT_EQ(p["projection"], "tutte");
  EXPECT_EQ(p["first_evolution"], "none");
  const auto& t = p["tutte"];
  EXPECT_EQ(p["surfels"].get<int>() - t["edges"].get<int>() + t["faces"].get<int>(), 2); // a sphere's graph
  EXPECT_EQ(t["unreachable"], 0);
  EXPECT_EQ(stats["quality"]["mesh"]["flipped"], 0);
  EXPECT_EQ(stats["quality"]["mapped"], stats["quality"]["surfels"]);
}

// A surfel given twice maps twice to one direction: the map is not one-to-one there, which
// quality reports and --strict refuses.
TEST_F(SurfeltexCli, QualityStrictRefusesSurfelsOnOneDirection) {
  const std::string sphere = slurp(model("sphere.xyzn"));
  const std::string first_surfel = sphere.substr(0, sphere.find('\n') + 1);
  std::ofstream(path("twice.xyzn")) << sphere << first_surfel;
  ASSERT_EQ(run("parameterize -q --first-evolution none " + path("twice.xyzn") + " -o " + path("twice.param.sfl")).code,
            0);
  const Result q = run("quality " + path("twice.param.sfl"));
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_NE(q.out.find("2 surfels on another's direction"), std::string::npos) << q.out;
  const Result strict = run("quality --strict " + path("twice.param.sfl"));
  EXPECT_EQ(strict.code, 1);
  EXPECT_NE(strict.err.find("quality check failed"), std::string::npos) << strict.err;
}

TEST_F(SurfeltexCli, ImportParameterizeQualityMapRender) {
  ASSERT_EQ(run("import -q " + model("sphere.off") + " -o " + path("sphere.sfl")).code, 0);
  ASSERT_EQ(run("parameterize -q --first-evolution none " + path("sphere.sfl") + " -o " + path("sphere.param.sfl")).code,
            0);
  const Result q = run("quality --strict --mesh " + model("sphere.off") + " " + path("sphere.param.sfl"));
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_NE(q.out.find("mapped 926/926"), std::string::npos) << q.out;
  EXPECT_NE(q.out.find("0/1848 triangles flipped"), std::string::npos) << q.out;
  const Result m = run("map -q " + path("sphere.param.sfl") + " --texture 0=" + texture("uv_grid_numbered.png") +
                       " -o " + path("sphere.tex.sfl"));
  ASSERT_EQ(m.code, 0) << m.err;
  const Result img = run("render -q " + path("sphere.tex.sfl") + " -o " + path("v.png") + " --view 30,20 --size 64x48");
  ASSERT_EQ(img.code, 0) << img.err;
  EXPECT_TRUE(fs::exists(path("v.png")));
  // Textured splats: the texture looked up per pixel, another image than one colour per surfel.
  const std::string grid = " --texture 0=" + texture("uv_grid_numbered.png");
  const Result textured = run("render -q " + path("sphere.tex.sfl") + " -o " + path("t.png") +
                              " --view 30,20 --size 64x48 --textured" + grid);
  ASSERT_EQ(textured.code, 0) << textured.err;
  ASSERT_TRUE(fs::exists(path("t.png")));
  EXPECT_NE(slurp(path("t.png")), slurp(path("v.png")));
  EXPECT_EQ(run("render -q " + path("sphere.tex.sfl") + " -o " + path("u.png") + " --textured").code, 2); // no texture
  EXPECT_EQ(run("render -q " + path("sphere.tex.sfl") + " -o " + path("u.png") + grid).code, 2); // no --textured
  const Result unmapped = run("render -q " + path("sphere.param.sfl") + " -o " + path("u.png") + " --textured" + grid);
  EXPECT_EQ(unmapped.code, 1);
  EXPECT_NE(unmapped.err.find("TEXTURE_UV"), std::string::npos) << unmapped.err;
  EXPECT_FALSE(fs::exists(path("u.png")));
  // Without a stored parameterization, quality is an input error.
  const Result none = run("quality " + path("sphere.sfl"));
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("surfeltex: error: " + path("sphere.sfl") + ": "), std::string::npos) << none.err;
}

TEST_F(SurfeltexCli, BadInputsGiveClearErrorsAndExitOne) {
  const Result missing = run("map -q " + model("sphere.xyzn") + " --texture 0=" + path("nope.png") + " -o " +
                             path("o.sfl") + " --first-evolution none");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.png"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("surfeltex: error: "), std::string::npos);
  EXPECT_FALSE(fs::exists(path("o.sfl")));

  std::ofstream(path("two.json")) << R"({"anchors": [{"surfel": 0, "texture": 1, "uv": [0, 0]},
                                                     {"surfel": 5, "texture": 1, "uv": [1, 0]}]})";
  const Result few = run("map -q " + model("sphere.xyzn") + " --texture 0=" + texture("bricks.png") + " --texture 1=" +
                         texture("eye_retina.jpg") + " --anchors " + path("two.json") + " -o " + path("o.sfl") +
                         " --first-evolution none");
  EXPECT_EQ(few.code, 1);
  EXPECT_NE(few.err.find("at least 3"), std::string::npos) << few.err;

  std::ofstream(path("badid.json")) << R"([{"surfel": 0, "texture": 9, "uv": [0, 0]}])";
  const Result id = run("map -q " + model("sphere.xyzn") + " --texture 0=" + texture("bricks.png") + " --anchors " +
                        path("badid.json") + " -o " + path("o.sfl") + " --first-evolution none");
  EXPECT_EQ(id.code, 1);
  EXPECT_NE(id.err.find("outside 0-7"), std::string::npos) << id.err;
}

TEST_F(SurfeltexCli, BatchGoesOnAfterAFailure) {
  std::ofstream(path("broken.sfl")) << "this is not an SFL file";
  const Result r = run("parameterize -q --first-evolution none -j 2 " + path("broken.sfl") + " " + model("sphere.xyzn") +
                       " " + model("star.xyzn") + " --out-dir " + path("batch") + " --stats " + path("stats.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("surfeltex: error: " + path("broken.sfl")), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "batch" / "sphere.param.sfl"));
  EXPECT_TRUE(fs::exists(dir_ / "batch" / "star.param.sfl"));
  EXPECT_FALSE(fs::exists(dir_ / "batch" / "broken.param.sfl"));
  const auto stats = nlohmann::json::parse(slurp(dir_ / "stats.json"));
  EXPECT_EQ(stats["succeeded"], 2);
  EXPECT_EQ(stats["failed"], 1);
  EXPECT_EQ(stats["inputs"][0]["ok"], false);
  EXPECT_EQ(stats["inputs"][1]["ok"], true);
  EXPECT_TRUE(stats["inputs"][1]["seconds"].contains("sphere projection"));
  EXPECT_EQ(stats["inputs"][1]["quality"]["mapped"], 926);
}

TEST_F(SurfeltexCli, ParameterizeReportsTheRepairAndNoRepairSkipsIt) {
  const Result r = run("parameterize -q " + model("sphere.xyzn") + " -o " + path("s.sfl") + " --mesh " +
                       model("sphere.off") + " --stats " + path("stats.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "stats.json"));
  const auto& in = stats["inputs"][0];
  ASSERT_TRUE(in["parameterization"].contains("repair")) << in.dump();
  EXPECT_EQ(in["parameterization"]["repair"]["folded_before"], 0); // a sphere maps to itself
  EXPECT_EQ(in["parameterization"]["repair"]["moved"], 0);
  EXPECT_TRUE(in["seconds"].contains("repair"));
  EXPECT_EQ(in["quality"]["mesh"]["flipped"], 0);

  const Result skip = run("parameterize -q " + model("sphere.xyzn") + " -o " + path("s2.sfl") + " --no-repair --stats " +
                          path("stats2.json"));
  ASSERT_EQ(skip.code, 0) << skip.err;
  const auto stats2 = nlohmann::json::parse(slurp(dir_ / "stats2.json"));
  EXPECT_FALSE(stats2["inputs"][0]["parameterization"].contains("repair"));
  EXPECT_FALSE(stats2["inputs"][0]["seconds"].contains("repair"));

  EXPECT_EQ(run("parameterize " + model("sphere.xyzn") + " --max-steps 0").code, 2); // must be positive
}

TEST_F(SurfeltexCli, MapTakesTheTexturesOfAProjectFileUnlessGiven) {
  // The project file names its image relative to its own folder.
  fs::create_directories(dir_ / "project" / "images");
  fs::copy_file(texture("bricks.png"), dir_ / "project" / "images" / "bricks.png");
  std::ofstream(path("project/p.json")) << R"({"anchors": [], "textures": {"0": "images/bricks.png"}})";
  const std::string common = "map -q " + model("sphere.xyzn") + " --first-evolution none -o ";
  const Result from_json = run(common + path("json.sfl") + " --anchors " + path("project/p.json"));
  ASSERT_EQ(from_json.code, 0) << from_json.err;
  const Result given = run(common + path("given.sfl") + " --texture 0=" + texture("bricks.png"));
  ASSERT_EQ(given.code, 0) << given.err;
  EXPECT_EQ(slurp(path("json.sfl")), slurp(path("given.sfl")));
  // A --texture on the command line wins over the file's.
  const Result wins = run(common + path("wins.sfl") + " --anchors " + path("project/p.json") + " --texture 0=" +
                          texture("earth.jpg"));
  ASSERT_EQ(wins.code, 0) << wins.err;
  EXPECT_NE(slurp(path("wins.sfl")), slurp(path("json.sfl")));
  // Neither gives a texture: a usage error.
  std::ofstream(path("plain.json")) << R"({"anchors": []})";
  EXPECT_EQ(run(common + path("none.sfl") + " --anchors " + path("plain.json")).code, 2);
}

// --patch-map picks each patch's map for every texture, over the anchor file's "patch_map";
// the stats report both modes' distortion and quality measures the mapped file's.
TEST_F(SurfeltexCli, PatchMapOptionOverridesTheAnchorFileAndIsReported) {
  std::ofstream(path("a.json")) << R"({"anchors": [
      {"position": [10, 0, 0], "texture": 1, "uv": [0, 0]}, {"position": [0, 10, 0], "texture": 1, "uv": [1, 0]},
      {"position": [0, 0, 10], "texture": 1, "uv": [0.5, 1]}], "patch_map": {"1": "sphere"}})";
  const std::string common = "map -q " + model("sphere.xyzn") + " --first-evolution none --texture 0=" +
                             texture("bricks.png") + " --texture 1=" + texture("earth.jpg") + " --anchors " +
                             path("a.json");
  auto patch = [&](const std::string& name) {
    return nlohmann::json::parse(slurp(dir_ / (name + ".json")))["inputs"][0]["mapping"]["patches"]["1"];
  };
  ASSERT_EQ(run(common + " -o " + path("file.sfl") + " --stats " + path("file.json")).code, 0);
  EXPECT_EQ(patch("file")["requested"], "sphere");
  EXPECT_EQ(patch("file")["used"], "sphere");
  const Result forced = run(common + " --patch-map surface -o " + path("forced.sfl") + " --stats " + path("forced.json"));
  ASSERT_EQ(forced.code, 0) << forced.err;
  const auto surface = patch("forced");
  EXPECT_EQ(surface["used"], "surface") << surface.dump();
  EXPECT_GT(surface["surfels"].get<int>(), 50);
  EXPECT_GT(surface["distortion"]["sphere"]["triangles"].get<int>(), 50);
  EXPECT_EQ(surface["distortion"]["surface"]["inverted"], 0);
  EXPECT_NE(slurp(path("file.sfl")), slurp(path("forced.sfl")));
  EXPECT_EQ(run(common + " --patch-map plane -o " + path("bad.sfl")).code, 2);
  const Result quality = run("quality -q --json " + path("forced.sfl"));
  ASSERT_EQ(quality.code, 0) << quality.err;
  const auto measured = nlohmann::json::parse(quality.out)["texture_mapping"];
  EXPECT_TRUE(measured.contains("0") && measured.contains("1")) << quality.out;
}

// --upsample: the originals keep every value `map` gives them, the inserted surfels follow them
// in the set with FLAGS bit 27 and only standard properties; a model upsampled once is refused.
TEST_F(SurfeltexCli, UpsampleKeepsTheOriginalsAndFlagsTheInserted) {
  const std::string common = "map -q " + std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/star.sfl --texture 0=" +
                             texture("bricks.png") + " -o ";
  const Result plain = run(common + path("plain.sfl"));
  ASSERT_EQ(plain.code, 0) << plain.err;
  const Result up = run(common + path("up.sfl") + " --stats " + path("up.json") + " --upsample");
  ASSERT_EQ(up.code, 0) << up.err;
  const sfl::Scene mapped = sfl::read_file(path("plain.sfl")), upsampled = sfl::read_file(path("up.sfl"));
  ASSERT_EQ(upsampled.sets.size(), 1u);
  EXPECT_EQ(upsampled.sets[0].properties(), mapped.sets[0].properties());
  const sfl::Resolution &before = mapped.sets[0].default_resolution(), &after = upsampled.sets[0].default_resolution();
  const std::size_t n = before.size();
  const auto stats = nlohmann::json::parse(slurp(path("up.json")))["inputs"][0]["upsample"];
  const std::size_t inserted = stats["inserted"].get<std::size_t>();
  EXPECT_GT(inserted, 4 * n); // bricks.png over the whole star: a surfel covers about 6 texels apart
  ASSERT_EQ(after.size(), n + inserted);
  EXPECT_FALSE(stats["capped"].get<bool>());
  for (const sfl::Property p : before.columns())
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < before.view(p).components; ++c)
        ASSERT_EQ(before.value(p, i, c), after.value(p, i, c)) << "property " << int(p) << " surfel " << i;
  const auto flags = after.flags();
  for (std::size_t i = 0; i < after.size(); ++i)
    ASSERT_EQ((flags[i] & (1u << 27)) != 0, i >= n) << i;
  // An upsampled model is not upsampled again (its inserted surfels would be refined twice).
  const Result again = run("map -q " + path("up.sfl") + " --texture 0=" + texture("bricks.png") + " --upsample 2 -o " +
                           path("again.sfl"));
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("bit 27"), std::string::npos) << again.err;
  // run upsamples too, before its render.
  const Result ran = run("run -q " + std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/star.sfl --texture 0=" +
                         texture("bricks.png") + " --upsample 2 --render --size 100x100 -o " + path("ran.sfl"));
  ASSERT_EQ(ran.code, 0) << ran.err;
  EXPECT_GT(sfl::read_file(path("ran.sfl")).total_surfels(), n);
  EXPECT_TRUE(fs::exists(path("ran.png")));
}

TEST_F(SurfeltexCli, UpsampleRefusesMalformedFactorsAndBudgets) {
  const std::string common = "map -q " + std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/star.sfl --texture 0=" +
                             texture("bricks.png") + " -o " + path("u.sfl") + " --upsample";
  for (const char* bad : {" 0", " nan", " 1e9", " four", " 4 --max-surfels 0"}) {
    const Result r = run(common + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(path("u.sfl"))) << bad;
  }
  // A factor that does not fit the budget on this model is refused, naming the budget; auto is
  // widened to fit.
  const Result over = run(common + " 16 --max-surfels 20000");
  EXPECT_EQ(over.code, 1) << over.err;
  EXPECT_NE(over.err.find("--max-surfels"), std::string::npos) << over.err;
  const Result capped = run(common + "=auto --max-surfels 20000 --stats " + path("capped.json"));
  ASSERT_EQ(capped.code, 0) << capped.err;
  EXPECT_NE(capped.err.find("warning"), std::string::npos) << capped.err;
  const auto stats = nlohmann::json::parse(slurp(path("capped.json")))["inputs"][0]["upsample"];
  EXPECT_TRUE(stats["capped"].get<bool>());
  EXPECT_LE(sfl::read_file(path("u.sfl")).total_surfels(), 20000u);
}

// The automatic frame is reported, and a file written with it maps again to the same bytes:
// the frame is found from the model again, as the run that wrote the file found it.
TEST_F(SurfeltexCli, MappingAgainKeepsTheAutomaticFrame) {
  // An ellipsoid with semi-axes (1.5, 0.6, 0.5) turned 30 degrees about Z: its long axis lies
  // in the XY plane, off the coordinate axes.
  {
    std::ofstream out(path("ellipsoid.xyzn"));
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0)), c = std::cos(0.5236), s = std::sin(0.5236);
    const int n = 1500;
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
      const double x = r * std::cos(golden * i), y = r * std::sin(golden * i);
      const double px = 1.5 * x, py = 0.6 * y, pz = 0.5 * z; // the surface, and its normal below
      double nx = x / 1.5, ny = y / 0.6, nz = z / 0.5;
      const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      nx /= len, ny /= len, nz /= len;
      out << c * px - s * py << ' ' << s * px + c * py << ' ' << pz << ' ' << c * nx - s * ny << ' '
          << s * nx + c * ny << ' ' << nz << " 0.06\n";
    }
  }
  const std::string grid = " --texture 0=" + texture("uv_grid_numbered.png");
  const Result first = run("run " + path("ellipsoid.xyzn") + grid + " -o " + path("first.sfl") + " --stats " +
                           path("first.json"));
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_NE(first.out.find("pole 0.866,0.500,0.000 (auto), phi = 0 0.000,0.000,-1.000 (auto)"), std::string::npos)
      << first.out;
  const auto stats = nlohmann::json::parse(slurp(dir_ / "first.json"))["inputs"][0]["parameterization"];
  EXPECT_TRUE(stats["pole_automatic"].get<bool>());
  EXPECT_TRUE(stats["zero_automatic"].get<bool>());
  EXPECT_NEAR(stats["pole"][0].get<double>(), std::cos(0.5236), 1e-3);
  const Result again = run("map -q " + path("first.sfl") + grid + " -o " + path("again.sfl"));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(slurp(path("first.sfl")) == slurp(path("again.sfl"))) << "mapping the file again changed it";
  // A pole given wins and is reported as given.
  const Result given = run("run " + path("ellipsoid.xyzn") + grid + " --pole 0,0,1 --zero auto -o " +
                           path("given.sfl"));
  ASSERT_EQ(given.code, 0) << given.err;
  EXPECT_NE(given.out.find("pole 0.000,0.000,1.000, phi = 0 1.000,0.000,0.000 (auto)"), std::string::npos)
      << given.out;
  EXPECT_FALSE(slurp(path("given.sfl")) == slurp(path("first.sfl")));
  EXPECT_EQ(run("run " + path("ellipsoid.xyzn") + grid + " --pole 0,1 -o " + path("bad.sfl")).code, 2);
  EXPECT_EQ(run("run " + path("ellipsoid.xyzn") + grid + " --zero automatic -o " + path("bad.sfl")).code, 2);
}
