#include "sfl/dump.h"

// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3
// (GCC bug 105329); the code below only concatenates ordinary strings.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "sfl/number_text.h"
#include "parser.h"
#include "records.h"

namespace sfl {
namespace {

using TextSink = std::function<void(std::string_view)>;

/// The dump's text, handed to a sink in pieces of about kFlushAt bytes.
class Printer {
 public:
  static constexpr std::size_t kFlushAt = std::size_t{1} << 16;
  explicit Printer(const TextSink& sink)
      : sink_(sink), size_(kFlushAt + kMaxLine), buf_(new char[size_]) {}

  void line(const std::string& s) {
    room(s.size() + 1);
    std::memcpy(buf_.get() + used_, s.data(), s.size());
    used_ += s.size();
    buf_[used_++] = '\n';
  }
  /// Room for one line of at most `n` characters; end_line() takes its end.
  char* begin_line(std::size_t n) {
    room(n + 1);
    return buf_.get() + used_;
  }
  void end_line(char* end) {
    *end++ = '\n';
    used_ = static_cast<std::size_t>(end - buf_.get());
    if (used_ >= kFlushAt) flush();
  }
  void flush() {
    if (used_) sink_(std::string_view(buf_.get(), used_));
    used_ = 0;
  }

  static std::string num(double v) {
    char b[kMaxG9Chars];
    return std::string(b, format_g9(b, v));
  }
  static std::string nums(const float* f, std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
      if (i) s += ' ';
      append_g9(s, f[i]);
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

  /// The longest surfel line: every property, 4 colour channels, all numbers at full length.
  static constexpr std::size_t kMaxLine = 64 + 40 * (kMaxG9Chars + 6);

 private:
  void room(std::size_t n) {
    if (size_ - used_ < n) {
      flush();
      if (size_ < n) {  // a header line longer than the buffer (a long string)
        size_ = n;
        buf_.reset(new char[size_]);
      }
    }
  }

  const TextSink& sink_;
  std::size_t size_;
  std::unique_ptr<char[]> buf_;  // not zero-filled: only written parts are read
  std::size_t used_ = 0;
};

/// Writes the pieces of one surfel line without bounds checks (Printer::begin_line
/// guarantees the room).
struct Cursor {
  char* p;
  template <std::size_t N>
  void key(const char (&text)[N]) {  // " pos", " nrm", ...
    std::memcpy(p, text, N - 1);
    p += N - 1;
  }
  void num(double v) {
    *p++ = ' ';
    p = format_g9(p, v);
  }
  void integer(std::uint64_t v) {
    *p++ = ' ';
    p = std::to_chars(p, p + 20, v).ptr;
  }
  void hex32(std::uint32_t v) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::memcpy(p, " 0x", 3);
    p += 3;
    for (int i = 7; i >= 0; --i) *p++ = kHex[(v >> (4 * i)) & 0xF];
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

/// The columns of one resolution (or chunk of one), looked up once.
struct SurfelColumns {
  SurfelColumns(const Resolution& r, const PropertySet& props)
      : pos(r.column<Vec3f>(Property::Position)),
        nrm(r.column<Vec3f>(Property::Normal)),
        sd(r.column<Vec3f>(Property::SamplingDensity)),
        ray1(r.column<Vec3f>(Property::NormalInfoRayOne)),
        ray2(r.column<Vec3f>(Property::NormalInfoRayTwo)),
        rad(r.column<float>(Property::Radius)),
        wgt(r.column<float>(Property::Weight)),
        iso(r.column<float>(Property::Isovalue)),
        cdep(r.column<float>(Property::CameraDepth)),
        uv(r.column<Vec2f>(Property::TextureUv)),
        tp(r.column<Vec2f>(Property::NormalInfoThetaPhi)),
        amb(r.column<Rgba8>(Property::AmbientColor)),
        dif(r.column<Rgba8>(Property::DiffuseColor)),
        spc(r.column<Rgba8>(Property::SpecularColor)),
        ambk(r.column<std::uint8_t>(Property::AmbientCoeff)),
        difk(r.column<std::uint8_t>(Property::DiffuseCoeff)),
        spck(r.column<std::uint8_t>(Property::SpecularCoeff)),
        shn(r.column<std::uint8_t>(Property::Shininess)),
        cid(r.column<std::uint8_t>(Property::CameraId)),
        tangents(r.tangent_axes()),
        flg(r.flags()),
        cell(r.column<std::uint32_t>(Property::OriginCell)),
        cxy(r.camera_xy()),
        model(props.color_model()) {
    const NormalCompression nc = props.normal_compression();
    if (r.has(Property::Normal) && r.normal_codes().size() == r.size() &&
        (nc == NormalCompression::Cubic16 || nc == NormalCompression::Cubic32)) {
      codes = r.normal_codes();
      code_bits = nc == NormalCompression::Cubic16 ? 16 : 32;
    }
  }
  std::span<const Vec3f> pos, nrm, sd, ray1, ray2;
  std::span<const float> rad, wgt, iso, cdep;
  std::span<const Vec2f> uv, tp;
  std::span<const Rgba8> amb, dif, spc;
  std::span<const std::uint8_t> ambk, difk, spck, shn, cid;
  std::span<const TangentAxes> tangents;
  std::span<const std::uint32_t> flg, cell;
  std::span<const Vec2u16> cxy;
  ColorModel model;
  std::span<const std::uint32_t> codes;  ///< compressed normals, decoded in double precision
  int code_bits = 0;
};

/// "    s INDEX" and the stored fields of surfel i of `c`, in the order of the dump format.
/// `prev_normal`: the last decodable compressed normal, which the original library
/// repeats for a code it cannot decode.
char* surfel_line(char* out, const SurfelColumns& c, std::size_t i, std::uint64_t index,
                  double prev_normal[3]) {
  Cursor w{out};
  w.key("    s");
  w.integer(index);
  auto vec3 = [&](const Vec3f& v) {
    w.num(v.x);
    w.num(v.y);
    w.num(v.z);
  };
  auto color = [&](const Rgba8& v) {
    switch (c.model) {
      case ColorModel::L: w.integer(v.r); break;
      case ColorModel::LA: w.integer(v.r); w.integer(v.a); break;
      case ColorModel::Rgb: case ColorModel::Yuv:
        w.integer(v.r); w.integer(v.g); w.integer(v.b);
        break;
      default: w.integer(v.r); w.integer(v.g); w.integer(v.b); w.integer(v.a);
    }
  };
  if (!c.pos.empty()) { w.key(" pos"); vec3(c.pos[i]); }
  if (!c.codes.empty()) {
    // The original library decodes in double precision: print those values.
    double v[3];
    if (detail::decode_cubic(c.codes[i], c.code_bits, v)) std::copy(v, v + 3, prev_normal);
    w.key(" nrm");
    w.num(prev_normal[0]);
    w.num(prev_normal[1]);
    w.num(prev_normal[2]);
  } else if (!c.nrm.empty()) {
    w.key(" nrm");
    vec3(c.nrm[i]);
  }
  if (!c.rad.empty()) { w.key(" rad"); w.num(c.rad[i]); }
  if (!c.wgt.empty()) { w.key(" wgt"); w.num(c.wgt[i]); }
  if (!c.sd.empty()) { w.key(" sd"); vec3(c.sd[i]); }
  if (!c.uv.empty()) { w.key(" uv"); w.num(c.uv[i].x); w.num(c.uv[i].y); }
  if (!c.amb.empty()) { w.key(" amb"); color(c.amb[i]); }
  if (!c.ambk.empty()) { w.key(" ambk"); w.integer(c.ambk[i]); }
  if (!c.dif.empty()) { w.key(" dif"); color(c.dif[i]); }
  if (!c.difk.empty()) { w.key(" difk"); w.integer(c.difk[i]); }
  if (!c.spc.empty()) { w.key(" spc"); color(c.spc[i]); }
  if (!c.spck.empty()) { w.key(" spck"); w.integer(c.spck[i]); }
  if (!c.shn.empty()) { w.key(" shn"); w.integer(c.shn[i]); }
  if (!c.tangents.empty()) {
    w.key(" tu");
    vec3(c.tangents[i].one);
    w.key(" tv");
    vec3(c.tangents[i].two);
  }
  if (!c.flg.empty()) { w.key(" flg"); w.hex32(c.flg[i]); }
  if (!c.iso.empty()) { w.key(" iso"); w.num(c.iso[i]); }
  if (!c.cell.empty()) { w.key(" cell"); w.integer(c.cell[i]); }
  if (!c.cdep.empty()) { w.key(" cdep"); w.num(c.cdep[i]); }
  if (!c.cid.empty()) { w.key(" cid"); w.integer(c.cid[i]); }
  if (!c.cxy.empty()) { w.key(" cxy"); w.integer(c.cxy[i].x); w.integer(c.cxy[i].y); }
  if (!c.ray1.empty()) { w.key(" ray1"); vec3(c.ray1[i]); }
  if (!c.ray2.empty()) { w.key(" ray2"); vec3(c.ray2[i]); }
  if (!c.tp.empty()) { w.key(" tp"); w.num(c.tp[i].x); w.num(c.tp[i].y); }
  return w.p;
}

void print_surfels(Printer& pr, const Resolution& r, const PropertySet& props,
                   std::uint64_t first_index, double prev_normal[3]) {
  const SurfelColumns columns(r, props);
  for (std::size_t i = 0; i < r.size(); ++i)
    pr.end_line(surfel_line(pr.begin_line(Printer::kMaxLine), columns, i, first_index + i,
                            prev_normal));
}

/// Where the surfels of a parsed structure are (the scene itself holds none).
struct RecordSource {
  const detail::Source& src;
  const std::string& name;
  const std::vector<detail::SetInfo>& info;
};

/// Surfels decoded per chunk when dumping from a source: bounded memory for any file.
constexpr std::size_t kChunkSurfels = 16384;

/// The whole dump of `scene`; with `records`, the surfels are decoded from there
/// chunk by chunk (and the scene's resolutions are empty).
void render(Printer& pr, const Scene& scene, const detail::ParseNotes* notes,
            const RecordSource* records) {
  pr.line("SFLDUMP 1 mode=raw");
  if (notes && notes->open_failed) {
    pr.line("ERROR: InStream::open failed");
    pr.flush();
    return;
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
  const std::size_t unreachable_sets = notes ? notes->unreachable_sets : 0;
  pr.line("num_surfel_sets: " + std::to_string(scene.sets.size() + unreachable_sets));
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
    const std::size_t unreachable =
        notes && s < notes->sets.size() ? notes->sets[s].unreachable_resolutions : 0;
    const std::size_t num_res = set.resolutions().size() + unreachable;
    pr.line("  num_resolutions: " + std::to_string(num_res));
    // The original's default is NUM_RESOLUTIONS - 1, i.e. -1 for a set without resolutions.
    std::string res0 = set.res0_index ? std::to_string(*set.res0_index)
                                      : num_res ? std::to_string(num_res - 1) : "-1";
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
      const std::size_t n =
          records ? static_cast<std::size_t>(records->info[s].resolutions[r].available) : res.size();
      pr.line("  resolution " + std::to_string(r) + ": num_surfels " +
              std::to_string(note && note->records_failed ? note->num_surfels : n));
      double prev_normal[3] = {0, 0, 0};
      if (!records) {
        print_surfels(pr, res, props, 0, prev_normal);
      } else {
        const detail::SetInfo& si = records->info[s];
        const detail::RecordPlan plan = si.plan->codes_only();  // normals decoded here
        Resolution chunk;
        for (std::size_t first = 0; first < n; first += kChunkSurfels) {
          const std::size_t k = std::min(kChunkSurfels, n - first);
          plan.prepare(chunk, k);
          detail::load_records(records->src, records->name, plan, si.resolutions[r], first, k,
                               chunk, 0);
          print_surfels(pr, chunk, props, first, prev_normal);
        }
      }
      if (note && note->records_failed)
        pr.line("    ERROR: beginSurfel failed at surfel " + std::to_string(note->fail_at));
    }
    for (std::size_t r = set.resolutions().size(); r < num_res; ++r)
      pr.line("  resolution " + std::to_string(r) + ": ERROR: seekResolution failed");
  }
  for (std::size_t s = scene.sets.size(); s < scene.sets.size() + unreachable_sets; ++s) {
    pr.line("surfel_set " + std::to_string(s));
    pr.line("  ERROR: seekSurfelSet failed");
  }
  pr.line("END");
  pr.flush();
}

/// Tolerant parse of the structure, then the dump with records decoded chunk by chunk.
void dump_source(const detail::Source& src, const std::string& name, const TextSink& write) {
  Scene scene;
  std::vector<detail::SetInfo> info;
  detail::ParseNotes notes;
  detail::parse(src, name, scene, info, false, &notes);
  Printer pr(write);
  RecordSource records{src, name, info};
  render(pr, scene, &notes, &records);
}

}  // namespace

std::string dump(const Scene& scene) {
  std::string text;
  TextSink append = [&](std::string_view piece) { text.append(piece); };
  Printer pr(append);
  render(pr, scene, nullptr, nullptr);
  return text;
}

std::string dump_bytes(std::span<const std::uint8_t> bytes) {
  std::string text;
  detail::MemorySource src(bytes.data(), bytes.size());
  dump_source(src, "<dump>", [&](std::string_view piece) { text.append(piece); });
  return text;
}

void dump_file(const std::filesystem::path& path,
               const std::function<void(std::string_view)>& write) {
  detail::FileSource src(path);
  dump_source(src, path.string(), write);
}

}  // namespace sfl
