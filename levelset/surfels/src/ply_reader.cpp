// The PLY reader (ply.h): the header, then the vertex element's properties by name.
#include "levelset/surfels/ply.h"
#include "levelset/surfels/file_gate.h"

#include "levelset/base/error.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cctype>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace levelset::surfels {
namespace {

enum class Encoding { Ascii, BinaryLittle, BinaryBig };

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Scalar> scalar_from_name(const std::string& name) {
  static const std::array<std::pair<const char*, Scalar>, 16> kNames = {{
      {"char", Scalar::Int8},     {"int8", Scalar::Int8},       {"uchar", Scalar::UInt8},
      {"uint8", Scalar::UInt8},   {"short", Scalar::Int16},     {"int16", Scalar::Int16},
      {"ushort", Scalar::UInt16}, {"uint16", Scalar::UInt16},   {"int", Scalar::Int32},
      {"int32", Scalar::Int32},   {"uint", Scalar::UInt32},     {"uint32", Scalar::UInt32},
      {"float", Scalar::Float32}, {"float32", Scalar::Float32}, {"double", Scalar::Float64},
      {"float64", Scalar::Float64},
  }};
  for (const auto& [spelling, type] : kNames)
    if (name == spelling) return type;
  return std::nullopt;
}

std::size_t scalar_size(Scalar type) {
  switch (type) {
  case Scalar::Int8:
  case Scalar::UInt8: return 1;
  case Scalar::Int16:
  case Scalar::UInt16: return 2;
  case Scalar::Int32:
  case Scalar::UInt32:
  case Scalar::Float32: return 4;
  case Scalar::Float64: return 8;
  }
  return 0;
}

bool is_integer(Scalar type) { return type != Scalar::Float32 && type != Scalar::Float64; }

std::pair<double, double> integer_range(Scalar type) {
  switch (type) {
  case Scalar::Int8: return {-128, 127};
  case Scalar::UInt8: return {0, 255};
  case Scalar::Int16: return {-32768, 32767};
  case Scalar::UInt16: return {0, 65535};
  case Scalar::Int32: return {-2147483648.0, 2147483647.0};
  case Scalar::UInt32: return {0, 4294967295.0};
  default: return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
}

struct Property {
  std::string name;
  Scalar type = Scalar::Float32;
  std::optional<Scalar> list_count; ///< set for a list property: the type of its count
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::vector<std::string> textures;
  std::size_t data_offset = 0; ///< first byte after end_header
  std::size_t lines = 0;       ///< header lines (the data's first line is lines + 1)
};

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

/// Steps 1-3: magic, format, then elements, properties and comments up to end_header.
Header parse_header(std::string_view bytes, const std::string& name) {
  Header header;
  std::size_t pos = 0, line_no = 0;
  const auto fail = [&](const std::string& what) { throw bad_input("PLY header: " + what, {.file = name, .line = line_no}); };
  const auto next_line = [&]() {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) fail("ends before end_header");
    std::string line(bytes.substr(pos, end - pos));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    ++line_no;
    return line;
  };
  if (bytes.substr(0, 3) != "ply") fail("the file does not start with 'ply'");
  if (next_line() != "ply") fail("the first line is not 'ply'");
  bool have_format = false;
  for (;;) {
    const std::string line = next_line();
    const std::vector<std::string> words = split(line);
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    if (keyword == "end_header") break;
    if (keyword == "comment") {
      // "comment texture ID NAME": the texture of an ID (the name is the rest of the line).
      std::istringstream in(line);
      std::string comment, texture;
      int id = -1;
      if (in >> comment >> texture >> id && texture == "texture" && id >= 0 && id < 8) {
        std::string texture_name;
        std::getline(in >> std::ws, texture_name);
        if (header.textures.size() <= std::size_t(id)) header.textures.resize(std::size_t(id) + 1);
        header.textures[std::size_t(id)] = texture_name;
      }
      continue;
    }
    if (keyword == "obj_info") continue;
    if (keyword == "format") {
      if (words.size() != 3 || words[2] != "1.0") fail("expected 'format ENCODING 1.0', found '" + line + "'");
      if (words[1] == "ascii") header.encoding = Encoding::Ascii;
      else if (words[1] == "binary_little_endian") header.encoding = Encoding::BinaryLittle;
      else if (words[1] == "binary_big_endian") header.encoding = Encoding::BinaryBig;
      else fail("unknown format '" + words[1] + "'");
      have_format = true;
    } else if (keyword == "element") {
      if (words.size() != 3) fail("expected 'element NAME COUNT', found '" + line + "'");
      Element element{.name = words[1], .count = 0, .properties = {}};
      const auto [p, ec] = std::from_chars(words[2].data(), words[2].data() + words[2].size(), element.count);
      if (ec != std::errc() || p != words[2].data() + words[2].size()) fail("bad element count '" + words[2] + "'");
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) fail("property before any element");
      Property property;
      if (words.size() == 5 && words[1] == "list") {
        const auto count = scalar_from_name(words[2]);
        const auto type = scalar_from_name(words[3]);
        if (!count || !type || !is_integer(*count)) fail("bad list property '" + line + "'");
        property = {.name = words[4], .type = *type, .list_count = count};
      } else if (words.size() == 3) {
        const auto type = scalar_from_name(words[1]);
        if (!type) fail("unknown property type '" + words[1] + "'");
        property = {.name = words[2], .type = *type, .list_count = std::nullopt};
      } else {
        fail("expected 'property TYPE NAME', found '" + line + "'");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      fail("unknown keyword '" + keyword + "'");
    }
  }
  if (!have_format) fail("no format line");
  header.data_offset = pos;
  header.lines = line_no;
  return header;
}

/// The data after the header as a sequence of numbers: binary values of a stated byte order,
/// or whitespace-separated text. Every read is checked against the end of the data.
class ValueSource {
public:
  ValueSource(std::string_view bytes, const Header& header, const std::string& name)
      : bytes_(bytes), pos_(header.data_offset), line_(header.lines + 1), encoding_(header.encoding), name_(name) {}

