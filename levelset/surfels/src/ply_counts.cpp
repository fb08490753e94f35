#include "ply_counts.h"

#include "levelset/base/error.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <sstream>
#include <vector>

namespace levelset::surfels {
namespace {

/// Bytes of a PLY scalar type, 0 if the name is not one.
std::uint64_t type_size(const std::string& type) {
  static const std::pair<const char*, std::uint64_t> kSizes[] = {
      {"char", 1},   {"uchar", 1}, {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2},  {"uint16", 2}, {"int", 4},    {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t min_bytes = 0; ///< per instance
};

} // namespace

void check_ply_counts(std::string_view bytes, const std::string& name) {
  auto fail = [&](const std::string& what, std::size_t line) {
    throw bad_input("PLY header: " + what, {.file = name, .line = line});
  };
  if (!bytes.starts_with("ply\n") && !bytes.starts_with("ply\r\n")) fail("not a PLY file (no line 'ply' first)", 1);
  // The header ends at a line "end_header" of its own.
  std::size_t end = bytes.find("\nend_header");
  while (end != std::string_view::npos) {
    const std::size_t after = end + 11;
    if (after == bytes.size() || bytes[after] == '\n' || (bytes[after] == '\r' && after + 1 < bytes.size() &&
                                                          bytes[after + 1] == '\n'))
      break;
    end = bytes.find("\nend_header", after);
  }
  if (end == std::string_view::npos) fail("no line end_header", 1);
  const std::size_t body = bytes.find('\n', end + 1);
  const std::uint64_t body_bytes = body == std::string_view::npos ? 0 : bytes.size() - body - 1;
  std::istringstream header{std::string(bytes.substr(0, end))};
  std::string line;
  bool binary = false;
  std::vector<Element> elements;
  std::size_t line_no = 0;
  while (std::getline(header, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "ply" || keyword == "comment" || keyword == "obj_info" || keyword.empty()) {
      continue;
    } else if (keyword == "format") {
      std::string format;
      words >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        fail("unknown format '" + format + "'", line_no);
      binary = format != "ascii";
    } else if (keyword == "element") {
      Element e;
      std::string count;
      words >> e.name >> count;
      const auto [ptr, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
      if (ec != std::errc() || ptr != count.data() + count.size() || count.empty())
        fail("element '" + e.name + "': count '" + count + "' is not a non-negative integer", line_no);
      elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (elements.empty()) fail("property before any element", line_no);
      std::string type;
      words >> type;
      std::uint64_t size = 0;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        size = type_size(item_type) == 0 ? 0 : type_size(count_type);
      } else {
        size = type_size(type);
      }
      if (size == 0) fail("unknown property type in '" + line + "'", line_no);
      // ASCII: at least a digit and its separator
      elements.back().min_bytes += binary ? size : 2;
    } else {
      fail("unknown header line '" + line + "'", line_no);
    }
  }
  long double needed = 0;
  for (const Element& e : elements)
    needed += static_cast<long double>(e.count) * static_cast<long double>(std::max<std::uint64_t>(e.min_bytes, 1));
  // ASCII: the last line may lack its line break
  if (needed > static_cast<long double>(body_bytes) + (binary ? 0 : 1)) {
    std::string counts;
    for (const Element& e : elements) counts += (counts.empty() ? "element " : ", element ") + e.name + " " + std::to_string(e.count);
    throw bad_input("PLY header declares " + counts + ", which need at least " +
                        std::to_string(std::uint64_t(std::min<long double>(needed, 1e19L))) + " bytes; the file has " +
                        std::to_string(body_bytes) + " after the header",
                    {.file = name});
  }
}

} // namespace levelset::surfels
