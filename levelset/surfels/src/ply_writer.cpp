// The PLY writer (ply.h): one vertex element per surfel, binary little-endian or ASCII.
#include "levelset/surfels/ply.h"

#include "levelset/base/atomic_file.h"
#include "levelset/surfels/sfl_bridge.h"

#include <bit>
#include <charconv>
#include <cstdint>
#include <string>
#include <vector>

namespace levelset::surfels {
namespace {

enum class Scalar { UChar, UInt, Float, Double };

const char* type_name(Scalar type) {
  switch (type) {
  case Scalar::UChar: return "uchar";
  case Scalar::UInt: return "uint";
  case Scalar::Float: return "float";
  case Scalar::Double: return "double";
  }
  return "";
}

/// Appends values in one encoding: little-endian bytes, or text separated by spaces.
class RecordSink {
public:
  RecordSink(std::string& out, PlyEncoding encoding) : out_(out), ascii_(encoding == PlyEncoding::Ascii) {}

  void put(Scalar type, double value) {
    switch (type) {
    case Scalar::UChar: integer(std::uint8_t(value), 1); break;
    case Scalar::UInt: integer(std::uint32_t(value), 4); break;
    case Scalar::Float: real(float(value)); break;
    case Scalar::Double: real(value); break;
    }
  }
  void end_record() {
    if (ascii_) out_.back() = '\n';
  }

private:
  void integer(std::uint64_t value, int bytes) {
    if (ascii_) return text(value);
    for (int b = 0; b < bytes; ++b) out_.push_back(char((value >> (8 * b)) & 0xffu));
  }
  template <typename Real>
  void real(Real value) {
    if (ascii_) return text(value); // shortest text that reads back to the same value
    using Bits = std::conditional_t<sizeof(Real) == 4, std::uint32_t, std::uint64_t>;
    integer(std::bit_cast<Bits>(value), int(sizeof(Real)));
  }
  template <typename T>
  void text(T value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_.append(buffer, result.ptr);
    out_.push_back(' ');
  }

  std::string& out_;
  bool ascii_;
};

/// A texture name as one header line: line breaks would end the comment.
std::string one_line(std::string name) {
  for (char& c : name)
    if (c == '\n' || c == '\r') c = ' ';
  return name;
}

} // namespace

std::string ply_bytes(const SurfelTable& table, PlyEncoding encoding) {
  table.validate();
  const std::size_t n = table.size();
  const Scalar real = table.double_precision ? Scalar::Double : Scalar::Float;
  const bool colours = !table.colours.empty(), uvs = !table.uvs.empty(), angles = !table.theta_phi.empty(),
             flags = !table.flags.empty();

  std::string out = "ply\nformat ";
  out += encoding == PlyEncoding::Ascii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment surfeltex surfels: one vertex per surfel\n";
  for (std::size_t id = 0; id < table.textures.size(); ++id)
    if (!table.textures[id].empty()) out += "comment texture " + std::to_string(id) + " " + one_line(table.textures[id]) + "\n";
  for (const std::string& name : table.textures) out += "comment TextureFile " + one_line(name.empty() ? "-" : name) + "\n";
  out += "element vertex " + std::to_string(n) + "\n";
  const auto property = [&](Scalar type, const char* name) { out += std::string("property ") + type_name(type) + " " + name + "\n"; };
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz"}) property(real, name);
  if (colours)
    for (const char* name : {"red", "green", "blue", "alpha"}) property(Scalar::UChar, name);
  property(real, "radius");
  if (uvs) {
    property(Scalar::Float, "texture_u");
    property(Scalar::Float, "texture_v");
  }
  if (flags) property(Scalar::UChar, "texture_id");
  if (angles) {
    property(Scalar::Float, "theta");
    property(Scalar::Float, "phi");
  }
  if (flags) property(Scalar::UInt, "sfl_flags");
  out += "end_header\n";

  RecordSink sink(out, encoding);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) sink.put(real, table.positions[i][k]);
    for (int k = 0; k < 3; ++k) sink.put(real, table.normals[i][k]);
    if (colours)
      for (std::uint8_t c : table.colours[i]) sink.put(Scalar::UChar, c);
    sink.put(real, table.radii[i]);
    if (uvs) {
      sink.put(Scalar::Float, table.uvs[i].x);
      sink.put(Scalar::Float, table.uvs[i].y);
    }
    if (flags) sink.put(Scalar::UChar, double((table.flags[i] & kFlagsTextureMask) >> kFlagsTextureShift));
    if (angles) {
      sink.put(Scalar::Float, table.theta_phi[i].x);
      sink.put(Scalar::Float, table.theta_phi[i].y);
    }
    if (flags) sink.put(Scalar::UInt, double(table.flags[i]));
    sink.end_record();
  }
  return out;
}

void write_ply(const SurfelTable& table, const std::filesystem::path& path, PlyEncoding encoding) {
  const std::string bytes = ply_bytes(table, encoding);
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

} // namespace levelset::surfels
