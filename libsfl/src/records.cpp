#include "records.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "detail.h"
#include "sfl/error.h"

namespace sfl::detail {

std::uint32_t encode_cubic(double x, double y, double z, int bits) {
  const int b = bits == 16 ? 6 : 14;
  const double o = bits == 16 ? 32.0 : 8192.0;  // 2^(B-1)
  const double s = o - 0.5;
  const double eps = bits == 16 ? 1e-6 : 1e-12;
  const int face_shift = bits == 16 ? 13 : 29;
  const std::uint32_t zero_code = 6u << face_shift;
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) return zero_code;
  double ax = std::fabs(x), ay = std::fabs(y), az = std::fabs(z);
  int axis;  // 0 x, 1 y, 2 z
  if (az > ay) axis = az > ax ? 2 : 0;
  else axis = ay > ax ? 1 : 0;
  double dom = axis == 0 ? x : axis == 1 ? y : z;
  double d = std::fabs(dom);
  if (d < eps) return zero_code;
  double a, c;
  std::uint32_t face;
  if (axis == 2) { a = x; c = y; face = z > 0 ? 0 : 1; }
  else if (axis == 1) { a = x; c = z; face = y > 0 ? 2 : 3; }
  else { a = y; c = z; face = x > 0 ? 4 : 5; }
  const double qmax = 2 * o - 1;
  auto quant = [&](double v) {
    double q = std::trunc(v * s / d + o);
    q = std::clamp(q, 0.0, qmax);
    return static_cast<std::uint32_t>(q);
  };
  return (face << face_shift) | quant(a) | (quant(c) << b);
}

bool decode_cubic(std::uint32_t code, int bits, double out[3]) {
  const int b = bits == 16 ? 6 : 14;
  const double s = bits == 16 ? 31.5 : 8191.5;  // 2^(B-1) - 0.5
  const int face_shift = bits == 16 ? 13 : 29;
  const std::uint32_t mask = (1u << b) - 1;
  std::uint32_t face = (code >> face_shift) & 7u;
  if (face == 6) {
    out[0] = out[1] = out[2] = 0;
    return true;
  }
  if (face == 7) return false;
  double u = static_cast<double>(code & mask) - s;
  double v = static_cast<double>((code >> b) & mask) - s;
  double f = 1.0 / std::sqrt(u * u + s * s + v * v);
  double dom = (face & 1) ? -s * f : s * f;
  switch (face >> 1) {
    case 0: out[0] = u * f; out[1] = v * f; out[2] = dom; break;
    case 1: out[0] = u * f; out[1] = dom; out[2] = v * f; break;
    default: out[0] = dom; out[1] = u * f; out[2] = v * f; break;
  }
  return true;
}

}  // namespace sfl::detail

namespace sfl {

std::uint32_t encode_normal(NormalCompression c, double x, double y, double z) {
  switch (c) {
    case NormalCompression::Cubic16: return detail::encode_cubic(x, y, z, 16);
    case NormalCompression::Cubic32: return detail::encode_cubic(x, y, z, 32);
    case NormalCompression::Icosahedral8: return 0xFF;
    case NormalCompression::None: break;
  }
  throw Error("<api>", Error::kNoOffset, "encode_normal: uncompressed normals have no code");
}

std::optional<std::array<double, 3>> decode_normal(NormalCompression c, std::uint32_t code) {
  std::array<double, 3> v{};
  if (c != NormalCompression::Cubic16 && c != NormalCompression::Cubic32) return std::nullopt;
  if (!detail::decode_cubic(code, c == NormalCompression::Cubic16 ? 16 : 32, v.data()))
    return std::nullopt;
  return v;
}

void Resolution::set_normal_codes(NormalCompression c, std::vector<std::uint32_t> codes) {
  auto normals = mutable_normals();
  if (codes.size() != normals.size())
    throw Error("<api>", Error::kNoOffset, "set_normal_codes: one code per surfel expected");
  for (std::size_t i = 0; i < codes.size(); ++i) {
    auto v = decode_normal(c, codes[i]);
    normals[i] = v ? Vec3f{static_cast<float>((*v)[0]), static_cast<float>((*v)[1]),
                           static_cast<float>((*v)[2])}
                   : (i > 0 ? normals[i - 1] : Vec3f{});
  }
  normal_codes_ = std::move(codes);
}

}  // namespace sfl

