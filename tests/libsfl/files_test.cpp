// The file gates of sfl/files.h: inputs that are not regular files are refused at once
// (a FIFO never blocks), outputs that would replace an input or a device are refused,
// and a failed write (file size limit in a child process) leaves the previous file and
// no temporary file behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>

#include "sfl/sfl.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

/// Fails the test (SIGALRM ends the process) instead of hanging when a gate blocks.
struct Deadline {
  explicit Deadline(unsigned seconds) { ::alarm(seconds); }
  ~Deadline() { ::alarm(0); }
};

/// Expects `f` to throw an sfl::Error of `kind` whose message names `file` and contains `what`.
void expect_error(const std::function<void()>& f, sfl::ErrorKind kind, const fs::path& file,
                  const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << file << ", expected: " << what;
  } catch (const sfl::Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(e.file(), file.string()) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": ", 0), 0u) << e.what();
    EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
  }
}

/// Every way of reading `path` is refused as bad input mentioning `what`.
void expect_every_reader_refuses(const fs::path& path, const std::string& what) {
  const auto bad = sfl::ErrorKind::BadInput;
  expect_error([&] { sfl::check_input_file(path); }, bad, path, what);
  expect_error([&] { sfl::InputFile f(path); }, bad, path, what);
  expect_error([&] { sfl::read_file(path); }, bad, path, what);
  expect_error([&] { sfl::StreamReader r(path); }, bad, path, what);
  expect_error([&] { sfl::dump_file(path, [](std::string_view) {}); }, bad, path, what);
}

std::vector<std::string> folder_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(InputGate, AFifoIsRefusedAtOnceAndNeverBlocks) {
  auto dir = sfl_test::temp_dir("fifo_in");
  const fs::path fifo = dir / "pipe.sfl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Deadline deadline(5);  // opening a FIFO for reading without a writer would block
  expect_every_reader_refuses(fifo, "is a FIFO (named pipe), not a regular file");
  fs::remove_all(dir);
}

TEST(InputGate, DirectoriesAndDevicesAreRefused) {
  auto dir = sfl_test::temp_dir("dir_in");
  expect_every_reader_refuses(dir, "is a directory, not a regular file");
  Deadline deadline(5);
  expect_every_reader_refuses("/dev/zero", "is a character device, not a regular file");
  expect_every_reader_refuses("/dev/null", "is a character device, not a regular file");
  fs::remove_all(dir);
}

TEST(InputGate, StandardInputAsAPipeIsRefused) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const int saved = ::dup(STDIN_FILENO);
  ASSERT_GE(saved, 0);
  ASSERT_EQ(::dup2(fds[0], STDIN_FILENO), STDIN_FILENO);
  {
    Deadline deadline(5);
    expect_every_reader_refuses("/dev/stdin", "is a FIFO (named pipe)");
  }
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(InputGate, MissingFilesAndSymlinksToRegularFiles) {
  auto dir = sfl_test::temp_dir("missing_in");
  expect_error([&] { sfl::InputFile f(dir / "none.sfl"); }, sfl::ErrorKind::BadInput,
               dir / "none.sfl", "cannot open: No such file or directory");
  const fs::path model = sfl_test::test_data() / "sfl/minimal_positions.sfl";
  fs::create_symlink(model, dir / "link.sfl");
  sfl::InputFile f(dir / "link.sfl");
  EXPECT_EQ(f.size(), fs::file_size(model));
  EXPECT_TRUE(f.read_all() == sfl_test::read_bytes(model));
  std::uint8_t magic[4];
  f.read_at(0, magic, 4);
  EXPECT_EQ(std::string(magic, magic + 4), "GFLF");
  expect_error([&] { f.read_at(f.size() - 2, magic, 4); }, sfl::ErrorKind::BadInput,
               dir / "link.sfl", "unexpected end of file");
  fs::remove_all(dir);
}

