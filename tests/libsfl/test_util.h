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

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

inline void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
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

inline void put16(std::vector<std::uint8_t>& b, std::size_t off, std::uint16_t v) {
  b.at(off) = static_cast<std::uint8_t>(v >> 8);
  b.at(off + 1) = static_cast<std::uint8_t>(v);
}
inline void put32(std::vector<std::uint8_t>& b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b.at(off + i) = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

/// Offset of the directory entry with this tag and type, or npos unless there is exactly
/// one (directories are 4-aligned in files libsfl writes).
inline std::size_t find_entry(const std::vector<std::uint8_t>& b, std::uint16_t tag,
                              std::uint16_t type) {
  std::size_t found = std::string::npos, hits = 0;
  for (std::size_t i = 0; i + 12 <= b.size(); i += 4)
    if (b[i] == tag >> 8 && b[i + 1] == (tag & 0xFF) && b[i + 2] == type >> 8 &&
        b[i + 3] == (type & 0xFF)) {
      found = i;
      ++hits;
    }
  return hits == 1 ? found : std::string::npos;
}

/// A fresh temporary folder for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("sfl_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace sfl_test
