// Hostile inputs and outputs for every program (surfeltex, sfl2text, text2sfl), crafted at
// test time: FIFOs, device nodes, folders, image headers declaring huge images, PLY/OFF count
// bombs, outputs that are inputs by any spelling, batch name collisions, writes that fail.
// Every case must exit 1 or 2 with a message naming the file within the bounds of
// bounded_run.h; inputs and previous outputs stay byte for byte; no temporary file remains.
#include "bounded_run.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Strings = std::vector<std::string>;
using bounded_run::Result;
using bounded_run::slurp;

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string be32(std::uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xFF), char((v >> 8) & 0xFF), char(v & 0xFF)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

/// A 69-byte PNG whose header (with a valid CRC) declares width x height RGB pixels.
std::string huge_png(std::uint32_t width, std::uint32_t height) {
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5);
  // IDAT: a zlib stream of a few zero bytes, far fewer than the header promises
  const std::string idat("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10);
  return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("IDAT", idat) +
         png_chunk("IEND", "");
}

/// A real JPEG with the frame header's size patched to width x height.
std::string huge_jpeg(const fs::path& real, int width, int height) {
  std::string bytes = slurp(real);
  for (std::size_t i = 2; i + 9 < bytes.size(); ++i)
    if (std::uint8_t(bytes[i]) == 0xFF && (std::uint8_t(bytes[i + 1]) == 0xC0 || std::uint8_t(bytes[i + 1]) == 0xC2)) {
      bytes[i + 5] = char(height >> 8);
      bytes[i + 6] = char(height & 0xFF);
      bytes[i + 7] = char(width >> 8);
      bytes[i + 8] = char(width & 0xFF);
      return bytes;
    }
  ADD_FAILURE() << real << ": no JPEG frame header";
  return bytes;
}

class Hostile : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("surfeltex_hostile_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::copy_file(std::string(SURFELTEX_TEST_DATA_DIR) + "/models-sfl/sphere.sfl", path("a.sfl"));
    fs::copy_file(std::string(SURFELTEX_TEST_DATA_DIR) + "/models/sphere.xyzn", path("a.xyzn"));
    fs::copy_file(std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/bricks.png", path("t.png"));
    fs::create_symlink("a.sfl", path("link.sfl"));
    fs::create_hard_link(path("a.sfl"), path("hard.sfl"));
    ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0644), 0);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `program args` in the test folder (bounded_run::run).
  Result run(const std::string& program, const std::string& args, const std::string& setup = "") const {
    return bounded_run::run(dir_, program, args, setup);
  }
  Result surfeltex(const std::string& args, const std::string& setup = "") const {
    return run(SURFELTEX_EXE, args, setup);
  }

  /// The command fails with exit 1 or 2 (not by a signal or the timeout) naming `file`.
  void expect_refused(const std::string& program, const std::string& args, const std::string& file) const {
    const Result r = run(program, args);
    EXPECT_TRUE(r.code == 1 || r.code == 2) << program << " " << args << ": exit " << r.code << "\n" << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << program << " " << args << ": " << r.err;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Names in the test folder that look like temporary files of an atomic writer.
  std::vector<std::string> temporaries() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name[0] == '.' || name.find(".tmp") != std::string::npos) found.push_back(name);
    }
    return found;
  }

  fs::path dir_;
};

const std::string kSfl2text = SFL2TEXT_EXE;
const std::string kText2sfl = TEXT2SFL_EXE;

} // namespace