  double read(Scalar type) { return encoding_ == Encoding::Ascii ? read_text(type) : read_binary(type); }
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
  [[noreturn]] void fail(const std::string& what) const {
    if (encoding_ == Encoding::Ascii) throw bad_input(what, {.file = name_, .line = line_});
    throw bad_input(what, {.file = name_, .byte_offset = pos_});
  }

private:
  double read_binary(Scalar type) {
    const std::size_t size = scalar_size(type);
    if (remaining() < size) fail("the file ends inside the data (" + std::to_string(remaining()) + " bytes left)");
    std::uint64_t bits = 0;
    for (std::size_t b = 0; b < size; ++b) {
      const std::size_t shift = encoding_ == Encoding::BinaryLittle ? b : size - 1 - b;
      bits |= std::uint64_t(std::uint8_t(bytes_[pos_ + b])) << (8 * shift);
    }
    pos_ += size;
    switch (type) {
    case Scalar::Int8: return double(std::int8_t(bits));
    case Scalar::UInt8: return double(std::uint8_t(bits));
    case Scalar::Int16: return double(std::int16_t(bits));
    case Scalar::UInt16: return double(std::uint16_t(bits));
    case Scalar::Int32: return double(std::int32_t(bits));
    case Scalar::UInt32: return double(std::uint32_t(bits));
    case Scalar::Float32: return double(std::bit_cast<float>(std::uint32_t(bits)));
    case Scalar::Float64: return std::bit_cast<double>(bits);
    }
    return 0.0;
  }

  double read_text(Scalar type) {
    while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_])) != 0)
      if (bytes_[pos_++] == '\n') ++line_;
    if (pos_ >= bytes_.size()) fail("the file ends inside the data");
    const char* first = bytes_.data() + pos_;
    const char* last = bytes_.data() + bytes_.size();
    double value = 0.0;
    std::from_chars_result result{};
    if (type == Scalar::Float32) {
      float f = 0.0f; // parsed as float, so the text of a float reads back to the same float
      result = std::from_chars(first, last, f);
      value = f;
    } else {
      result = std::from_chars(first, last, value);
    }
    const bool ends_token = result.ptr == last || std::isspace(static_cast<unsigned char>(*result.ptr)) != 0;
    if (result.ec != std::errc() || !ends_token)
      fail("expected a number at '" + std::string(first, std::min<std::size_t>(16, std::size_t(last - first))) + "'");
    if (is_integer(type)) {
      const auto [low, high] = integer_range(type);
      if (value != std::floor(value) || value < low || value > high) fail("integer out of range: " + std::string(first, result.ptr));
    }
    pos_ = std::size_t(result.ptr - bytes_.data());
    return value;
  }

  std::string_view bytes_;
  std::size_t pos_;
  std::size_t line_;
  Encoding encoding_;
  const std::string& name_;
};

/// Smallest bytes one record of the element takes in the data (a list at least its count).
std::size_t min_record_bytes(const Element& element, Encoding encoding) {
  std::size_t bytes = 0;
  for (const Property& p : element.properties)
    bytes += encoding == Encoding::Ascii ? 2 : scalar_size(p.list_count.value_or(p.type));
  return bytes;
}

void skip_element(ValueSource& source, const Element& element) {
  for (std::uint64_t r = 0; r < element.count; ++r)
    for (const Property& p : element.properties) {
      const double count = p.list_count ? source.read(*p.list_count) : 1.0;
      if (count < 0) source.fail("negative list length in element " + element.name);
      for (std::uint64_t k = 0; k < std::uint64_t(count); ++k) source.read(p.type);
    }
}

std::optional<std::size_t> find_property(const Element& element, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (std::size_t i = 0; i < element.properties.size(); ++i)
      if (element.properties[i].name == name) return i;
  return std::nullopt;
}

} // namespace

