#include "json_output.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace sfl2text {
namespace {

using Json = nlohmann::ordered_json;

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

/// A float of the file: JSON has no infinities or NaN, so those become strings.
Json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return static_cast<float>(v);
}

Json vec(const sfl::Vec3f& v) { return {number(v.x), number(v.y), number(v.z)}; }

Json matrix(const sfl::Mat4f& m) {
  Json a = Json::array();
  for (float f : m) a.push_back(number(f));
  return a;
}

Json box(const std::optional<sfl::BoundingBox>& b) {
  return b ? Json{vec(b->min), vec(b->max)} : Json(nullptr);
}

Json text(const std::optional<std::string>& s) { return s ? Json(to_utf8(*s)) : Json(nullptr); }

Json column(const sfl::Resolution& r, sfl::Property p) {
  Json a = Json::array();
  const sfl::ColumnView view = r.view(p);
  const bool is_float = view.type == sfl::ScalarType::Float32;
  auto value = [&](std::size_t i, std::size_t c) -> Json {
    double v = view.get(i, c);
    if (is_float) return number(v);
    return static_cast<std::uint64_t>(v);
  };
  for (std::size_t i = 0; i < view.size; ++i) {
    if (view.components == 1) {
      a.push_back(value(i, 0));
    } else {
      Json e = Json::array();
      for (std::size_t c = 0; c < view.components; ++c) e.push_back(value(i, c));
      a.push_back(std::move(e));
    }
  }
  return a;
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

void write_json(const sfl::Scene& scene, TextOutput& out) {
  const sfl::Header& h = scene.header;
  Json j;
  auto& hj = j["header"];
  hj["title"] = text(h.title);
  hj["author"] = text(h.author);
  hj["application"] = text(h.application);
  hj["description"] = text(h.description);
  hj["version"] = h.version ? Json(*h.version) : Json(nullptr);
  hj["date"] = text(h.date);
  hj["right_vector"] = vec(h.right());
  hj["up_vector"] = vec(h.up());
  hj["back_vector"] = vec(h.back());
  hj["default_units"] = number(h.units());
  hj["scene_camera_transform"] = matrix(h.camera());
  hj["bounding_box"] = box(h.bounding_box);
  j["surfel_sets"] = Json::array();
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    const sfl::PropertySet& props = set.properties();
    Json sj;
    sj["identifier"] = to_utf8(set.identifier_or_default(s));
    sj["format_version"] = set.format_version;
    sj["transform"] = matrix(set.transform_or_identity());
    sj["bounding_box"] = box(set.bounding_box);
    sj["property_words"] = props.words();
    Json names = Json::array();
    for (sfl::Property p : sfl::kAllProperties)
      if (props.has(p)) names.push_back(sfl::property_key(p));
    sj["properties"] = names;
    sj["normal_compression"] = props.has(sfl::Property::Normal)
                                   ? Json(sfl::normal_compression_name(props.normal_compression()))
                                   : Json(nullptr);
    sj["color_model"] = sfl::color_model_name(props.color_model());
    sj["surfel_size"] = set.write_layout().surfel_size;
    sj["markers"] = Json::array();
    for (const sfl::Marker& m : set.markers)
      sj["markers"].push_back({{"surfel", m.surfel}, {"u", number(m.u)}, {"v", number(m.v)}});
    sj["feature_relations"] = Json::array();
    for (const sfl::FeatureRelation& f : set.feature_relations)
      sj["feature_relations"].push_back({f.from, f.to});
    sj["res0_index"] = set.res0();
    sj["resolutions"] = Json::array();
    for (const sfl::Resolution& r : set.resolutions()) {
      Json rj;
      rj["num_surfels"] = r.size();
      auto& cols = rj["columns"];
      cols = Json::object();
      for (sfl::Property p : r.columns()) cols[std::string(sfl::property_key(p))] = column(r, p);
      sj["resolutions"].push_back(std::move(rj));
    }
    j["surfel_sets"].push_back(std::move(sj));
  }
  out.write(j.dump(1));
  out.write("\n");
}

}  // namespace sfl2text