TEST(OutputGate, AnOutputThatIsAnInputIsRefusedByAnySpelling) {
  auto dir = sfl_test::temp_dir("out_in");
  const fs::path in = dir / "a.sfl";
  sfl::write_file(in, sfl::read_file(sfl_test::test_data() / "sfl/minimal_positions.sfl"));
  fs::create_directories(dir / "sub");
  fs::create_symlink(in, dir / "link.sfl");
  fs::create_hard_link(in, dir / "hard.sfl");
  const fs::path inputs[] = {in};
  for (const fs::path& out : {in, dir / "." / "a.sfl", dir / "sub" / ".." / "a.sfl",
                              dir / "link.sfl", dir / "hard.sfl"}) {
    const fs::path outputs[] = {out};
    expect_error([&] { sfl::check_outputs(inputs, outputs); }, sfl::ErrorKind::Usage, out,
                 "is the input " + in.string() + " (the same file); refusing to overwrite an input");
  }
  // The relative spelling from inside the folder.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const fs::path relative_in[] = {"a.sfl"}, relative_out[] = {"./a.sfl"};
  expect_error([&] { sfl::check_outputs(relative_in, relative_out); }, sfl::ErrorKind::Usage,
               "./a.sfl", "refusing to overwrite an input");
  fs::current_path(cwd);
  const fs::path fine[] = {dir / "b.sfl", "-"};
  EXPECT_NO_THROW(sfl::check_outputs(inputs, fine));
  fs::remove_all(dir);
}

TEST(OutputGate, TwoOutputsOfOneRunMustDiffer) {
  auto dir = sfl_test::temp_dir("out_out");
  const fs::path none[] = {fs::path()};
  const fs::path same_new[] = {dir / "n.txt", dir / "sub" / ".." / "n.txt"};
  fs::create_directories(dir / "sub");
  expect_error([&] { sfl::check_outputs(std::span(none, 0), same_new); }, sfl::ErrorKind::Usage,
               same_new[1], "is also the output " + same_new[0].string() + " of this run");
  sfl_test::write_text(dir / "old.txt", "x");
  fs::create_symlink(dir / "old.txt", dir / "old_link.txt");
  const fs::path same_old[] = {dir / "old.txt", dir / "old_link.txt"};
  expect_error([&] { sfl::check_outputs(std::span(none, 0), same_old); }, sfl::ErrorKind::Usage,
               same_old[1], "is also the output");
  const fs::path two[] = {dir / "p.txt", dir / "q.txt", "-", "-"};
  EXPECT_NO_THROW(sfl::check_outputs(std::span(none, 0), two));
  fs::remove_all(dir);
}

TEST(OutputGate, DevicesFifosFoldersAndMissingFoldersAreRefused) {
  auto dir = sfl_test::temp_dir("out_dev");
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Deadline deadline(5);
  const std::pair<fs::path, std::string> cases[] = {
      {"/dev/null", "exists and is a character device, not a regular file; refusing to write over it"},
      {fifo, "exists and is a FIFO (named pipe)"},
      {dir, "exists and is a directory"},
      {dir / "no" / "x.sfl", "the folder " + (dir / "no").string() + " does not exist"},
      {fs::path(), "empty output file name"},
  };
  for (const auto& [out, what] : cases) {
    const fs::path outputs[] = {out};
    expect_error([&] { sfl::check_outputs({}, outputs); }, sfl::ErrorKind::Usage, out, what);
  }
  fs::remove_all(dir);
}

TEST(AtomicFile, WritesPatchesAndRenamesWithThePermissionsOfTheReplacedFile) {
  auto dir = sfl_test::temp_dir("atomic_ok");
  const fs::path target = dir / "t.bin";
  sfl_test::write_text(target, "old");
  ::chmod(target.c_str(), 0640);
  {
    sfl::AtomicFile f(target);
    EXPECT_EQ(f.temp_path().parent_path(), dir);
    EXPECT_TRUE(fs::exists(f.temp_path()));
    f.write("hello world");
    f.write_at(0, "J", 1);
    EXPECT_EQ(f.size(), 11u);
    EXPECT_EQ(sfl_test::read_text(target), "old");  // untouched until commit
    f.commit();
    EXPECT_TRUE(f.temp_path().empty());
  }
  EXPECT_EQ(sfl_test::read_text(target), "Jello world");
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"t.bin"});
  sfl::write_file_atomically(dir / "new.txt", "fresh");
  EXPECT_EQ(sfl_test::read_text(dir / "new.txt"), "fresh");
  fs::remove_all(dir);
}

