#include "json_output.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <span>

namespace sfl2text {
namespace {

/// Surfels decoded at a time for one column.
constexpr std::size_t kChunk = 65536;

/// Length of the valid UTF-8 sequence at s[i] (shortest form, no surrogates, at most
/// U+10FFFF), or 0.
std::size_t utf8_sequence(const std::string& s, std::size_t i) {
  auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n;
  std::uint32_t cp;
  if ((c & 0xE0) == 0xC0) n = 2, cp = c & 0x1F;
  else if ((c & 0xF0) == 0xE0) n = 3, cp = c & 0x0F;
  else if ((c & 0xF8) == 0xF0) n = 4, cp = c & 0x07;
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

/// JSON text written straight to the output: nothing is held but the current chunk.
class JsonWriter {
 public:
  explicit JsonWriter(TextOutput& out) : out_(out) {}

  void raw(std::string_view text) { out_.write(text); }
  /// A newline and the indentation of `depth`.
  void line(int depth) {
    char* p = out_.reserve(static_cast<std::size_t>(depth) + 1);
    *p++ = '\n';
    std::memset(p, ' ', static_cast<std::size_t>(depth));
    out_.commit(p + depth);
  }
  /// `"key": ` on a new line at `depth`, after a comma unless `first`.
  void key(int depth, std::string_view name, bool first = false) {
    if (!first) raw(",");
    line(depth);
    string(name);
    raw(": ");
  }
  void string(std::string_view s) {
    char* p = out_.reserve(6 * s.size() + 2);
    *p++ = '"';
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') {
        *p++ = '\\';
        *p++ = static_cast<char>(c);
      } else if (c < 0x20) {
        static constexpr char kHex[] = "0123456789abcdef";
        std::memcpy(p, "\\u00", 4);
        p[4] = kHex[c >> 4];
        p[5] = kHex[c & 0xF];
        p += 6;
      } else {
        *p++ = static_cast<char>(c);
      }
    }
    *p++ = '"';
    out_.commit(p);
  }
  void text(const std::optional<std::string>& s) {
    if (s) string(to_utf8(*s));
    else raw("null");
  }
  void number(float v) { out_.commit(put_float(out_.reserve(kMaxNumber), v)); }
  void integer(std::uint64_t v) {
    char* p = out_.reserve(kMaxNumber);
    out_.commit(std::to_chars(p, p + kMaxNumber, v).ptr);
  }
  void floats(std::span<const float> v) {
    raw("[");
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) raw(", ");
      number(v[i]);
    }
    raw("]");
  }
  void vec(const sfl::Vec3f& v) {
    const float xyz[] = {v.x, v.y, v.z};
    floats(xyz);
  }
  void box(const std::optional<sfl::BoundingBox>& b) {
    if (!b) return raw("null");
    raw("[");
    vec(b->min);
    raw(", ");
    vec(b->max);
    raw("]");
  }

  /// The shortest text that reads back as the same float. JSON has no infinities or
  /// NaN, so those become the strings "inf", "-inf", "nan"; -0 is "-0.0" (a JSON
  /// reader would take "-0" for the integer 0).
  static char* put_float(char* p, float v) {
    if (std::isnan(v)) return copy(p, "\"nan\"");
    if (std::isinf(v)) return copy(p, v > 0 ? "\"inf\"" : "\"-inf\"");
    if (v == 0) return copy(p, std::signbit(v) ? "-0.0" : "0");
    return std::to_chars(p, p + kMaxNumber, v).ptr;
  }
  static constexpr std::size_t kMaxNumber = 32;

 private:
  static char* copy(char* p, const char* s) {
    const std::size_t n = std::strlen(s);
    std::memcpy(p, s, n);
    return p + n;
  }
  TextOutput& out_;
};

/// One column of a resolution, surfel by surfel, one surfel per line.
void write_column(JsonWriter& w, TextOutput& out, sfl::StreamReader& reader, std::size_t s,
                  std::size_t r, sfl::Property p, int depth) {
  const sfl::Property only[] = {p};
  sfl::Resolution part;
  const std::size_t n = reader.num_surfels(s, r);
  const std::size_t k = sfl::property_components(p);
  const std::size_t line = static_cast<std::size_t>(depth) + 4 + k * (JsonWriter::kMaxNumber + 2);
  w.raw("[");
  for (std::size_t first = 0; first < n; first += kChunk) {
    reader.read(s, r, first, kChunk, part, only);
    const sfl::ColumnView view = part.view(p);
    for (std::size_t i = 0; i < view.size; ++i) {
      char* c = out.reserve(line);
      if (first + i) *c++ = ',';
      *c++ = '\n';
      std::memset(c, ' ', static_cast<std::size_t>(depth));
      c += depth;
      if (k > 1) *c++ = '[';
      for (std::size_t j = 0; j < k; ++j) {
        if (j) c = std::copy_n(", ", 2, c);
        if (view.type == sfl::ScalarType::Float32)
          c = JsonWriter::put_float(c, static_cast<const float*>(view.data)[i * k + j]);
        else
          c = std::to_chars(c, c + JsonWriter::kMaxNumber, static_cast<std::uint64_t>(view.get(i, j))).ptr;
      }
      if (k > 1) *c++ = ']';
      out.commit(c);
    }
  }
  if (n) w.line(depth - 1);
  w.raw("]");
}

}  // namespace

