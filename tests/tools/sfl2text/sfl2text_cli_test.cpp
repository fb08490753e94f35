// sfl2text / text2sfl as a user runs them: outputs, exit codes, error messages.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sfl/sfl.h"
#include "test_util.h"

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

/// Runs `exe args` under `timeout 10` (exit 124 if a program hangs); `prefix` goes before
/// the command in the shell (a `cd`, a `ulimit`).
Result run(const std::string& exe, const std::string& args, const std::string& prefix = "") {
  static int n = 0;
  fs::path out = tmp() / ("out" + std::to_string(n)), err = tmp() / ("err" + std::to_string(n));
  ++n;
  std::string cmd = prefix + "timeout 10 '" + exe + "' " + args + " > '" + out.string() +
                    "' 2> '" + err.string() + "'";
  int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}
Result sfl2text(const std::string& args, const std::string& prefix = "") {
  return run(SFL2TEXT_EXE, args, prefix);
}
Result text2sfl(const std::string& args, const std::string& prefix = "") {
  return run(TEXT2SFL_EXE, args, prefix);
}
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// A fresh folder for one test.
fs::path folder(const std::string& name) {
  fs::path d = tmp() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> folder_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Every mode of sfl2text on `in`, with `-o` or the two outputs in `dir`.
std::vector<std::string> every_mode(const fs::path& in, const fs::path& dir) {
  return {"--info " + q(in), "--dump " + q(in), "--json " + q(in), "--columns position " + q(in),
          q(in) + " " + q(dir / "p.txt") + " " + q(dir / "n.txt")};
}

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
  EXPECT_EQ(sfl2text("--info -o x.txt " + q(kData / "sfl/multi_set.sfl") + " y.txt").code, 2);
  EXPECT_EQ(sfl2text("-o x.txt " + q(kData / "sfl/multi_set.sfl") + " p.txt n.txt").code, 2);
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

TEST(Sfl2Text, InputsThatAreNotRegularFilesAreRefusedAtOnce) {
  fs::path dir = folder("not_regular");
  fs::path fifo = dir / "pipe.sfl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::pair<fs::path, std::string> inputs[] = {
      {fifo, "is a FIFO (named pipe), not a regular file"},
      {"/dev/zero", "is a character device, not a regular file"},
      {dir, "is a directory, not a regular file"},
  };
  for (const auto& [in, what] : inputs) {
    for (const std::string& args : every_mode(in, dir)) {
      Result r = sfl2text(args);
      EXPECT_EQ(r.code, 1) << args << ": " << r.err;  // 124: it blocked
      EXPECT_EQ(r.err, "sfl2text: error: " + in.string() + ": " + what + "\n") << args;
    }
    Result t = text2sfl(q(in) + " -o " + q(dir / "t.sfl"));
    EXPECT_EQ(t.code, 1) << t.err;
    EXPECT_EQ(t.err, "text2sfl: error: " + in.string() + ": " + what + "\n");
  }
  // Standard input as a pipe.
  Result piped = run(SFL2TEXT_EXE, "--dump /dev/stdin", "echo GFLF | ");
  EXPECT_EQ(piped.code, 1);
  EXPECT_NE(piped.err.find("/dev/stdin: is a FIFO"), std::string::npos) << piped.err;
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"pipe.sfl"});
}