TEST_F(Hostile, FifosDevicesAndFoldersAsInputsAreRefusedAtOnce) {
  // /dev/null and a folder through every reader of the model, a FIFO and /dev/zero through some
  for (const std::string& bad : Strings{"/dev/null", "."}) {
    for (const std::string& args : Strings{"render -q " + bad + " -o r.png", "parameterize -q " + bad + " -o p.sfl", "import -q " + bad + " -o i.sfl",
          "quality -q " + bad, "run -q " + bad + " -t 0=t.png -o o.sfl", "map -q " + bad + " -t 0=t.png -o o.sfl",
          "evolve -q " + bad + " -o e.sfl --steps 1"})
      expect_refused(SURFELTEX_EXE, args, bad);
    for (const std::string& args : Strings{"--info " + bad, "--dump " + bad, "--json " + bad, "--columns position " + bad,
                                    bad + " p.txt n.txt"})
      expect_refused(kSfl2text, args, bad);
    expect_refused(kText2sfl, bad + " -o x.sfl", bad);
  }
  for (const std::string& bad : Strings{"fifo", "/dev/zero"}) {
    for (const std::string& args : Strings{"render -q " + bad + " -o r.png", "run -q " + bad + " -t 0=t.png -o o.sfl"})
      expect_refused(SURFELTEX_EXE, args, bad);
    for (const std::string& args : Strings{"--info " + bad, "--dump " + bad, "--json " + bad})
      expect_refused(kSfl2text, args, bad);
    expect_refused(kText2sfl, bad + " -o x.sfl", bad);
  }
  // the same for the files read beside the model: textures, anchors, meshes, curves
  for (const std::string& bad : Strings{"fifo", "/dev/zero"}) {
    expect_refused(SURFELTEX_EXE, "run -q a.sfl -t 0=" + bad + " -o o.sfl", bad);
    expect_refused(SURFELTEX_EXE, "map -q a.sfl -t 0=t.png --anchors " + bad + " -o o.sfl", bad);
    expect_refused(SURFELTEX_EXE, "parameterize -q a.sfl -o p.sfl --mesh " + bad, bad);
    expect_refused(SURFELTEX_EXE, "evolve2d " + bad + " --steps 1 -o out", bad);
  }
  // PLY and OBJ go through the gate too, not through Assimp's own file opening
  fs::create_symlink("fifo", path("fifo.obj"));
  fs::create_symlink("/dev/zero", path("zero.ply"));
  expect_refused(SURFELTEX_EXE, "import -q fifo.obj -o i.sfl", "fifo.obj");
  expect_refused(SURFELTEX_EXE, "import -q zero.ply -o i.sfl", "zero.ply");
  // and so does the reader of our own PLY files (which looks at the header first)
  fs::create_symlink("fifo", path("fifo.ply"));
  expect_refused(SURFELTEX_EXE, "map -q fifo.ply -t 0=t.png -o o.sfl", "fifo.ply");
  expect_refused(SURFELTEX_EXE, "import -q fifo.ply -o i.sfl", "fifo.ply");
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(Hostile, ABatchWithAFifoFinishesTheOtherInputs) {
  const Result r = surfeltex("render -q fifo a.sfl --out-dir out --size 64x64");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("fifo: is a FIFO"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "a.png"));
}