namespace sfl::detail {

namespace {
template <class T>
T* col(Resolution& r, Property p) {
  return std::get<std::vector<T>>(ResolutionAccess::columns(r)[static_cast<unsigned>(p)]).data();
}
template <class T>
const T* col(const Resolution& r, Property p) {
  const auto* v =
      std::get_if<std::vector<T>>(&ResolutionAccess::columns(r)[static_cast<unsigned>(p)]);
  return v && !v->empty() ? v->data() : nullptr;
}
}  // namespace

RecordPlan::RecordPlan(const PropertySet& props, const RecordLayout& layout)
    : size_(layout.surfel_size) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> covered;  // [begin, end) of fields
  std::vector<bool> seen(36, false);
  for (const FieldLayout& f : layout.fields) {
    if (!is_known_property_bit(f.bit) || !props.test_bit(f.bit) || seen[f.bit]) continue;
    auto p = static_cast<Property>(f.bit);
    std::size_t size = props.field_size(p);
    if (size == 0) continue;
    seen[f.bit] = true;
    if (static_cast<std::uint64_t>(f.offset) + size > layout.surfel_size) {
      overflows_.push_back({p, f.offset, size});
      continue;
    }
    covered.emplace_back(f.offset, f.offset + size);
    Field fl{Op::F32x1, p, f.offset, 0, ColorModel::None};
    switch (p) {
      case Property::Position: case Property::SamplingDensity: case Property::NormalInfoRayOne:
      case Property::NormalInfoRayTwo: fl.op = Op::F32x3; break;
      case Property::Normal:
        switch (props.normal_compression()) {
          case NormalCompression::None: fl.op = Op::F32x3; break;
          case NormalCompression::Icosahedral8: fl.op = Op::NormalIco8; break;
          case NormalCompression::Cubic16: fl.op = Op::NormalC16; break;
          case NormalCompression::Cubic32: fl.op = Op::NormalC32; break;
        }
        break;
      case Property::Radius: case Property::Weight: case Property::Isovalue:
      case Property::CameraDepth: fl.op = Op::F32x1; break;
      case Property::TextureUv: case Property::NormalInfoThetaPhi: fl.op = Op::F32x2; break;
      case Property::AmbientColor: case Property::DiffuseColor: case Property::SpecularColor:
        fl.op = Op::Color;
        fl.color_bytes = static_cast<std::uint8_t>(size);
        fl.model = props.color_model();
        break;
      case Property::AmbientCoeff: case Property::DiffuseCoeff: case Property::SpecularCoeff:
      case Property::Shininess: case Property::CameraId: fl.op = Op::U8; break;
      case Property::Flags: case Property::OriginCell: fl.op = Op::U32; break;
      case Property::TangentAxes: fl.op = Op::F32x6; break;
      case Property::CameraXy: fl.op = Op::U16x2; break;
    }
    fields_.push_back(fl);
    props_.push_back(p);
  }
  // Keep raw records when some byte of the record belongs to no decoded field.
  std::sort(covered.begin(), covered.end());
  std::uint64_t reach = 0;
  for (const auto& [b, e] : covered) {
    if (b > reach) break;
    reach = std::max(reach, e);
  }
  keep_raw_ = reach < layout.surfel_size;
}

RecordPlan RecordPlan::subset(std::span<const Property> only) const {
  RecordPlan plan = *this;
  auto wanted = [&](Property p) { return std::find(only.begin(), only.end(), p) != only.end(); };
  std::erase_if(plan.fields_, [&](const Field& f) { return !wanted(f.property); });
  std::erase_if(plan.props_, [&](Property p) { return !wanted(p); });
  plan.keep_raw_ = false;
  return plan;
}

void RecordPlan::prepare(Resolution& out, std::size_t n) const {
  // Columns the plan decodes keep their storage (a streaming reader reuses one
  // Resolution chunk after chunk, and decode() overwrites every value); others go.
  auto& cols = ResolutionAccess::columns(out);
  std::array<bool, 36> wanted{};
  for (Property p : props_) wanted[static_cast<unsigned>(p)] = true;
  for (std::size_t b = 0; b < cols.size(); ++b)
    if (!wanted[b]) cols[b] = std::monostate{};
  for (Property p : props_) out.add_column(p);
  std::vector<std::uint32_t> codes = std::move(ResolutionAccess::normal_codes(out));
  std::vector<std::uint8_t> raw = std::move(ResolutionAccess::raw(out));
  out.resize(n);
  raw.resize(keep_raw_ ? static_cast<std::size_t>(size_) * n : 0);
  ResolutionAccess::raw(out) = std::move(raw);
  bool coded = false;
  for (const Field& f : fields_)
    coded = coded || f.op == Op::NormalIco8 || f.op == Op::NormalC16 || f.op == Op::NormalC32;
  codes.resize(coded ? n : 0);
  ResolutionAccess::normal_codes(out) = std::move(codes);
}

