#pragma once
// Runs a program of the project as the hostile and refusal corpora do: through bash in a test
// folder, its standard error kept, and held to the corpus' resource bounds, which every run
// must keep, refusal or not: 300 MB of peak resident memory and 5 s of processor time (from
// /usr/bin/time), with a 60 s wall-clock hang guard (`timeout`, exit 124).
// SURFELTEX_HOSTILE_LOG=FILE appends each run's exit code, peak memory, wall-clock and
// processor time to FILE.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bounded_run {

/// A refusal needs no more than the program's start (its shared libraries), a run on the
/// corpora's small models little more. The sanitizers' shadow memory and quarantine come on top.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr double kPeakMemoryMib = 300.0 + 400.0;
#else
inline constexpr double kPeakMemoryMib = 300.0;
#endif
/// Counted in processor time, which a loaded machine's slower wall clock does not change.
inline constexpr double kCpuSeconds = 5.0;

struct Result {
  int code = -1;
  std::string err;
  double peak_mib = 0.0;    ///< peak resident memory of the program
  double seconds = 0.0;     ///< its wall-clock time
  double cpu_seconds = 0.0; ///< its processor time (user + system)
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `program args` in `folder` after the shell lines `setup` (e.g. a file size limit), with
/// its output in folder/stdout and folder/stderr, and checks the bounds.
inline Result run(const std::filesystem::path& folder, const std::string& program, const std::string& args,
                  const std::string& setup = "") {
  const std::filesystem::path script = folder / ".cmd.sh", usage_file = folder / ".usage";
  std::ofstream(script) << "cd '" << folder.string() << "' || exit 99\n"
                        << setup << "\nexec timeout -k 5 60 /usr/bin/time -q -f '%M %e %U %S' -o .usage " << program
                        << " " << args << " >stdout 2>stderr\n";
  const int status = std::system(("bash '" + script.string() + "'").c_str());
  std::filesystem::remove(script);
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(folder / "stderr");
  std::istringstream usage(slurp(usage_file));
  std::filesystem::remove(usage_file);
  double peak_kib = 0.0, user = 0.0, system = 0.0;
  usage >> peak_kib >> r.seconds >> user >> system;
  r.peak_mib = peak_kib / 1024.0;
  r.cpu_seconds = user + system;
  EXPECT_GT(peak_kib, 0.0) << program << " " << args << ": no usage figures (exit " << r.code << ")";
  EXPECT_LE(r.peak_mib, kPeakMemoryMib) << program << " " << args << ": peak memory";
  EXPECT_LE(r.cpu_seconds, kCpuSeconds) << program << " " << args << ": processor time";
  if (const char* log = std::getenv("SURFELTEX_HOSTILE_LOG"))
    std::ofstream(log, std::ios::app) << r.code << " " << r.peak_mib << " MiB " << r.seconds << " s " << r.cpu_seconds
                                      << " s CPU " << program << " " << args << "\n";
  return r;
}

} // namespace bounded_run