std::string to_utf8(const std::string& stored) {
  bool valid = true;
  for (std::size_t i = 0; i < stored.size() && valid;) {
    std::size_t n = utf8_sequence(stored, i);
    valid = n > 0;
    i += n;
  }
  if (valid) return stored;
  std::string out;
  for (unsigned char c : stored) {
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

void write_json(sfl::StreamReader& reader, TextOutput& out) {
  const sfl::Scene& scene = reader.structure();
  const sfl::Header& h = scene.header;
  JsonWriter w(out);
  w.raw("{");
  w.key(1, "header", true);
  w.raw("{");
  w.key(2, "title", true);
  w.text(h.title);
  w.key(2, "author");
  w.text(h.author);
  w.key(2, "application");
  w.text(h.application);
  w.key(2, "description");
  w.text(h.description);
  w.key(2, "version");
  if (h.version) w.integer(*h.version);
  else w.raw("null");
  w.key(2, "date");
  w.text(h.date);
  w.key(2, "right_vector");
  w.vec(h.right());
  w.key(2, "up_vector");
  w.vec(h.up());
  w.key(2, "back_vector");
  w.vec(h.back());
  w.key(2, "default_units");
  w.number(h.units());
  w.key(2, "scene_camera_transform");
  w.floats(h.camera());
  w.key(2, "bounding_box");
  w.box(h.bounding_box);
  w.line(1);
  w.raw("}");
  w.key(1, "surfel_sets");
  w.raw("[");
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    const sfl::PropertySet& props = set.properties();
    if (s) w.raw(",");
    w.line(2);
    w.raw("{");
    w.key(3, "identifier", true);
    w.string(to_utf8(set.identifier_or_default(s)));
    w.key(3, "format_version");
    w.integer(set.format_version);
    w.key(3, "transform");
    w.floats(set.transform_or_identity());
    w.key(3, "bounding_box");
    w.box(set.bounding_box);
    w.key(3, "property_words");
    w.raw("[");
    for (std::size_t i = 0; i < props.words().size(); ++i) {
      if (i) w.raw(", ");
      w.integer(props.words()[i]);
    }
    w.raw("]");
    w.key(3, "properties");
    w.raw("[");
    bool first = true;
    for (sfl::Property p : sfl::kAllProperties)
      if (props.has(p)) {
        if (!first) w.raw(", ");
        first = false;
        w.string(sfl::property_key(p));
      }
    w.raw("]");
    w.key(3, "normal_compression");
    if (props.has(sfl::Property::Normal)) w.string(sfl::normal_compression_name(props.normal_compression()));
    else w.raw("null");
    w.key(3, "color_model");
    w.string(sfl::color_model_name(props.color_model()));
    w.key(3, "surfel_size");
    w.integer(set.write_layout().surfel_size);
    w.key(3, "markers");
    w.raw("[");
    for (std::size_t i = 0; i < set.markers.size(); ++i) {
      const sfl::Marker& m = set.markers[i];
      w.raw(i ? ", {\"surfel\": " : "{\"surfel\": ");
      w.integer(m.surfel);
      w.raw(", \"u\": ");
      w.number(m.u);
      w.raw(", \"v\": ");
      w.number(m.v);
      w.raw("}");
    }
    w.raw("]");
    w.key(3, "feature_relations");
    w.raw("[");
    for (std::size_t i = 0; i < set.feature_relations.size(); ++i) {
      w.raw(i ? ", [" : "[");
      w.integer(set.feature_relations[i].from);
      w.raw(", ");
      w.integer(set.feature_relations[i].to);
      w.raw("]");
    }
    w.raw("]");
    w.key(3, "res0_index");
    w.integer(set.res0());
    w.key(3, "resolutions");
    w.raw("[");
    for (std::size_t r = 0; r < set.resolutions().size(); ++r) {
      if (r) w.raw(",");
      w.line(4);
      w.raw("{");
      w.key(5, "num_surfels", true);
      w.integer(reader.num_surfels(s, r));
      w.key(5, "columns");
      w.raw("{");
      sfl::Resolution none;
      reader.read(s, r, 0, 0, none);  // the columns the set stores
      const std::vector<sfl::Property> columns = none.columns();
      for (std::size_t c = 0; c < columns.size(); ++c) {
        w.key(6, sfl::property_key(columns[c]), c == 0);
        write_column(w, out, reader, s, r, columns[c], 7);
      }
      if (!columns.empty()) w.line(5);
      w.raw("}");
      w.line(4);
      w.raw("}");
    }
    if (!set.resolutions().empty()) w.line(3);
    w.raw("]");
    w.line(2);
    w.raw("}");
  }
  if (!scene.sets.empty()) w.line(1);
  w.raw("]");
  w.line(0);
  w.raw("}\n");
}

}  // namespace sfl2text
