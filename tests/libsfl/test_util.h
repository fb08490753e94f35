// Helpers shared by the libsfl tests.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace sfl_test {

inline std::filesystem::path test_data() { return SURFELTEX_TEST_DATA_DIR; }

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

/// Every .sfl file of tests/data/sfl and tests/data/models-sfl, sorted.
inline std::vector<std::filesystem::path> golden_files() {
  std::vector<std::filesystem::path> out;
  for (const char* dir : {"sfl", "models-sfl"})
    for (const auto& e : std::filesystem::directory_iterator(test_data() / dir))
      if (e.path().extension() == ".sfl") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// A fresh temporary folder for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("sfl_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace sfl_test