TEST(AtomicFile, AnUncommittedWriterLeavesNothing) {
  auto dir = sfl_test::temp_dir("atomic_abort");
  const fs::path target = dir / "t.txt";
  sfl_test::write_text(target, "previous");
  {
    sfl::AtomicFile f(target);
    f.write("half of it");
  }
  EXPECT_EQ(sfl_test::read_text(target), "previous");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"t.txt"});
  expect_error([&] { sfl::AtomicFile f(dir / "no" / "x"); }, sfl::ErrorKind::Io, dir / "no" / "x",
               "cannot create a temporary file in " + (dir / "no").string());
  fs::remove_all(dir);
}

TEST(AtomicFile, RefusesATargetThatIsNotARegularFile) {
  // The rename would replace the FIFO (or a device node) with a regular file.
  auto dir = sfl_test::temp_dir("atomic_fifo");
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_error([&] { sfl::AtomicFile f(fifo); }, sfl::ErrorKind::Usage, fifo, "exists and is not a regular file");
  expect_error([&] { sfl::AtomicFile f(dir); }, sfl::ErrorKind::Usage, dir, "exists and is not a regular file");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"pipe"});
  fs::remove_all(dir);
}

/// Runs `write` in a child process whose files may not grow beyond `limit` bytes
/// (RLIMIT_FSIZE, SIGXFSZ ignored so the write fails with EFBIG instead of killing
/// the child). True when the child saw an sfl::Error of kind Io naming `target`.
bool fails_with_file_size_limit(const fs::path& target, std::uint64_t limit,
                                const std::function<void()>& write) {
  std::fflush(nullptr);
  pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit rl{static_cast<rlim_t>(limit), static_cast<rlim_t>(limit)};
    ::setrlimit(RLIMIT_FSIZE, &rl);
    int code = 3;
    try {
      write();
      code = 2;  // no error
    } catch (const sfl::Error& e) {
      const std::string what = e.what();
      code = e.kind() == sfl::ErrorKind::Io && what.rfind(target.string() + ": ", 0) == 0 &&
                     what.find("File too large") != std::string::npos
                 ? 0
                 : 1;
      if (code) std::fprintf(stderr, "unexpected error: %s\n", what.c_str());
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

sfl::Scene big_scene() {
  sfl::Scene s = sfl::make_scene({sfl::Property::Position, sfl::Property::Normal}, 200000);
  auto p = s.sets[0].mutable_default_resolution().mutable_positions();
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = {static_cast<float>(i), 1, 2};
  return s;
}

TEST(AtomicFile, AFailedWriteKeepsThePreviousFileAndLeavesNoTemporaryFile) {
  auto dir = sfl_test::temp_dir("atomic_fsize");
  const fs::path target = dir / "model.sfl";
  sfl::write_file(target, sfl::read_file(sfl_test::test_data() / "sfl/ps3d_typical.sfl"));
  const auto before = sfl_test::read_bytes(target);
  const sfl::Scene scene = big_scene();  // 4.8 MB, beyond the limit below
  EXPECT_TRUE(fails_with_file_size_limit(target, 1 << 16, [&] { sfl::write_file(target, scene); }));
  EXPECT_TRUE(fails_with_file_size_limit(target, 1 << 16, [&] {
    sfl::StreamWriter w(target, scene.header);
    w.begin_set(scene.sets[0]);
    w.begin_resolution();
    w.write(scene.sets[0].default_resolution());
    w.end_resolution();
    w.end_set();
    w.finish();
  }));
  EXPECT_TRUE(fails_with_file_size_limit(target, 100, [&] {
    sfl::write_file_atomically(target, std::string(1000, 'x'));
  }));
  EXPECT_TRUE(sfl_test::read_bytes(target) == before);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"model.sfl"});
  fs::remove_all(dir);
}

}  // namespace