RecordPlan RecordPlan::codes_only() const {
  RecordPlan plan = *this;
  plan.normal_floats_ = false;
  return plan;
}

bool RecordPlan::has_cubic_normals() const {
  return normal_floats_ && std::any_of(fields_.begin(), fields_.end(),
                     [](const Field& f) { return f.op == Op::NormalC16 || f.op == Op::NormalC32; });
}

std::optional<Vec3f> RecordPlan::last_normal(const std::uint8_t* src, std::size_t n) const {
  for (const Field& f : fields_) {
    if (f.op != Op::NormalC16 && f.op != Op::NormalC32) continue;
    for (std::size_t i = n; i-- > 0;) {
      const std::uint8_t* q = src + i * size_ + f.offset;
      double v[3];
      if (decode_cubic(f.op == Op::NormalC16 ? load_be16(q) : load_be32(q),
                       f.op == Op::NormalC16 ? 16 : 32, v))
        return Vec3f{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
    }
  }
  return std::nullopt;
}

void RecordPlan::decode(const std::uint8_t* src, std::size_t n, Resolution& out,
                        std::size_t first, const Vec3f& before) const {
  const std::size_t rs = size_;
  for (const Field& f : fields_) {
    const std::uint8_t* p = src + f.offset;
    switch (f.op) {
      case Op::F32x1: {
        float* d = col<float>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) d[i] = load_bef(p + i * rs);
        break;
      }
      case Op::F32x2: {
        Vec2f* d = col<Vec2f>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* q = p + i * rs;
          d[i] = {load_bef(q), load_bef(q + 4)};
        }
        break;
      }
      case Op::F32x3: {
        Vec3f* d = col<Vec3f>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* q = p + i * rs;
          d[i] = {load_bef(q), load_bef(q + 4), load_bef(q + 8)};
        }
        break;
      }
      case Op::F32x6: {
        TangentAxes* d = col<TangentAxes>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* q = p + i * rs;
          d[i] = {{load_bef(q), load_bef(q + 4), load_bef(q + 8)},
                  {load_bef(q + 12), load_bef(q + 16), load_bef(q + 20)}};
        }
        break;
      }
      case Op::U8: {
        std::uint8_t* d = col<std::uint8_t>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) d[i] = p[i * rs];
        break;
      }
      case Op::U16x2: {
        Vec2u16* d = col<Vec2u16>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i)
          d[i] = {load_be16(p + i * rs), load_be16(p + i * rs + 2)};
        break;
      }
      case Op::U32: {
        std::uint32_t* d = col<std::uint32_t>(out, f.property) + first;
        for (std::size_t i = 0; i < n; ++i) d[i] = load_be32(p + i * rs);
        break;
      }
      case Op::Color: {
        Rgba8* d = col<Rgba8>(out, f.property) + first;
        const bool lum = f.model == ColorModel::L || f.model == ColorModel::LA;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* q = p + i * rs;
          if (lum) d[i] = {q[0], q[0], q[0], f.color_bytes == 2 ? q[1] : std::uint8_t{255}};
          else d[i] = {q[0], q[1], q[2], f.color_bytes == 4 ? q[3] : std::uint8_t{255}};
        }
        break;
      }
      case Op::NormalIco8: case Op::NormalC16: case Op::NormalC32: {
        Vec3f* d = col<Vec3f>(out, Property::Normal);
        std::uint32_t* codes = ResolutionAccess::normal_codes(out).data();
        int bits = f.op == Op::NormalC16 ? 16 : 32;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint8_t* q = p + i * rs;
          std::size_t k = first + i;
          std::uint32_t code = f.op == Op::NormalIco8 ? q[0]
                               : f.op == Op::NormalC16 ? load_be16(q)
                                                       : load_be32(q);
          codes[k] = code;
          if (!normal_floats_ && f.op != Op::NormalIco8) continue;
          double v[3];
          if (f.op == Op::NormalIco8) {
            d[k] = {};
          } else if (decode_cubic(code, bits, v)) {
            d[k] = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
          } else {
            d[k] = k > 0 ? d[k - 1] : before;
          }
        }
        break;
      }
    }
  }
  if (keep_raw_)
    std::memcpy(ResolutionAccess::raw(out).data() + first * rs, src, n * rs);
}