TEST(Sfl2Text, OutputsThatWouldReplaceAnInputOrADeviceAreRefused) {
  fs::path dir = folder("overwrite");
  fs::path in = dir / "a.sfl", link = dir / "link.sfl", fifo = dir / "pipe.txt";
  fs::copy_file(kData / "sfl/multi_set.sfl", in);
  fs::create_symlink(in, link);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string original = slurp(in);
  const std::string same = "is the input " + in.string() + " (the same file); refusing to overwrite an input";
  const std::string device = "exists and is a character device, not a regular file; refusing to write over it";
  struct Case {
    std::string args, output, what;
    fs::path cwd = {};
  };
  std::vector<Case> cases;
  for (const char* mode : {"--info", "--dump", "--json", "--columns position"}) {
    cases.push_back({std::string(mode) + " " + q(in) + " -o " + q(in), in.string(), same});
    cases.push_back({std::string(mode) + " " + q(in) + " -o " + q(link), link.string(), same});
    cases.push_back({std::string(mode) + " a.sfl -o ./a.sfl", "./a.sfl", "refusing to overwrite an input", dir});
    cases.push_back({std::string(mode) + " " + q(in) + " -o /dev/null", "/dev/null", device});
    cases.push_back({std::string(mode) + " " + q(in) + " -o " + q(fifo), fifo.string(),
                     "exists and is a FIFO (named pipe)"});
    cases.push_back({std::string(mode) + " " + q(in) + " -o " + q(dir), dir.string(),
                     "exists and is a directory"});
  }
  cases.push_back({q(in) + " " + q(in) + " " + q(dir / "n.txt"), in.string(), same});
  cases.push_back({q(in) + " " + q(dir / "p.txt") + " " + q(in), in.string(), same});
  cases.push_back({q(in) + " " + q(dir / "p.txt") + " /dev/null", "/dev/null", device});
  cases.push_back({"a.sfl p.txt ./p.txt", "./p.txt", "is also the output p.txt of this run", dir});
  for (const Case& c : cases) {
    Result r = sfl2text(c.args, c.cwd.empty() ? std::string() : "cd " + q(c.cwd) + " && ");
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("sfl2text: error: " + c.output + ": ", 0), 0u) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
  fs::path text = dir / "t.txt";
  std::ofstream(text) << "0 0 0 0 0 1 0.5\n";
  for (const auto& [args, output, cwd] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {q(text) + " -o " + q(text), text.string(), ""},
           {"t.txt -o ./t.txt", "./t.txt", dir.string()},
           {q(text) + " -o /dev/null", "/dev/null", ""},
           {q(text) + " -o " + q(in), "", ""}}) {
    Result r = text2sfl(args, cwd.empty() ? "" : "cd " + q(cwd) + " && ");
    if (output.empty()) {  // replacing another file is fine
      EXPECT_EQ(r.code, 0) << r.err;
      continue;
    }
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("text2sfl: error: " + output + ": ", 0), 0u) << r.err;
  }
  EXPECT_EQ(slurp(text), "0 0 0 0 0 1 0.5\n");
  fs::copy_file(kData / "sfl/multi_set.sfl", in, fs::copy_options::overwrite_existing);
  EXPECT_EQ(slurp(in), original);
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"a.sfl", "link.sfl", "pipe.txt", "t.txt"}));
}

TEST(Sfl2Text, AFailedWriteKeepsThePreviousOutputAndNoTemporaryFile) {
  fs::path dir = folder("write_failure");
  fs::path big = dir / "big.sfl", out = dir / "out.txt";
  sfl::write_file(big, sfl::make_scene({sfl::Property::Position, sfl::Property::Normal}, 20000));
  std::ofstream(out) << "previous\n";
  // Files may not grow beyond 16 KiB; SIGXFSZ ignored, so writes fail with EFBIG.
  const std::string limit = "trap '' XFSZ; ulimit -f 16; ";
  for (const char* mode : {"--dump", "--json", "--columns position,normal", "--info"}) {
    Result r = run(SFL2TEXT_EXE, std::string(mode) + " " + q(big) + " -o " + q(out), limit);
    if (std::string(mode) == "--info") {  // a summary is small enough
      EXPECT_EQ(r.code, 0) << r.err;
      std::ofstream(out) << "previous\n";
      continue;
    }
    EXPECT_EQ(r.code, 1) << mode << ": " << r.err;
    EXPECT_EQ(r.err.rfind("sfl2text: error: " + out.string() + ": write failed: File too large", 0), 0u)
        << r.err;
    EXPECT_EQ(slurp(out), "previous\n");
  }
  Result two = run(SFL2TEXT_EXE, q(big) + " " + q(dir / "p.txt") + " " + q(dir / "n.txt"), limit);
  EXPECT_EQ(two.code, 1) << two.err;
  fs::path xyzn = dir / "m.xyzn";
  {
    std::ofstream f(xyzn);
    for (int i = 0; i < 5000; ++i) f << i << " 0 0 0 0 1 0.5\n";
  }
  fs::path sfl_out = dir / "m.sfl";
  std::ofstream(sfl_out) << "previous\n";
  Result t = run(TEXT2SFL_EXE, q(xyzn) + " -o " + q(sfl_out), limit);
  EXPECT_EQ(t.code, 1) << t.err;
  EXPECT_EQ(t.err.rfind("text2sfl: error: " + sfl_out.string() + ": write failed: File too large", 0), 0u)
      << t.err;
  EXPECT_EQ(slurp(sfl_out), "previous\n");
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"big.sfl", "m.sfl", "m.xyzn", "out.txt"}));
}

TEST(Sfl2Text, StandardOutputOnAFullDeviceFails) {
  std::string cmd = "timeout 10 '" + std::string(SFL2TEXT_EXE) + "' --dump " +
                    q(kData / "sfl/multi_set.sfl") + " > /dev/full 2> " + q(tmp() / "full.err");
  int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  EXPECT_EQ(slurp(tmp() / "full.err"),
            "sfl2text: error: <stdout>: write failed: No space left on device (byte 0)\n");
}