SurfelTable parse_ply(std::string_view bytes, const std::string& name) {
  const Header header = parse_header(bytes, name);
  ValueSource source(bytes, header, name);
  // Step 4: every element's count must fit into the data before anything is allocated.
  for (const Element& element : header.elements) {
    const std::size_t per_record = std::max<std::size_t>(min_record_bytes(element, header.encoding), 1);
    if (element.count > (source.remaining() + 1) / per_record) // + 1: the last text value needs no separator
      source.fail("element " + element.name + " claims " + std::to_string(element.count) +
                  " records, more than the file's " + std::to_string(source.remaining()) + " data bytes can hold");
  }
  const auto vertex_it = std::find_if(header.elements.begin(), header.elements.end(),
                                      [](const Element& e) { return e.name == "vertex"; });
  if (vertex_it == header.elements.end()) source.fail("no vertex element");
  const Element& vertex = *vertex_it;
  for (const Property& p : vertex.properties)
    if (p.list_count) source.fail("list property '" + p.name + "' in the vertex element");

  // Step 5: the vertex properties surfeltex knows, by name.
  const auto required = [&](const char* prop) {
    const auto index = find_property(vertex, {prop});
    if (!index) source.fail(std::string("the vertex element has no property '") + prop + "'");
    return *index;
  };
  const std::array<std::size_t, 6> geometry = {required("x"),  required("y"),  required("z"),
                                               required("nx"), required("ny"), required("nz")};
  const auto radius = find_property(vertex, {"radius"});
  const auto red = find_property(vertex, {"red"}), green = find_property(vertex, {"green"}),
             blue = find_property(vertex, {"blue"}), alpha = find_property(vertex, {"alpha"});
  const auto u = find_property(vertex, {"texture_u", "u", "s"}), v = find_property(vertex, {"texture_v", "v", "t"});
  const auto theta = find_property(vertex, {"theta"}), phi = find_property(vertex, {"phi"});
  const auto flags = find_property(vertex, {"sfl_flags", "flags"});
  const bool colours = red && green && blue, uvs = u && v, angles = theta && phi;

  SurfelTable table;
  table.textures = header.textures;
  for (std::size_t index : geometry) table.double_precision |= vertex.properties[index].type == Scalar::Float64;
  if (radius) table.double_precision |= vertex.properties[*radius].type == Scalar::Float64;
  const auto n = std::size_t(vertex.count);
  table.positions.resize(n);
  table.normals.resize(n);
  table.radii.assign(n, 0.0);
  if (colours) table.colours.resize(n);
  if (uvs) table.uvs.resize(n);
  if (angles) table.theta_phi.resize(n);
  if (flags) table.flags.resize(n);

  // Step 6: the elements before the vertex element are skipped, the vertex records read.
  for (auto it = header.elements.begin(); it != vertex_it; ++it) skip_element(source, *it);
  std::vector<double> record(vertex.properties.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < record.size(); ++k) record[k] = source.read(vertex.properties[k].type);
    table.positions[i] = Vec3(record[geometry[0]], record[geometry[1]], record[geometry[2]]);
    table.normals[i] = Vec3(record[geometry[3]], record[geometry[4]], record[geometry[5]]);
    for (std::size_t index : geometry)
      if (!std::isfinite(record[index])) source.fail("vertex " + std::to_string(i) + ": a coordinate is not finite");
    if (radius) table.radii[i] = record[*radius];
    if (colours) {
      const std::array<double, 4> c = {record[*red], record[*green], record[*blue], alpha ? record[*alpha] : 255.0};
      for (int k = 0; k < 4; ++k) {
        if (!(c[std::size_t(k)] >= 0.0 && c[std::size_t(k)] <= 255.0))
          source.fail("vertex " + std::to_string(i) + ": colour channel outside 0..255");
        table.colours[i][std::size_t(k)] = std::uint8_t(c[std::size_t(k)]);
      }
    }
    if (uvs) table.uvs[i] = Vec2(record[*u], record[*v]);
    if (angles) table.theta_phi[i] = Vec2(record[*theta], record[*phi]);
    if (flags) {
      const double f = record[*flags];
      if (!(f >= 0.0 && f <= 4294967295.0)) source.fail("vertex " + std::to_string(i) + ": flags outside 0..2^32-1");
      table.flags[i] = std::uint32_t(f);
    }
  }
  return table;
}

SurfelTable read_ply(const std::filesystem::path& path) {
  return parse_ply(read_input_file(path), path.string());
}

bool ply_has_parameterization(const std::filesystem::path& path) {
  check_input_file(path); // never open a FIFO or a device (it would block or never end)
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  // The header's lines up to end_header (a header is a few hundred bytes; 64 KiB leaves room
  // for long comments). A file cut inside its header still declares the fields, so parse_ply()
  // reports what is wrong with it.
  std::string head(64 * 1024, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  if (head.rfind("ply", 0) != 0) return false;
  std::istringstream lines(head);
  std::string line, element;
  bool theta = false, phi = false;
  while (std::getline(lines, line)) {
    const std::vector<std::string> words = split(line);
    if (words.empty()) continue;
    if (words[0] == "end_header") break;
    if (words[0] == "element" && words.size() >= 2) element = words[1];
    if (words[0] == "property" && element == "vertex" && words.size() == 3) {
      theta = theta || words[2] == "theta";
      phi = phi || words[2] == "phi";
    }
  }
  return theta && phi;
}

} // namespace levelset::surfels