void RecordPlan::encode(const Resolution& in, std::size_t first, std::size_t n,
                        std::uint8_t* dst) const {
  const std::size_t rs = size_;
  const auto& raw = in.raw_records();
  if (keep_raw_ && raw.size() == in.size() * rs && in.size() > 0) {
    std::memcpy(dst, raw.data() + first * rs, n * rs);
  } else {
    std::memset(dst, 0, n * rs);
  }
  for (const Field& f : fields_) {
    std::uint8_t* p = dst + f.offset;
    switch (f.op) {
      case Op::F32x1: {
        const float* s = col<float>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) store_bef(p + i * rs, s[i]);
        break;
      }
      case Op::F32x2: {
        const Vec2f* s = col<Vec2f>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) {
          std::uint8_t* q = p + i * rs;
          store_bef(q, s[i].x);
          store_bef(q + 4, s[i].y);
        }
        break;
      }
      case Op::F32x3: {
        const Vec3f* s = col<Vec3f>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) {
          std::uint8_t* q = p + i * rs;
          store_bef(q, s[i].x);
          store_bef(q + 4, s[i].y);
          store_bef(q + 8, s[i].z);
        }
        break;
      }
      case Op::F32x6: {
        const TangentAxes* s = col<TangentAxes>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) {
          std::uint8_t* q = p + i * rs;
          const float v[6] = {s[i].one.x, s[i].one.y, s[i].one.z,
                              s[i].two.x, s[i].two.y, s[i].two.z};
          for (int k = 0; k < 6; ++k) store_bef(q + 4 * k, v[k]);
        }
        break;
      }
      case Op::U8: {
        const std::uint8_t* s = col<std::uint8_t>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) p[i * rs] = s[i];
        break;
      }
      case Op::U16x2: {
        const Vec2u16* s = col<Vec2u16>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) {
          store_be16(p + i * rs, s[i].x);
          store_be16(p + i * rs + 2, s[i].y);
        }
        break;
      }
      case Op::U32: {
        const std::uint32_t* s = col<std::uint32_t>(in, f.property);
        if (!s) break;
        s += first;
        for (std::size_t i = 0; i < n; ++i) store_be32(p + i * rs, s[i]);
        break;
      }
      case Op::Color: {
        const Rgba8* s = col<Rgba8>(in, f.property);
        const bool lum = f.model == ColorModel::L || f.model == ColorModel::LA;
        for (std::size_t i = 0; i < n; ++i) {
          std::uint8_t* q = p + i * rs;
          Rgba8 c = s ? s[first + i] : Rgba8{};
          if (lum) {
            q[0] = c.r;
            if (f.color_bytes == 2) q[1] = c.a;
          } else {
            q[0] = c.r;
            q[1] = c.g;
            q[2] = c.b;
            if (f.color_bytes == 4) q[3] = c.a;
          }
        }
        break;
      }
      case Op::NormalIco8: case Op::NormalC16: case Op::NormalC32: {
        const Vec3f* s = col<Vec3f>(in, Property::Normal);
        const auto& codes = in.normal_codes();
        const bool have_codes = codes.size() == in.size() && !codes.empty();
        for (std::size_t i = 0; i < n; ++i) {
          std::uint8_t* q = p + i * rs;
          std::uint32_t code;
          if (have_codes) {
            code = codes[first + i];
          } else if (f.op == Op::NormalIco8) {
            code = 0xFF;  // not implemented by the format's only encoder
          } else {
            Vec3f v = s ? s[first + i] : Vec3f{};
            code = encode_cubic(v.x, v.y, v.z, f.op == Op::NormalC16 ? 16 : 32);
          }
          if (f.op == Op::NormalIco8) q[0] = static_cast<std::uint8_t>(code);
          else if (f.op == Op::NormalC16) store_be16(q, static_cast<std::uint16_t>(code));
          else store_be32(q, code);
        }
        break;
      }
    }
  }
}

}  // namespace sfl::detail