TEST(Sfl2Text, JsonTranscodesLatin1StringsAndKeepsTheSignOfInfinities) {
  fs::path dir = folder("json");
  sfl::Scene s = sfl::make_scene({sfl::Property::Position, sfl::Property::Radius}, 3);
  s.header.title = "Caf\xe9 \xabm\xe9tal\xbb";      // Latin-1
  s.header.author = "Zo\xc3\xab";                     // UTF-8 stays as it is
  s.sets[0].identifier = "M\xfcnchen";
  s.header.description = "tab\there, \"quoted\", back\\slash, \x01";
  auto p = s.sets[0].mutable_default_resolution().mutable_positions();
  auto rad = s.sets[0].mutable_default_resolution().mutable_radii();
  p[0] = {INFINITY, -INFINITY, NAN};
  p[1] = {-0.0f, 1.5f, -2.0f};
  rad[2] = -INFINITY;
  sfl::write_file(dir / "odd.sfl", s);
  Result r = sfl2text("--json " + q(dir / "odd.sfl"));
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["header"]["title"], "Caf\u00e9 \u00abm\u00e9tal\u00bb");
  EXPECT_EQ(j["header"]["author"], "Zo\u00eb");
  EXPECT_EQ(j["surfel_sets"][0]["identifier"], "M\u00fcnchen");
  EXPECT_EQ(j["header"]["description"], *s.header.description);
  auto cols = j["surfel_sets"][0]["resolutions"][0]["columns"];
  EXPECT_EQ(cols["position"][0], nlohmann::json({"inf", "-inf", "nan"}));
  ASSERT_TRUE(cols["position"][1][0].is_number());
  EXPECT_TRUE(std::signbit(cols["position"][1][0].get<double>()));
  EXPECT_EQ(cols["position"][1][1], 1.5);
  EXPECT_EQ(cols["radius"][2], "-inf");
  EXPECT_EQ(cols["radius"][0], 0.0);
}