TEST_F(Hostile, HugeImageHeadersAreRefusedBeforeAnyPixelAndBeforeTheParameterization) {
  spit(dir_ / "huge.png", huge_png(100000, 100000));
  ASSERT_LT(fs::file_size(dir_ / "huge.png"), 100u);
  spit(dir_ / "huge.jpg", huge_jpeg(std::string(SURFELTEX_TEST_DATA_DIR) + "/textures/earth.jpg", 65500, 65500));
  for (const std::string& image : Strings{"huge.png", "huge.jpg"}) {
    for (const std::string& command : Strings{"run", "map"}) {
      const Result r = surfeltex(command + " -q a.sfl -t 0=" + image + " -o o.sfl");
      EXPECT_EQ(r.code, 1) << r.err;
      EXPECT_NE(r.err.find(image + ": the image declares"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("budget of 1073741824"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "o.sfl"));
    }
  }
  // the budget is an option: bricks.png (512 x 512 RGB) within the default, not within 1000
  const Result small = surfeltex("map -q a.sfl -t 0=t.png -o o.sfl --max-texels 1000");
  EXPECT_EQ(small.code, 1) << small.err;
  EXPECT_NE(small.err.find("t.png: the image declares"), std::string::npos) << small.err;
  EXPECT_EQ(surfeltex("map -q a.sfl -t 0=t.png -o o.sfl").code, 0);
  EXPECT_EQ(surfeltex("map -q a.sfl -t 0=t.png -o o.sfl --max-texels 0").code, 2);
}

TEST_F(Hostile, CountBombsAreRefusedBeforeAllocating) {
  spit(dir_ / "ascii.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "0 0 0\n3 0 0 0\n");
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                       "property float y\nproperty float z\nend_header\n";
  binary += std::string(12, '\0');
  spit(dir_ / "binary.ply", binary);
  spit(dir_ / "bad_count.ply", "ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nend_header\n");
  spit(dir_ / "bomb.off", "OFF\n1000000000 1000000000 0\n0 0 0\n3 0 0 0\n");
  // found by the PLY fuzzer: a face index past the vertices, an unknown property type
  spit(dir_ / "bad_index.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                               "0 0 0\n1 0 0\n0 1 0\n4 0 1 2 50331648\n");
  spit(dir_ / "bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty flobt y\n"
                              "end_header\n0 0\n");
  for (const std::string& model : Strings{"ascii.ply", "binary.ply", "bad_count.ply", "bomb.off", "bad_index.ply",
                                          "bad_type.ply"}) {
    const Result r = surfeltex("import -q " + model + " -o i.sfl");
    EXPECT_EQ(r.code, 1) << model << ": " << r.err;
    EXPECT_NE(r.err.find(model), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "i.sfl"));
  }
  // an OFF bomb as --mesh, too
  const Result mesh = surfeltex("parameterize -q a.sfl -o p.sfl --mesh bomb.off");
  EXPECT_EQ(mesh.code, 1) << mesh.err;
  EXPECT_NE(mesh.err.find("bomb.off"), std::string::npos) << mesh.err;
}

TEST_F(Hostile, NoOutputFlagOfAnyToolOverwritesAnInput) {
  const std::string model = slurp(dir_ / "a.sfl"), points = slurp(dir_ / "a.xyzn"), texture = slurp(dir_ / "t.png");
  spit(dir_ / "anchors.json", R"({"version": 1, "anchors": [{"surfel": 0, "uv": [0.5, 0.5]}]})");
  const std::string anchors = slurp(dir_ / "anchors.json");
  // a.sfl by every spelling: as given, ./, a symbolic link, a hard link, through the parent
  const Strings spellings = {"a.sfl", "./a.sfl", "link.sfl", "hard.sfl", "../" + dir_.filename().string() + "/a.sfl"};
  std::size_t next = 0;
  auto same = [&] { return spellings[next++ % spellings.size()]; };
  std::vector<std::pair<std::string, std::string>> cases; // program, arguments
  for (const std::string& spelling : spellings) {
    cases.emplace_back(SURFELTEX_EXE, "parameterize -q a.sfl -o " + spelling);
    cases.emplace_back(kSfl2text, "--json a.sfl -o " + spelling);
  }
  // every writing flag of every tool, the spellings taken in turn
  for (const std::string& command : Strings{"map -q a.sfl -t 0=t.png -o ", "run -q a.sfl -t 0=t.png -o ",
                                            "render -q a.sfl -o ", "evolve -q a.sfl --steps 1 -o "})
    cases.emplace_back(SURFELTEX_EXE, command + same());
  for (const std::string& flag : Strings{"--stats", "--state", "--tracked-text", "--slice-csv"})
    cases.emplace_back(SURFELTEX_EXE, "evolve -q a.sfl --steps 1 -o e.sfl " + flag + " " + same());
  for (const std::string& command : Strings{"parameterize -q a.sfl -o p.sfl", "map -q a.sfl -t 0=t.png -o p.sfl",
                                            "run -q a.sfl -t 0=t.png -o p.sfl", "render -q a.sfl -o p.png",
                                            "quality -q a.sfl"})
    cases.emplace_back(SURFELTEX_EXE, command + " --stats " + same());
  for (const std::string& mode : Strings{"--info", "--dump", "--columns position"})
    cases.emplace_back(kSfl2text, mode + " a.sfl -o " + same());
  cases.emplace_back(kSfl2text, "a.sfl " + same() + " n.txt");
  cases.emplace_back(kSfl2text, "a.sfl p.txt " + same());
  for (const std::string& spelling : Strings{"a.xyzn", "./a.xyzn"}) {
    cases.emplace_back(SURFELTEX_EXE, "import -q a.xyzn -o " + spelling);
    cases.emplace_back(kText2sfl, "a.xyzn -o " + spelling);
  }
  cases.emplace_back(SURFELTEX_EXE, "import -q a.xyzn -o p.sfl --stats ./a.xyzn");
  // textures and anchors: by -o, by --render (OUT.png) and by --stats
  cases.emplace_back(SURFELTEX_EXE, "run -q a.sfl -t 0=t.png -o t.sfl --render");
  cases.emplace_back(SURFELTEX_EXE, "map -q a.sfl -t 0=t.png --anchors anchors.json -o ./anchors.json");
  cases.emplace_back(SURFELTEX_EXE, "map -q a.sfl -t 0=t.png -o o.sfl --stats ./t.png");
  for (const auto& [program, args] : cases) {
    const Result r = run(program, args);
    EXPECT_EQ(r.code, 2) << program << " " << args << ": " << r.err;
    EXPECT_NE(r.err.find("refusing to overwrite an input"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_TRUE(slurp(dir_ / "a.sfl") == model);
  EXPECT_TRUE(slurp(dir_ / "a.xyzn") == points);
  EXPECT_TRUE(slurp(dir_ / "t.png") == texture);
  EXPECT_TRUE(slurp(dir_ / "anchors.json") == anchors);
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.sfl"));
  for (const char* never : {"p.sfl", "p.png", "o.sfl", "e.sfl", "t.sfl", "p.txt", "n.txt"})
    EXPECT_FALSE(fs::exists(dir_ / never)) << never;
  EXPECT_TRUE(temporaries().empty());
}

TEST_F(Hostile, OutputsOfOneRunMustDiffer) {
  for (const std::string& args : Strings{"run -q a.sfl -t 0=t.png -o o.sfl --stats o.sfl", "run -q a.sfl -t 0=t.png -o o.png --render",
                                      "evolve -q a.sfl --steps 1 -o e.sfl --stats ./e.sfl",
                                      "run -q a.sfl a.sfl -t 0=t.png --out-dir out"}) {
    const Result r = surfeltex(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("is also the output"), std::string::npos) << args << ": " << r.err;
  }
  const Result sfl2text = run(kSfl2text, "a.sfl p.txt ./p.txt");
  EXPECT_EQ(sfl2text.code, 2) << sfl2text.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.txt"));
}

TEST_F(Hostile, DeviceNodesAreNeverReplacedByOutputs) {
  for (const auto& [program, args] : std::vector<std::pair<std::string, std::string>>{
           {SURFELTEX_EXE, "parameterize -q a.sfl -o /dev/null"},
           {SURFELTEX_EXE, "render -q a.sfl -o /dev/null"},
           {SURFELTEX_EXE, "quality -q a.sfl --stats /dev/null"},
           {SURFELTEX_EXE, "render -q a.sfl -o r.png --stats /dev/null"},
           {SURFELTEX_EXE, "evolve -q a.sfl --steps 1 -o /dev/null"},
           {SURFELTEX_EXE, "import -q a.xyzn -o fifo"},
           {kSfl2text, "--dump a.sfl -o /dev/null"},
           {kSfl2text, "a.sfl /dev/null n.txt"},
           {kText2sfl, "a.xyzn -o /dev/null"}}) {
    const Result r = run(program, args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("not a regular file; refusing to write over it"), std::string::npos) << args << ": " << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  ASSERT_EQ(::lstat(path("fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST_F(Hostile, BatchNameCollisionsAreRefusedUpFrontNamingBothInputs) {
  fs::create_directories(dir_ / "d1");
  fs::create_directories(dir_ / "d2");
  fs::copy_file(dir_ / "a.sfl", dir_ / "d1" / "m.sfl");
  fs::copy_file(dir_ / "a.sfl", dir_ / "d2" / "m.sfl");
  for (const std::string& command : Strings{"run -t 0=t.png", "map -t 0=t.png", "parameterize", "render"}) {
    const Result r = surfeltex(command + " -q d1/m.sfl d2/m.sfl --out-dir od");
    EXPECT_EQ(r.code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("the inputs d1/m.sfl and d2/m.sfl would both write od/m."), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "od"));
  }
  EXPECT_EQ(surfeltex("parameterize -q d1/m.sfl d2/m.sfl").code, 0); // beside each input: distinct
  EXPECT_TRUE(fs::exists(dir_ / "d1" / "m.param.sfl"));
  EXPECT_TRUE(fs::exists(dir_ / "d2" / "m.param.sfl"));
}

TEST_F(Hostile, TheDemoRefusesAnOutputLinkedToItsTexture) {
  fs::create_directories(dir_ / "data" / "models");
  fs::create_directories(dir_ / "data" / "textures");
  fs::create_directories(dir_ / "out");
  fs::copy_file(std::string(SURFELTEX_DATA_DIR) + "/models/star.sfl", dir_ / "data" / "models" / "star.sfl");
  for (const char* t : {"earth.jpg", "uv_grid_numbered.png"})
    fs::copy_file(std::string(SURFELTEX_DATA_DIR) + "/textures/" + t, dir_ / "data" / "textures" / t);
  fs::create_symlink("../data/textures/earth.jpg", dir_ / "out" / "star_front.png");
  const std::string earth = slurp(dir_ / "data" / "textures" / "earth.jpg");
  const Result r = surfeltex("demo -q --data-dir data --out-dir out");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("star_front.png: is the input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "data" / "textures" / "earth.jpg"), earth);
}

TEST_F(Hostile, AFailedWriteKeepsThePreviousFileAndLeavesNoTemporary) {
  // A file size limit of 4 KiB (SIGXFSZ ignored, so write() fails with EFBIG) stands in for a
  // full disk: every writer must notice, exit 1 and leave the previous file as it was.
  const std::string limit = "trap '' XFSZ; ulimit -f 4";
  spit(dir_ / "big.txt", slurp(dir_ / "a.xyzn"));
  struct Case {
    std::string program, args, output;
  };
  std::string many_inputs;
  for (int k = 0; k < 30; ++k) many_inputs += " a.sfl";
  const std::vector<Case> cases = {
      {SURFELTEX_EXE, "parameterize -q a.sfl -o out.sfl", "out.sfl"},
      {SURFELTEX_EXE, "import -q a.xyzn -o out.sfl", "out.sfl"},
      {SURFELTEX_EXE, "map -q a.sfl -t 0=t.png -o out.sfl", "out.sfl"},
      {SURFELTEX_EXE, "render -q a.sfl -o out.png --size 400x400", "out.png"},
      {SURFELTEX_EXE, "render -q a.sfl -o out.tif --size 400x400", "out.tif"},
      {SURFELTEX_EXE, "quality -q" + many_inputs + " --stats out.json", "out.json"},
      {SURFELTEX_EXE, "evolve -q a.sfl --steps 1 --resolution 16 -o out.sfl", "out.sfl"},
      {kSfl2text, "--dump a.sfl -o out.txt", "out.txt"},
      {kSfl2text, "--json a.sfl -o out.txt", "out.txt"},
      {kText2sfl, "big.txt -o out.sfl", "out.sfl"},
  };
  for (const Case& c : cases) {
    spit(dir_ / c.output, "previous");
    const Result r = run(c.program, c.args, limit);
    EXPECT_EQ(r.code, 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.output), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(slurp(dir_ / c.output), "previous") << c.args;
    EXPECT_TRUE(temporaries().empty()) << c.args << ": " << temporaries().front();
  }
  // without the limit the same commands succeed (the limit, not the command, failed them)
  const Result fine = surfeltex("render -q a.sfl -o out.png --size 400x400");
  EXPECT_EQ(fine.code, 0) << fine.err;
  EXPECT_NE(slurp(dir_ / "out.png"), "previous");
}
