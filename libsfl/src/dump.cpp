#include "sfl/dump.h"

// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3
// (GCC bug 105329); the code below only concatenates ordinary strings.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <cinttypes>
#include <cstdio>

#include <algorithm>

#include "parser.h"
#include "records.h"

namespace sfl {
namespace {

class Printer {
 public:
  std::string out;

  void line(const std::string& s) {
    out += s;
    out += '\n';
  }
  static std::string num(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
  }
  static std::string nums(const float* f, std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
      if (i) s += ' ';
      s += num(f[i]);
    }
    return s;
  }
  static std::string quoted(const std::string& s) {
    std::string r = "\"";
    for (unsigned char c : s) {
      if (c == '"') r += "\\\"";
      else if (c == '\\') r += "\\\\";
      else if (c < 32 || c > 126) {
        char b[8];
        std::snprintf(b, sizeof b, "\\x%02x", c);
        r += b;
      } else {
        r += static_cast<char>(c);
      }
    }
    return r + "\"";
  }
  void str_field(const char* key, const std::optional<std::string>& s) {
    line(std::string(key) + ": " + (s ? quoted(*s) : "<absent>"));
  }
  void vec_field(const char* key, const std::optional<Vec3f>& v, Vec3f def) {
    Vec3f x = v.value_or(def);
    float f[3] = {x.x, x.y, x.z};
    line(std::string(key) + ": " + nums(f, 3) + (v ? "" : " (default)"));
  }
  void box_field(const char* indent, const std::optional<BoundingBox>& b) {
    if (!b) {
      line(std::string(indent) + "bounding_box: <absent>");
      return;
    }
    float f[6] = {b->min.x, b->min.y, b->min.z, b->max.x, b->max.y, b->max.z};
    line(std::string(indent) + "bounding_box: " + nums(f, 6));
  }
};

bool singular(const Mat4f& m) {
  // Determinant of the 4x4 matrix by cofactor expansion (double precision).
  auto a = [&](int r, int c) { return static_cast<double>(m[static_cast<std::size_t>(r * 4 + c)]); };
  double s0 = a(0, 0) * a(1, 1) - a(1, 0) * a(0, 1), s1 = a(0, 0) * a(1, 2) - a(1, 0) * a(0, 2);
  double s2 = a(0, 0) * a(1, 3) - a(1, 0) * a(0, 3), s3 = a(0, 1) * a(1, 2) - a(1, 1) * a(0, 2);
  double s4 = a(0, 1) * a(1, 3) - a(1, 1) * a(0, 3), s5 = a(0, 2) * a(1, 3) - a(1, 2) * a(0, 3);
  double c5 = a(2, 2) * a(3, 3) - a(3, 2) * a(2, 3), c4 = a(2, 1) * a(3, 3) - a(3, 1) * a(2, 3);
  double c3 = a(2, 1) * a(3, 2) - a(3, 1) * a(2, 2), c2 = a(2, 0) * a(3, 3) - a(3, 0) * a(2, 3);
  double c1 = a(2, 0) * a(3, 2) - a(3, 0) * a(2, 2), c0 = a(2, 0) * a(3, 1) - a(3, 0) * a(2, 1);
  double det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
  return det == 0.0;
}

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

void surfel_line(Printer& pr, const Resolution& r, const PropertySet& props, std::size_t i,
                 double prev_normal[3]) {
  std::string s = "    s " + std::to_string(i);
  auto f3 = [&](const char* key, Property p) {
    auto c = r.column<Vec3f>(p);
    if (c.empty()) return;
    float f[3] = {c[i].x, c[i].y, c[i].z};
    s += std::string(" ") + key + " " + Printer::nums(f, 3);
  };
  auto f2 = [&](const char* key, Property p) {
    auto c = r.column<Vec2f>(p);
    if (c.empty()) return;
    float f[2] = {c[i].x, c[i].y};
    s += std::string(" ") + key + " " + Printer::nums(f, 2);
  };
  auto f1 = [&](const char* key, Property p) {
    auto c = r.column<float>(p);
    if (!c.empty()) s += std::string(" ") + key + " " + Printer::num(c[i]);
  };
  auto u8 = [&](const char* key, Property p) {
    auto c = r.column<std::uint8_t>(p);
    if (!c.empty()) s += std::string(" ") + key + " " + std::to_string(c[i]);
  };
  auto color = [&](const char* key, Property p) {
    auto c = r.column<Rgba8>(p);
    if (c.empty()) return;
    const Rgba8& v = c[i];
    s += std::string(" ") + key;
    switch (props.color_model()) {
      case ColorModel::L: s += " " + std::to_string(v.r); break;
      case ColorModel::LA: s += " " + std::to_string(v.r) + " " + std::to_string(v.a); break;
      case ColorModel::Rgb: case ColorModel::Yuv:
        s += " " + std::to_string(v.r) + " " + std::to_string(v.g) + " " + std::to_string(v.b);
        break;
      default:
        s += " " + std::to_string(v.r) + " " + std::to_string(v.g) + " " + std::to_string(v.b) +
             " " + std::to_string(v.a);
    }
  };
  f3("pos", Property::Position);
  const auto& codes = r.normal_codes();
  NormalCompression nc = props.normal_compression();
  if (r.has(Property::Normal) && codes.size() == r.size() &&
      (nc == NormalCompression::Cubic16 || nc == NormalCompression::Cubic32)) {
    // The original library decodes in double precision: print those values.
    double v[3];
    if (detail::decode_cubic(codes[i], nc == NormalCompression::Cubic16 ? 16 : 32, v))
      std::copy(v, v + 3, prev_normal);
    s += " nrm " + Printer::num(prev_normal[0]) + " " + Printer::num(prev_normal[1]) + " " +
         Printer::num(prev_normal[2]);
  } else {
    f3("nrm", Property::Normal);
  }
  f1("rad", Property::Radius);
  f1("wgt", Property::Weight);
  f3("sd", Property::SamplingDensity);
  f2("uv", Property::TextureUv);
  color("amb", Property::AmbientColor);
  u8("ambk", Property::AmbientCoeff);
  color("dif", Property::DiffuseColor);
  u8("difk", Property::DiffuseCoeff);
  color("spc", Property::SpecularColor);
  u8("spck", Property::SpecularCoeff);
  u8("shn", Property::Shininess);
  if (auto t = r.tangent_axes(); !t.empty()) {
    float a[3] = {t[i].one.x, t[i].one.y, t[i].one.z}, b[3] = {t[i].two.x, t[i].two.y, t[i].two.z};
    s += " tu " + Printer::nums(a, 3) + " tv " + Printer::nums(b, 3);
  }
  if (auto c = r.flags(); !c.empty()) s += " flg " + hex32(c[i]);
  f1("iso", Property::Isovalue);
  if (auto c = r.column<std::uint32_t>(Property::OriginCell); !c.empty())
    s += " cell " + std::to_string(c[i]);
  f1("cdep", Property::CameraDepth);
  u8("cid", Property::CameraId);
  if (auto c = r.camera_xy(); !c.empty())
    s += " cxy " + std::to_string(c[i].x) + " " + std::to_string(c[i].y);
  f3("ray1", Property::NormalInfoRayOne);
  f3("ray2", Property::NormalInfoRayTwo);
  f2("tp", Property::NormalInfoThetaPhi);
  pr.line(s);
}

std::string render(const Scene& scene, const detail::ParseNotes* notes) {
  Printer pr;
  pr.line("SFLDUMP 1 mode=raw");
  if (notes && notes->open_failed) {
    pr.line("ERROR: InStream::open failed");
    return pr.out;
  }
  const Header& h = scene.header;
  pr.str_field("title", h.title);
  pr.str_field("author", h.author);
  pr.str_field("application", h.application);
  pr.str_field("description", h.description);
  pr.line(std::string("version: ") + (h.version ? std::to_string(*h.version) : "<absent>"));
  pr.str_field("date", h.date);
  pr.vec_field("right_vector", h.right_vector, {1, 0, 0});
  pr.vec_field("up_vector", h.up_vector, {0, 1, 0});
  pr.vec_field("back_vector", h.back_vector, {0, 0, 1});
  pr.line("default_units: " + Printer::num(h.units()) + (h.default_units ? "" : " (default)"));
  Mat4f cam = h.camera();
  pr.line(std::string("scene_camera_transform") + (h.scene_camera_transform ? "" : " (default)") +
          ": " + Printer::nums(cam.data(), 16));
  pr.box_field("", h.bounding_box);
  pr.line("num_surfel_sets: " + std::to_string(scene.sets.size()));
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const SurfelSet& set = scene.sets[s];
    pr.line("surfel_set " + std::to_string(s));
    if (notes && s < notes->sets.size() && notes->sets[s].failed) {
      pr.line("  ERROR: seekSurfelSet failed");
      continue;
    }
    const PropertySet& props = set.properties();
    pr.line("  identifier: " + Printer::quoted(set.identifier_or_default(s)));
    pr.line("  format_version: " + std::to_string(set.format_version));
    Mat4f m = set.transform_or_identity();
    if (singular(m)) m = kIdentity;
    pr.line(std::string("  transform") + (set.transform ? "" : " (default)") + ": " +
            Printer::nums(m.data(), 16));
    pr.line("  units: " + Printer::num(h.units()));
    pr.box_field("  ", set.bounding_box);
    std::string words = "  property_words:";
    for (std::uint32_t w : props.words()) words += " " + hex32(w);
    pr.line(words);
    std::string names = "  properties:";
    for (Property p : kAllProperties)
      if (props.has(p)) names += " " + std::string(property_name(p));
    pr.line(names);
    pr.line(std::string("  normal_compression: ") +
            (props.has(Property::Normal)
                 ? std::string(normal_compression_name(props.normal_compression()))
                 : std::string("n/a")));
    pr.line("  color_model: " + std::string(color_model_name(props.color_model())));
    std::uint32_t disk = set.stored_layout() ? set.stored_layout()->surfel_size
                                             : set.write_layout().surfel_size;
    pr.line("  surfel_disk_size: " + std::to_string(disk));
    pr.line("  markers: " + std::to_string(set.markers.size()));
    for (std::size_t i = 0; i < set.markers.size(); ++i)
      pr.line("    marker " + std::to_string(i) + ": surfel " + std::to_string(set.markers[i].surfel) +
              " u " + Printer::num(set.markers[i].u) + " v " + Printer::num(set.markers[i].v));
    pr.line("  feature_relations: " + std::to_string(set.feature_relations.size()));
    for (std::size_t i = 0; i < set.feature_relations.size(); ++i)
      pr.line("    relation " + std::to_string(i) + ": " +
              std::to_string(set.feature_relations[i].from) + " -> " +
              std::to_string(set.feature_relations[i].to));
    pr.line("  num_resolutions: " + std::to_string(set.resolutions().size()));
    // The original's default is NUM_RESOLUTIONS - 1, i.e. -1 for a set without resolutions.
    std::string res0 = set.res0_index || !set.resolutions().empty() ? std::to_string(set.res0()) : "-1";
    pr.line("  res0_index: " + res0 + (set.res0_index ? "" : " (default)"));
    for (std::size_t r = 0; r < set.resolutions().size(); ++r) {
      const detail::ParseNotes::Res* note = nullptr;
      if (notes && s < notes->sets.size() && r < notes->sets[s].resolutions.size())
        note = &notes->sets[s].resolutions[r];
      if (note && note->failed) {
        pr.line("  resolution " + std::to_string(r) + ": ERROR: seekResolution failed");
        continue;
      }
      const Resolution& res = set.resolutions()[r];
      std::size_t n = res.size();
      pr.line("  resolution " + std::to_string(r) + ": num_surfels " +
              std::to_string(note && note->records_failed ? note->num_surfels : n));
      double prev_normal[3] = {0, 0, 0};
      for (std::size_t i = 0; i < n; ++i) surfel_line(pr, res, props, i, prev_normal);
      if (note && note->records_failed)
        pr.line("    ERROR: beginSurfel failed at surfel " + std::to_string(note->fail_at));
    }
  }
  pr.line("END");
  return pr.out;
}

}  // namespace

std::string dump(const Scene& scene) { return render(scene, nullptr); }

std::string dump_bytes(std::span<const std::uint8_t> bytes) {
  detail::MemorySource src(bytes.data(), bytes.size());
  Scene scene;
  std::vector<detail::SetInfo> info;
  detail::ParseNotes notes;
  detail::parse(src, "<dump>", scene, info, true, &notes);
  return render(scene, &notes);
}

}  // namespace sfl