TEST(Sfl2Text, TheThreeToleratedMalformationsAreReadWithAWarning) {
  fs::path dir = folder("tolerated");
  sfl::Scene s = sfl::make_scene({sfl::Property::Position}, 2);
  s.header.title = "sample";
  s.sets[0].identifier = "points cloud";
  const std::vector<std::uint8_t> good = sfl::write_memory(s);
  struct Case {
    std::string name;
    std::uint16_t tag, type;
    bool patch_type;  // else the count drops the NUL
    std::string warning;
  };
  const Case cases[] = {
      {"no_nul.sfl", 0x0162, 8, false,
       "SURFEL_SET_IDENTIFIER (tag 0x0162) is stored as 12 ASCII without a terminating NUL"},
      {"float_sets.sfl", 0x0130, 4, true, "NUM_SURFEL_SETS (tag 0x0130) is stored as 1 FLOAT"},
      {"type_99.sfl", 0x0100, 8, true, "TITLE (tag 0x0100) has the unknown type code 99"},
  };
  for (const Case& c : cases) {
    std::vector<std::uint8_t> b = good;
    std::size_t at = sfl_test::find_entry(b, c.tag, c.type);
    ASSERT_NE(at, std::string::npos);
    if (!c.patch_type) sfl_test::put32(b, at + 4, 12);
    else sfl_test::put16(b, at + 2, c.tag == 0x0130 ? 6 : 99);
    fs::path f = dir / c.name;
    sfl_test::write_bytes(f, b);
    for (const std::string& args : every_mode(f, dir)) {
      Result r = sfl2text(args);
      EXPECT_EQ(r.code, 0) << args << ": " << r.err;
      EXPECT_EQ(r.err.rfind("sfl2text: warning: " + f.string() + ": ", 0), 0u) << args << ": " << r.err;
      EXPECT_NE(r.err.find(c.warning), std::string::npos) << args << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
  Result plain = sfl2text("--info " + q(kData / "sfl/multi_set.sfl"));
  EXPECT_TRUE(plain.err.empty()) << plain.err;
}

TEST(Sfl2Text, StreamedModesMatchTheWholeFileOverManyChunks) {
  // 150,000 surfels: more than two chunks of every streaming mode, with cubic-16 normals
  // including undecodable codes (face 7) at the chunk borders.
  fs::path dir = folder("streamed");
  sfl::PropertySet props({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius,
                          sfl::Property::DiffuseColor},
                         sfl::NormalCompression::Cubic16, sfl::ColorModel::Rgb);
  const std::size_t n = 150000;
  sfl::Scene s = sfl::make_scene(props, n);
  sfl::Resolution& r = s.sets[0].mutable_default_resolution();
  auto pos = r.mutable_positions();
  auto rad = r.mutable_radii();
  std::vector<std::uint32_t> codes(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 0.001;
    pos[i] = {static_cast<float>(std::cos(t)), static_cast<float>(std::sin(t)), static_cast<float>(t)};
    rad[i] = static_cast<float>(i) * 1e-7f;
    codes[i] = sfl::encode_normal(sfl::NormalCompression::Cubic16, std::cos(t), 0.5, std::sin(t));
  }
  for (std::size_t i : {16383u, 16384u, 65535u, 65536u, 131072u}) codes[i] = 0xFFFF;  // face 7
  r.set_normal_codes(sfl::NormalCompression::Cubic16, codes);
  fs::path f = dir / "many.sfl";
  sfl::write_file(f, s);
  const sfl::Scene back = sfl::read_file(f);

  Result dump = sfl2text("--dump " + q(f) + " -o " + q(dir / "dump.txt"));
  ASSERT_EQ(dump.code, 0) << dump.err;
  EXPECT_TRUE(slurp(dir / "dump.txt") == sfl::dump(back));

  Result cols = sfl2text("--columns position,radius,diffuse_color,flags " + q(f));
  ASSERT_EQ(cols.code, 0) << cols.err;
  std::string expected;
  const sfl::Resolution& b = back.sets[0].default_resolution();
  for (std::size_t i = 0; i < n; ++i) {
    for (double v : {b.value(sfl::Property::Position, i, 0), b.value(sfl::Property::Position, i, 1),
                     b.value(sfl::Property::Position, i, 2), b.value(sfl::Property::Radius, i, 0)}) {
      char t[64];
      std::snprintf(t, sizeof t, "%.9g ", v);
      expected += t;
    }
    expected += "0 0 0 255 0\n";  // colour 0 0 0 + alpha, no flags stored
  }
  EXPECT_TRUE(cols.out == expected);

  Result two = sfl2text(q(f) + " " + q(dir / "p.txt") + " " + q(dir / "n.txt"));
  ASSERT_EQ(two.code, 0) << two.err;
  std::istringstream nl(slurp(dir / "n.txt"));
  std::string line;
  std::size_t i = 0;
  for (; std::getline(nl, line); ++i) {
    const sfl::Vec3f v = b.normals()[i];
    char t[128];
    std::snprintf(t, sizeof t, "%.9g %.9g %.9g", v.x, v.y, v.z);
    if (line != t) {
      ADD_FAILURE() << "normal " << i << ": " << line << " vs " << t;
      break;
    }
  }
  EXPECT_EQ(i, n);
  Result js = sfl2text("--json " + q(f));
  ASSERT_EQ(js.code, 0) << js.err;
  auto j = nlohmann::json::parse(js.out);
  auto columns = j["surfel_sets"][0]["resolutions"][0]["columns"];
  ASSERT_EQ(columns["position"].size(), n);
  ASSERT_EQ(columns["normal"].size(), n);
  for (std::size_t k : {0u, 65535u, 65536u, 131072u, 149999u}) {
    EXPECT_EQ(columns["position"][k][2].get<float>(), b.positions()[k].z) << k;
    EXPECT_EQ(columns["normal"][k][0].get<float>(), b.normals()[k].x) << k;
    EXPECT_EQ(columns["radius"][k].get<float>(), b.radii()[k]) << k;
  }
  Result info = sfl2text("--info " + q(f));
  EXPECT_NE(info.out.find("resolution 0: 150000 surfels, positions in "), std::string::npos) << info.out;
}

TEST(Text2Sfl, NonFiniteAndOutOfRangeNumbersAreRefusedWithTheLine) {
  fs::path dir = folder("text_nan");
  const std::pair<std::string, std::string> cases[] = {
      {"0 0 nan 0 0 1 0.5\n", "line 1: expected a finite number, found 'nan' (byte 4)"},
      {"0 0 0 0 0 1 0.5\n1 1 1 0 0 1 -inf\n", "line 2: expected a finite number, found '-inf'"},
      {"0 0 0 0 0 1 0.5\n\n0 0 0 0 0 1 +INFINITY\n", "line 3: expected a finite number, found 'INFINITY'"},
      {"1e39 0 0 0 0 1 0.5\n", "line 1: 1e39 is beyond the float range of SFL (byte 0)"},
      {"0 1e999 0 0 0 1 0.5\n", "line 1: 1e999 is beyond the float range of SFL (byte 2)"},
  };
  for (const auto& [text, what] : cases) {
    fs::path in = dir / "in.txt";
    std::ofstream(in) << text;
    Result r = text2sfl(q(in) + " -o " + q(dir / "out.sfl"));
    EXPECT_EQ(r.code, 1) << text;
    EXPECT_EQ(r.err.rfind("text2sfl: error: " + in.string() + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.sfl"));
  }
}

}  // namespace
