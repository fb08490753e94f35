// sfl2text / text2sfl as a user runs them: outputs, exit codes, error messages.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sfl/sfl.h"

namespace {

namespace fs = std::filesystem;
const fs::path kData = SURFELTEX_TEST_DATA_DIR;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

fs::path tmp() {
  static fs::path d = [] {
    auto p = fs::temp_directory_path() / ("sfl2text_test_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

Result run(const std::string& exe, const std::string& args) {
  static int n = 0;
  fs::path out = tmp() / ("out" + std::to_string(n)), err = tmp() / ("err" + std::to_string(n));
  ++n;
  std::string cmd = "'" + exe + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}
Result sfl2text(const std::string& args) { return run(SFL2TEXT_EXE, args); }
Result text2sfl(const std::string& args) { return run(TEXT2SFL_EXE, args); }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(Sfl2Text, DumpIsByteIdenticalToEveryGoldenDump) {
  int n = 0;
  for (const char* dir : {"sfl", "models-sfl"})
    for (const auto& e : fs::directory_iterator(kData / dir)) {
      if (e.path().extension() != ".sfl") continue;
      fs::path dump = e.path();
      dump.replace_extension(".dump.txt");
      if (!fs::exists(dump)) continue;
      Result r = sfl2text("--dump " + q(e.path()));
      EXPECT_EQ(r.code, 0) << r.err;
      EXPECT_TRUE(r.out == slurp(dump)) << e.path();
      ++n;
    }
  EXPECT_GE(n, 7);
}

TEST(Sfl2Text, PositionsAndNormalsFiles) {
  fs::path pos = tmp() / "pos.txt", nrm = tmp() / "nrm.txt";
  Result r = sfl2text(q(kData / "sfl/multi_set.sfl") + " " + q(pos) + " " + q(nrm));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream p(slurp(pos)), n(slurp(nrm));
  std::vector<std::string> pl, nl;
  for (std::string l; std::getline(p, l);) pl.push_back(l);
  for (std::string l; std::getline(n, l);) nl.push_back(l);
  ASSERT_EQ(pl.size(), 9u);  // 3 + 4 + 2 surfels, every set in file order
  ASSERT_EQ(nl.size(), 9u);
  EXPECT_EQ(pl[0], "0 0 0");
  EXPECT_EQ(pl[2], "2 4 -2");
  EXPECT_EQ(pl[3], "-0.511451185 0.306498617 -0.802792788");
  EXPECT_EQ(pl[8], "-1 0.5 0.5");
  EXPECT_EQ(nl[0], "0 0 0");  // set without normals: the default
  sfl::Scene s = sfl::read_file(kData / "sfl/multi_set.sfl");
  float x, y, z;
  ASSERT_EQ(std::sscanf(nl[3].c_str(), "%g %g %g", &x, &y, &z), 3);
  EXPECT_EQ(x, s.sets[1].default_resolution().normals()[0].x);
}

TEST(Sfl2Text, ColumnsWithDefaultsAndSelection) {
  Result r = sfl2text("--columns position,flags,diffuse_color,radius " + q(kData / "sfl/multi_set.sfl"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[1], "1 1 -1 0 0 0 0 255 0");            // set 0 lacks flags, colour, radius
  const std::string tail = " 0 0 40 200 255 0.100000001";  // flags 0, RGB + alpha 255, radius
  EXPECT_EQ(lines[3].substr(lines[3].size() - tail.size()), tail);
  EXPECT_EQ(lines[8], "-1 0.5 0.5 2 101 101 101 255 0");  // L colour model, flags 2
  Result one = sfl2text("--columns texture_uv --set 2 -o " + q(tmp() / "uv.txt") + " " +
                     q(kData / "sfl/multi_set.sfl"));
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(slurp(tmp() / "uv.txt"), "0 1\n1 0\n");
  Result lod = sfl2text("--columns position --resolution 2 " + q(kData / "sfl/multi_resolution.sfl"));
  ASSERT_EQ(lod.code, 0);
  EXPECT_EQ(std::count(lod.out.begin(), lod.out.end(), '\n'), 1);
  EXPECT_EQ(sfl2text("--columns position --set 7 " + q(kData / "sfl/multi_set.sfl")).code, 1);
}

TEST(Sfl2Text, InfoAndJson) {
  Result info = sfl2text("--info " + q(kData / "sfl/multi_set.sfl"));
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("title: three objects"), std::string::npos);
  EXPECT_NE(info.out.find("surfel sets: 3"), std::string::npos);
  EXPECT_NE(info.out.find("\"disc patch\""), std::string::npos);
  EXPECT_NE(info.out.find("normal compression: CUBIC_16"), std::string::npos);
  EXPECT_NE(info.out.find("resolution 0: 4 surfels"), std::string::npos);
  Result js = sfl2text("--json " + q(kData / "sfl/multi_set.sfl"));
  ASSERT_EQ(js.code, 0) << js.err;
  auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["header"]["title"], "three objects");
  ASSERT_EQ(j["surfel_sets"].size(), 3u);
  EXPECT_EQ(j["surfel_sets"][2]["identifier"], "surfelSet02");
  EXPECT_EQ(j["surfel_sets"][2]["color_model"], "L");
  auto cols = j["surfel_sets"][1]["resolutions"][0]["columns"];
  EXPECT_EQ(cols["position"].size(), 4u);
  EXPECT_EQ(cols["diffuse_color"][1][0], 80);
  EXPECT_FLOAT_EQ(cols["radius"][3].get<float>(), 0.4f);
}

TEST(Sfl2Text, ExitCodesAndErrorMessages) {
  EXPECT_EQ(sfl2text("--help").code, 0);
  EXPECT_EQ(sfl2text("").code, 2);
  EXPECT_EQ(sfl2text("--bogus x.sfl").code, 2);
  EXPECT_EQ(sfl2text("--columns colour " + q(kData / "sfl/multi_set.sfl")).code, 2);
  EXPECT_EQ(sfl2text("--info --dump " + q(kData / "sfl/multi_set.sfl")).code, 2);
  Result missing = sfl2text("--info /nonexistent.sfl");
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(missing.err.rfind("sfl2text: error: /nonexistent.sfl: ", 0), 0u) << missing.err;
  // A damaged file: exit 1, "sfl2text: error: FILE: WHAT (byte N)".
  std::string bytes = slurp(kData / "sfl/ps3d_typical.sfl");
  fs::path cut = tmp() / "cut.sfl";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 400);
  for (const char* mode : {"--info", "--json", "--columns position", "--dump"}) {
    Result r = sfl2text(std::string(mode) + " " + q(cut));
    EXPECT_EQ(r.code, 1) << mode;
    EXPECT_EQ(r.err.rfind("sfl2text: error: " + cut.string() + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("(byte "), std::string::npos) << r.err;
  }
  // The dump still shows what the original library would have printed.
  Result d = sfl2text("--dump " + q(cut));
  EXPECT_NE(d.out.find("ERROR: beginSurfel failed at surfel"), std::string::npos) << d.out;
}

TEST(Text2Sfl, ReproducesTheSharedModelsByteForByte) {
  for (const char* name : {"sphere", "spot", "bunny_coarse", "triceratops"}) {
    fs::path out = tmp() / (std::string(name) + ".sfl");
    Result r = text2sfl(q(kData / "models" / (std::string(name) + ".xyzn")) + " -o " + q(out));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(slurp(out) == slurp(kData / "models-sfl" / (std::string(name) + ".sfl"))) << name;
  }
}

TEST(Text2Sfl, BadInputAndUsage) {
  EXPECT_EQ(text2sfl("--help").code, 0);
  EXPECT_EQ(text2sfl("").code, 2);
  fs::path bad = tmp() / "bad.txt";
  std::ofstream(bad) << "1 2 3 0 0 1 0.5\n1 2 3 0 0\n";
  Result r = text2sfl(q(bad) + " -o " + q(tmp() / "bad.sfl"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("line 2: expected 7 or 10 numbers"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(byte 16)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp() / "bad.sfl"));
  fs::path color = tmp() / "color.txt";
  std::ofstream(color) << "1 2 3 0 0 1 0.5 10 20 300\n";
  EXPECT_EQ(text2sfl(q(color) + " -o " + q(tmp() / "c.sfl")).code, 1);
  fs::path good = tmp() / "good.txt";
  std::ofstream(good) << "# comment\n1 2 3 0 0 1 0.5 10 20 30\n\n-1 -2 -3 1 0 0 0.25 1 2 3\n";
  ASSERT_EQ(text2sfl(q(good) + " -o " + q(tmp() / "good.sfl")).code, 0);
  sfl::Scene s = sfl::read_file(tmp() / "good.sfl");
  const auto& res = s.sets.at(0).default_resolution();
  ASSERT_EQ(res.size(), 2u);
  EXPECT_EQ(res.positions()[1], (sfl::Vec3f{-1, -2, -3}));
  EXPECT_EQ(res.diffuse_colors()[0], (sfl::Rgba8{10, 20, 30, 255}));
  EXPECT_EQ(s.sets[0].properties().normal_compression(), sfl::NormalCompression::Cubic32);
  EXPECT_EQ(*s.sets[0].identifier, "good");
  EXPECT_GT(res.normals()[1].x, 0.9999f);
}

}  // namespace
