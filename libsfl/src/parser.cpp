#include "parser.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <iterator>
#include <map>

#include "detail.h"
#include "sfl/error.h"

namespace sfl::detail {

void MemorySource::read(std::uint64_t off, std::size_t n, std::uint8_t* dst) const {
  if (n) std::memcpy(dst, p_ + off, n);
}

namespace {

struct Entry {
  std::uint16_t tag = 0, type = 0;
  std::uint32_t count = 0, value = 0;
  std::uint8_t raw[12] = {};
  std::uint64_t pos = 0;
};

struct Dir {
  std::uint64_t offset = 0;
  std::vector<Entry> entries;  // without the terminator (and NUM_CHILDREN before DOWNLINK)
  Entry term;
  bool uplink_only = false;       // a closing directory
  std::uint32_t num_children = 0; // child slots (incl. the closing one); 0 = none
  std::uint64_t first_child = 0;
  std::uint64_t next = 0;
};

std::string hex16(std::uint16_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", v);
  return b;
}

const char* type_name(std::uint16_t t) {
  static constexpr const char* names[] = {"UINT8", "INT8",  "UINT16", "INT16", "UINT32",
                                          "INT32", "FLOAT", "DOUBLE", "ASCII", "APPLICATION",
                                          "LDB",   "OFFSET", "2OFFSET"};
  return t < 13 ? names[t] : "unknown";
}

/// A field the reader interprets: its name, the stored form it accepts, and what a
/// reader makes of the file when the field is ignored (for the warning).
struct KnownField {
  std::uint16_t tag;
  const char* name;
  const char* expected;
  const char* when_ignored = "";
};

constexpr KnownField kHeaderFields[] = {
    {kTitle, "TITLE", "ASCII ending in NUL", "the title is absent"},
    {kAuthor, "AUTHOR", "ASCII ending in NUL", "the author is absent"},
    {kApplicationTag, "APPLICATION", "ASCII ending in NUL", "the application is absent"},
    {kDescription, "DESCRIPTION", "ASCII ending in NUL", "the description is absent"},
    {kVersion, "VERSION", "one UINT32"},
    {kDate, "DATE", "ASCII ending in NUL", "the date is absent"},
    {kRightVec, "RIGHT_VEC", "3 FLOAT", "the default 1 0 0 applies"},
    {kUpVec, "UP_VEC", "3 FLOAT", "the default 0 1 0 applies"},
    {kBackVec, "BACK_VEC", "3 FLOAT", "the default 0 0 1 applies"},
    {kDefaultUnits, "DEFAULT_UNITS", "one FLOAT or DOUBLE", "the default 1 applies"},
    {kSceneCamera, "SCENE_CAMERA_TRANSFORM", "16 FLOAT", "the identity applies"},
    {kBoundingBox, "BOUNDING_BOX", "6 FLOAT or DOUBLE", "the bounding box is absent"},
    {kSetListIdx, "SURFEL_SET_LIST_IDX", "one UINT32", "child 0 is the surfel-set list"},
};
constexpr KnownField kListFields[] = {
    {kNumSurfelSets, "NUM_SURFEL_SETS", "one UINT32", "the file reads as 0 surfel sets"},
};
constexpr KnownField kSetFields[] = {
    {kNumResolutions, "SURFEL_SET_NUM_RESOLUTIONS", "one UINT32", "the set has 1 resolution"},
    {kRes0Idx, "SURFEL_SET_RES0_IDX", "one UINT32", "the default resolution is the last one"},
    {kFormatVersion, "SURFEL_SET_FORMAT_VERSION", "one UINT32", "format version 0 applies"},
    {kSurfelSize, "SURFEL_SET_SURFEL_SIZE", "one UINT32"},
    {kProperties, "SURFEL_SET_PROPERTIES", "UINT32 words"},
    {kPropIndices, "SURFEL_SET_PROP_INDICES", "UINT16"},
    {kPropOffsets, "SURFEL_SET_PROP_OFFSETS", "UINT32"},
    {kSetUnits, "SURFEL_SET_UNITS", "one FLOAT"},
    {kTransform, "SURFEL_SET_TRANSFORM", "16 FLOAT", "the identity applies"},
    {kBoundingBox, "BOUNDING_BOX", "6 FLOAT or DOUBLE", "the bounding box is absent"},
    {kIdentifier, "SURFEL_SET_IDENTIFIER", "ASCII ending in NUL",
     "the set has the default identifier surfelSetNN"},
    {kMarkerIdx, "SURFEL_SET_MARKER_IDX", "UINT32", "the markers are absent"},
    {kMarkerU, "SURFEL_SET_MARKER_UVEC", "FLOAT", "marker u values are 0"},
    {kMarkerV, "SURFEL_SET_MARKER_VVEC", "FLOAT", "marker v values are 0"},
    {kFeatureRels, "SURFEL_SET_FEATURE_RELS", "an even number of UINT32",
     "the feature relations are absent"},
};
constexpr KnownField kResolutionFields[] = {
    {kNumSurfels, "SURFEL_NUM_SURFELS", "one UINT32", "the resolution has 0 surfels"},
    {kRslData, "SURFEL_RSL_DATA", "LDB"},
};

class Parser {
 public:
  Parser(const Source& src, const std::string& name, const WarningHandler& warn)
      : src_(src), name_(name), warn_(warn) {}

  void warn(std::uint64_t off, std::string what) const {
    if (warn_) warn_(Warning{name_, off, std::move(what)});
  }

  [[noreturn]] void fail(std::uint64_t off, const std::string& what) const {
    throw Error(name_, off, what);
  }
  std::uint64_t size() const { return src_.size(); }

  Dir read_dir(std::uint64_t off, const std::string& what) {
    Dir d;
    d.offset = off;
    if (!visited_.insert(off).second)
      fail(off, what + ": directory reached twice (cyclic or overlapping directory links)");
    std::uint64_t pos = off;
    for (;;) {
      if (pos > size() || size() - pos < kEntrySize)
        fail(pos, what + ": expected a 12-byte directory entry, file ends at byte " +
                      std::to_string(size()));
      Entry e;
      e.pos = pos;
      src_.read(pos, kEntrySize, e.raw);
      e.tag = load_be16(e.raw);
      e.type = load_be16(e.raw + 2);
      e.count = load_be32(e.raw + 4);
      e.value = load_be32(e.raw + 8);
      pos += kEntrySize;
      if (e.tag <= kDownlink) {
        d.term = e;
        break;
      }
      d.entries.push_back(e);
    }
    const Entry& t = d.term;
    if (t.tag == kUplink) {
      d.uplink_only = d.entries.empty();
      d.next = t.value;
    } else if (t.tag == kLink) {
      d.next = t.value;
    } else {
      if (d.entries.empty() || d.entries.back().tag != kNumChildren)
        fail(t.pos, what + ": expected NUM_CHILDREN immediately before DOWNLINK");
      const Entry& nc = d.entries.back();
      if (nc.type != kUInt32 || nc.count != 1)
        fail(nc.pos, what + ": expected NUM_CHILDREN as one UINT32");
      if (nc.value > kMaxChildSlots)
        fail(nc.pos, what + ": NUM_CHILDREN " + std::to_string(nc.value) +
                         " exceeds the 1024 child slots of the format");
      d.num_children = nc.value;
      d.entries.pop_back();
      d.next = t.count;
      d.first_child = t.value;
    }
    return d;
  }

  /// The value bytes of an entry (inline or out of line), bounds-checked.
  std::vector<std::uint8_t> data(const Entry& e, bool* out_of_line = nullptr) {
    std::size_t esize = type_size(e.type);
    bool ool = false;
    std::uint64_t n = 4;
    if (e.type == k2Offset || esize == 0) {
      n = 4;
    } else if (e.type == kLdb) {
      ool = true;
      n = e.count;
    } else {
      n = static_cast<std::uint64_t>(e.count) * esize;
      ool = n > 4;
    }
    if (out_of_line) *out_of_line = ool;
    if (!ool) {
      std::vector<std::uint8_t> v(e.raw + 8, e.raw + 12);
      if (e.type != k2Offset && esize != 0) v.resize(static_cast<std::size_t>(n));
      return v;
    }
    if (n == 0) return {};
    if (e.value > size() || size() - e.value < n)
      fail(e.pos + 8, "data of tag " + hex16(e.tag) + " (" + std::to_string(n) +
                          " bytes at offset " + std::to_string(e.value) +
                          ") extends past the end of the file (" + std::to_string(size()) +
                          " bytes)");
    budget_ += n;
    if (budget_ > size())
      fail(e.pos + 8, "data blocks of the directories overlap (more data referenced than the "
                      "file holds)");
    std::vector<std::uint8_t> v(static_cast<std::size_t>(n));
    src_.read(e.value, v.size(), v.data());
    return v;
  }

  /// Walks the children of a directory.
  class Children {
   public:
    Children(Parser& p, const Dir& parent, std::string what)
        : p_(p), next_(parent.first_child), slots_(parent.num_children), what_(std::move(what)),
          pos_(parent.term.pos) {}
    Dir next() {
      if (broken_) p_.fail(pos_, what_ + " " + std::to_string(index_) + ": not reachable");
      if (static_cast<std::uint64_t>(index_) + 2 > slots_) {
        broken_ = true;
        p_.fail(pos_, what_ + " " + std::to_string(index_) +
                          ": child index out of bounds (directory has " +
                          std::to_string(slots_ ? slots_ - 1 : 0) + " children)");
      }
      broken_ = true;
      Dir d = p_.read_dir(next_, what_ + " " + std::to_string(index_));
      if (d.uplink_only)
        p_.fail(d.offset, what_ + " " + std::to_string(index_) +
                              ": expected a directory, found a closing UPLINK directory");
      next_ = d.next;
      pos_ = d.term.pos;
      broken_ = false;
      ++index_;
      return d;
    }

    /// True once a child could not be reached (every later one fails too).
    bool broken() const { return broken_ || static_cast<std::uint64_t>(index_) + 2 > slots_; }

    /// Strict check that the sibling list is closed by an UPLINK directory.
    void close() {
      if (broken_) return;
      if (static_cast<std::uint64_t>(index_) + 1 != slots_) return;  // more slots than read
      Dir d = p_.read_dir(next_, "closing directory after the last " + what_);
      if (!d.uplink_only)
        p_.fail(d.offset, what_ + " list: expected a closing UPLINK directory after child " +
                              std::to_string(index_ ? index_ - 1 : 0));
    }

   private:
    Parser& p_;
    std::uint64_t next_;
    std::uint32_t slots_;
    std::string what_;
    std::uint64_t pos_;
    std::uint32_t index_ = 0;
    bool broken_ = false;
  };

  /// Dispatches the entries of a directory: `take` returns true when it accepted a
  /// known entry; everything else is kept as an unknown entry. First occurrence wins.
  /// `known` lists the fields `take` interprets: one of them stored in a form `take`
  /// refuses, or occurring twice, is tolerated like the original library does, with a
  /// warning; so is an entry of an unknown type code.
  template <std::size_t N>
  void fields(const Dir& d, EntryOrder& order, const KnownField (&known)[N],
              const std::function<bool(const Entry&)>& take, const std::string& where) {
    std::unordered_set<std::uint16_t> seen;
    for (const Entry& e : d.entries) {
      order.tags.push_back(e.tag);
      const KnownField* field = nullptr;
      for (const KnownField& k : known)
        if (k.tag == e.tag) field = &k;
      const bool first = seen.insert(e.tag).second;
      if (first && take(e)) continue;
      UnknownEntry u;
      u.tag = e.tag;
      u.type = e.type;
      u.count = e.count;
      u.data = data(e, &u.out_of_line);
      if (!u.out_of_line) u.data.assign(e.raw + 8, e.raw + 12);  // all 4 inline bytes, verbatim
      const std::string label =
          where + ": " + (field ? std::string(field->name) + " (tag " + hex16(e.tag) + ")"
                                : "tag " + hex16(e.tag));
      if (type_size(e.type) == 0) {
        warn(e.pos + 2, label + " has the unknown type code " + std::to_string(e.type) +
                            " (valid are 0..12); its 4 value bytes are kept unread");
      } else if (field && !first) {
        warn(e.pos, label + " occurs again in the directory; the first one is used");
      } else if (field) {
        std::string found = std::to_string(e.count) + " " + type_name(e.type);
        if (e.type == kAscii) found += string_defect(u);
        std::string then = *field->when_ignored ? std::string("; ") + field->when_ignored : "";
        warn(e.pos, label + " is stored as " + found + ", expected " + field->expected +
                        "; ignored as the original library does" + then);
      }
      order.unknown.push_back(std::move(u));
    }
  }

  /// " without a terminating NUL" / " with an embedded NUL" / "" for an ASCII entry.
  static std::string string_defect(const UnknownEntry& u) {
    const std::size_t n = std::min<std::size_t>(u.count, u.data.size());
    if (n == 0) return " (not even a NUL)";
    auto end = u.data.begin() + static_cast<std::ptrdiff_t>(n);
    if (*(end - 1) != 0) return " without a terminating NUL";
    if (std::find(u.data.begin(), end, std::uint8_t{0}) != end - 1) return " with an embedded NUL";
    return "";
  }

  // Typed getters: return false (entry treated as absent/unknown) on a type mismatch.
  bool get_u32(const Entry& e, std::uint32_t& v) {
    if (e.type != kUInt32 || e.count != 1) return false;
    v = e.value;
    return true;
  }
  bool get_string(const Entry& e, std::optional<std::string>& s) {
    if (e.type != kAscii || e.count == 0) return false;
    std::vector<std::uint8_t> b = data(e);
    if (b.back() != 0) return false;  // keep unterminated strings verbatim as unknown
    auto nul = std::find(b.begin(), b.end(), std::uint8_t{0});
    if (nul != b.end() - 1) return false;  // embedded NUL: keep verbatim
    s = std::string(b.begin(), nul);
    return true;
  }
  bool get_floats(const Entry& e, std::size_t n, float* out, bool allow_double) {
    if (e.count != n) return false;
    if (e.type == kFloat) {
      std::vector<std::uint8_t> b = data(e);
      for (std::size_t i = 0; i < n; ++i) out[i] = load_bef(b.data() + 4 * i);
      return true;
    }
    if (e.type == kDouble && allow_double) {
      std::vector<std::uint8_t> b = data(e);
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(load_bed(b.data() + 8 * i));
      return true;
    }
    return false;
  }
  bool get_u32s(const Entry& e, std::vector<std::uint32_t>& out) {
    if (e.type != kUInt32) return false;
    std::vector<std::uint8_t> b = data(e);
    out.resize(e.count);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = load_be32(b.data() + 4 * i);
    return true;
  }
  bool get_floatv(const Entry& e, std::vector<float>& out) {
    if (e.type != kFloat) return false;
    std::vector<std::uint8_t> b = data(e);
    out.resize(e.count);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = load_bef(b.data() + 4 * i);
    return true;
  }

  const Source& src_;
  const std::string& name_;
  const WarningHandler& warn_;
  std::unordered_set<std::uint64_t> visited_;
  std::map<std::uint64_t, std::uint64_t> record_blocks_;  // start -> end
  std::uint64_t budget_ = 0;
};

void parse_header(Parser& p, const Dir& root, Header& h, std::uint32_t& list_idx) {
  list_idx = 0;
  p.fields(root, h.entries, kHeaderFields, [&](const Entry& e) {
    float f[16];
    switch (e.tag) {
      case kTitle: return p.get_string(e, h.title);
      case kAuthor: return p.get_string(e, h.author);
      case kApplicationTag: return p.get_string(e, h.application);
      case kDescription: return p.get_string(e, h.description);
      case kDate: return p.get_string(e, h.date);
      case kVersion: {
        std::uint32_t v;
        if (!p.get_u32(e, v)) return false;
        h.version = v;
        return true;
      }
      case kRightVec: case kUpVec: case kBackVec: {
        if (!p.get_floats(e, 3, f, false)) return false;
        Vec3f v{f[0], f[1], f[2]};
        (e.tag == kRightVec ? h.right_vector : e.tag == kUpVec ? h.up_vector : h.back_vector) = v;
        return true;
      }
      case kDefaultUnits:
        if (!p.get_floats(e, 1, f, true)) return false;
        h.default_units = f[0];
        return true;
      case kSceneCamera: {
        if (!p.get_floats(e, 16, f, false)) return false;
        Mat4f m;
        std::copy(f, f + 16, m.begin());
        h.scene_camera_transform = m;
        return true;
      }
      case kBoundingBox:
        if (!p.get_floats(e, 6, f, true)) return false;
        h.bounding_box = BoundingBox{{f[0], f[1], f[2]}, {f[3], f[4], f[5]}};
        return true;
      case kSetListIdx: return p.get_u32(e, list_idx);
      default: return false;
    }
  }, "main header");
}

void parse_set(Parser& p, const Dir& d, SurfelSet& set, SetInfo& info, std::uint32_t& num_res,
               const std::string& what) {
  num_res = 1;
  std::optional<std::uint32_t> surfel_size;
  std::optional<std::vector<std::uint32_t>> words;
  std::vector<std::uint16_t> indices;
  std::vector<std::uint32_t> offsets;
  bool have_indices = false, have_offsets = false;
  std::uint64_t indices_pos = d.offset;
  std::vector<std::uint32_t> marker_idx;
  std::vector<float> marker_u, marker_v;
  std::vector<std::uint32_t> rels;
  std::uint32_t version = 0;
  std::uint64_t version_pos = 0;
  set.format_version = 0;
  p.fields(d, set.entries, kSetFields, [&](const Entry& e) {
    float f[16];
    std::uint32_t v;
    switch (e.tag) {
      case kNumResolutions: return p.get_u32(e, num_res);
      case kRes0Idx:
        if (!p.get_u32(e, v)) return false;
        set.res0_index = v;
        return true;
      case kFormatVersion:
        if (!p.get_u32(e, version)) return false;
        version_pos = e.pos;
        return true;
      case kSurfelSize:
        if (!p.get_u32(e, v)) return false;
        surfel_size = v;
        return true;
      case kProperties: {
        std::vector<std::uint32_t> w;
        if (e.count == 0 || !p.get_u32s(e, w)) return false;
        words = std::move(w);
        return true;
      }
      case kPropIndices: {
        if (e.type != kUInt16) return false;
        std::vector<std::uint8_t> b = p.data(e);
        indices.resize(e.count);
        for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = load_be16(b.data() + 2 * i);
        have_indices = true;
        indices_pos = e.pos;
        return true;
      }
      case kPropOffsets:
        have_offsets = p.get_u32s(e, offsets);
        return have_offsets;
      case kSetUnits:
        if (!p.get_floats(e, 1, f, false)) return false;
        set.units = f[0];
        return true;
      case kTransform: {
        if (!p.get_floats(e, 16, f, false)) return false;
        Mat4f m;
        std::copy(f, f + 16, m.begin());
        set.transform = m;
        return true;
      }
      case kBoundingBox:
        if (!p.get_floats(e, 6, f, true)) return false;
        set.bounding_box = BoundingBox{{f[0], f[1], f[2]}, {f[3], f[4], f[5]}};
        return true;
      case kIdentifier: return p.get_string(e, set.identifier);
      case kMarkerIdx: return p.get_u32s(e, marker_idx);
      case kMarkerU: return p.get_floatv(e, marker_u);
      case kMarkerV: return p.get_floatv(e, marker_v);
      case kFeatureRels:
        if (e.count % 2 != 0) return false;
        return p.get_u32s(e, rels);
      default: return false;
    }
  }, what);
  if (version >> 16)
    p.fail(version_pos + 8, what + ": unsupported surfel-set format version " +
                                std::to_string(version) + " (expected 0..65535)");
  set.format_version = version;
  if (!surfel_size)
    p.fail(d.offset, what + ": expected SURFEL_SET_SURFEL_SIZE (UINT32) in the set directory");
  if (!words)
    p.fail(d.offset, what + ": expected SURFEL_SET_PROPERTIES (UINT32 words) in the set directory");
  PropertySet props(*words);
  RecordLayout layout;
  if (have_indices || have_offsets) {
    if (!(have_indices && have_offsets) || indices.size() != offsets.size())
      p.fail(indices_pos, what + ": expected PROP_INDICES and PROP_OFFSETS of equal length");
    for (std::size_t i = 0; i < indices.size(); ++i) layout.fields.push_back({indices[i], offsets[i]});
    layout.explicit_offsets = true;
  } else {
    layout = compute_layout(props, true);
    layout.explicit_offsets = false;
  }
  layout.surfel_size = *surfel_size;
  RecordPlan plan(props, layout);
  if (!plan.overflows().empty()) {
    const auto& o = plan.overflows().front();
    p.fail(d.offset, what + ": surfel size " + std::to_string(*surfel_size) +
                         " is smaller than its properties (" +
                         std::string(property_name(o.property)) + " at offset " +
                         std::to_string(o.offset) + " needs " + std::to_string(o.size) +
                         " bytes)");
  }
  set.set_properties(props);
  set.mutable_resolutions().clear();
  set.set_stored_layout(layout);
  info.plan = std::move(plan);
  std::size_t m = marker_idx.size();
  set.markers.resize(m);
  for (std::size_t i = 0; i < m; ++i)
    set.markers[i] = {marker_idx[i], i < marker_u.size() ? marker_u[i] : 0.0f,
                      i < marker_v.size() ? marker_v[i] : 0.0f};
  for (std::size_t i = 0; i + 1 < rels.size(); i += 2) set.feature_relations.push_back({rels[i], rels[i + 1]});
}

void parse_resolution(Parser& p, const Dir& d, const RecordPlan& plan, Resolution& res,
                      ResolutionInfo& info, bool tolerant, const std::string& what) {
  std::uint32_t n = 0;
  std::optional<Entry> data;
  p.fields(d, res.entries, kResolutionFields, [&](const Entry& e) {
    switch (e.tag) {
      case kNumSurfels: return p.get_u32(e, n);
      case kRslData:
        if (e.type != kLdb) return false;
        data = e;
        return true;
      default: return false;
    }
  }, what);
  info.num_surfels = n;
  const std::uint64_t rs = plan.record_size();
  const std::uint64_t need = rs * n;
  if (n > 0 && rs == 0)
    p.fail(d.offset, what + ": " + std::to_string(n) + " surfels with a surfel size of 0");
  if (!data) {
    if (n > 0 && !tolerant)
      p.fail(d.offset, what + ": expected SURFEL_RSL_DATA for " + std::to_string(n) + " surfels");
    info.data_offset = d.term.pos + kEntrySize;  // where the original reader continues
  } else {
    info.data_offset = data->value;
    if (!tolerant) {
      if (data->count < need)
        p.fail(data->pos + 4, what + ": SURFEL_RSL_DATA holds " + std::to_string(data->count) +
                                  " bytes, expected NUM_SURFELS x SURFEL_SIZE = " +
                                  std::to_string(need));
      if (data->value > p.size() || p.size() - data->value < need)
        p.fail(data->pos + 8, what + ": surfel records (" + std::to_string(need) +
                                  " bytes at offset " + std::to_string(data->value) +
                                  ") extend past the end of the file (" +
                                  std::to_string(p.size()) + " bytes)");
    }
  }
  info.available = n;
  if (tolerant && rs > 0) {
    std::uint64_t avail = info.data_offset < p.size() ? (p.size() - info.data_offset) / rs : 0;
    info.available = std::min<std::uint64_t>(n, avail);
  }
  if (!tolerant && need > 0) {
    // Surfel record blocks of different resolutions must not overlap.
    std::uint64_t lo = info.data_offset, hi = info.data_offset + need;
    auto it = p.record_blocks_.lower_bound(lo);
    bool overlap = (it != p.record_blocks_.end() && it->first < hi) ||
                   (it != p.record_blocks_.begin() && std::prev(it)->second > lo);
    if (overlap)
      p.fail(data->pos + 8, what + ": surfel records at offset " + std::to_string(lo) +
                                " overlap the records of another resolution");
    p.record_blocks_.emplace(lo, hi);
  }
  p.budget_ += info.available * rs;
  if (info.available * rs > 0 && p.budget_ > p.size())
    p.fail(data ? data->pos + 8 : d.offset,
           what + ": surfel records overlap other data (more data referenced than the file holds)");
}

}  // namespace

namespace {

/// The normal an undecodable cubic code at record `first` repeats when decoding starts
/// there: the last decodable one before it (read backwards, block by block).
Vec3f normal_before(const Source& src, const RecordPlan& plan, const ResolutionInfo& res,
                    std::uint64_t first) {
  if (first == 0 || !plan.has_cubic_normals()) return {};
  const std::size_t rs = plan.record_size();
  if (const std::uint8_t* base = src.data())
    return plan.last_normal(base + res.data_offset, static_cast<std::size_t>(first)).value_or(Vec3f{});
  const std::size_t block = std::max<std::size_t>(1, (std::size_t{1} << 16) / rs);
  std::vector<std::uint8_t> buf;
  for (std::uint64_t end = first; end > 0;) {
    const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(end, block));
    buf.resize(k * rs);
    src.read(res.data_offset + (end - k) * rs, buf.size(), buf.data());
    if (auto v = plan.last_normal(buf.data(), k)) return *v;
    end -= k;
  }
  return {};
}

}  // namespace

void load_records(const Source& src, const std::string& name, const RecordPlan& plan,
                  const ResolutionInfo& res, std::uint64_t first, std::uint64_t n,
                  Resolution& out, std::uint64_t out_first) {
  const std::size_t rs = plan.record_size();
  if (n == 0 || rs == 0) return;
  std::uint64_t off = res.data_offset + first * rs;
  if (off > src.size() || (src.size() - off) / rs < n)
    throw Error(name, off, "surfel records extend past the end of the file");
  const Vec3f before = out_first == 0 ? normal_before(src, plan, res, first) : Vec3f{};
  if (const std::uint8_t* base = src.data()) {
    plan.decode(base + off, static_cast<std::size_t>(n), out, static_cast<std::size_t>(out_first),
                before);
    return;
  }
  const std::size_t chunk = std::max<std::size_t>(1, (std::size_t{1} << 20) / rs);
  std::vector<std::uint8_t> buf(std::min<std::uint64_t>(n, chunk) * rs);
  for (std::uint64_t done = 0; done < n;) {
    std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n - done, chunk));
    src.read(off, k * rs, buf.data());
    plan.decode(buf.data(), k, out, static_cast<std::size_t>(out_first + done), before);
    off += k * rs;
    done += k;
  }
}

void parse(const Source& src, const std::string& name, Scene& scene, std::vector<SetInfo>& info,
           bool load, ParseNotes* notes, const WarningHandler& warn) {
  Parser p(src, name, warn);
  const bool tolerant = notes != nullptr;
  scene = Scene{};
  info.clear();
  std::optional<Dir> list;
  std::uint32_t num_sets = 0;
  std::uint64_t root_next = 0;
  std::optional<Parser::Children> root_kids;
  try {
    if (src.size() < kHeaderSize)
      p.fail(0, "expected a 20-byte GFF header, file has " + std::to_string(src.size()) + " bytes");
    std::uint8_t h[kHeaderSize];
    src.read(0, kHeaderSize, h);
    if (std::memcmp(h, "GFLF", 4) != 0) p.fail(0, "not an SFL file: expected magic \"GFLF\"");
    if ((load_be32(h + 4) >> 8) & 0xFF) p.fail(4, "unknown major GFF version");
    if (std::memcmp(h + 8, "SFLF", 4) != 0)
      p.fail(8, "not an SFL file: expected format-instance magic \"SFLF\"");
    if ((load_be32(h + 12) >> 8) & 0xFF) p.fail(12, "unsupported SFL format version");
    Dir root = p.read_dir(load_be32(h + 16), "root directory");
    std::uint32_t list_idx = 0;
    parse_header(p, root, scene.header, list_idx);
    Parser::Children kids(p, root, "root child");
    for (std::uint32_t i = 0;; ++i) {
      Dir d = kids.next();
      if (i == list_idx) {
        list = std::move(d);
        break;
      }
    }
    p.fields(*list, scene.header.list_entries, kListFields, [&](const Entry& e) {
      return e.tag == kNumSurfelSets && p.get_u32(e, num_sets);
    }, "surfel-set list");
    root_next = root.next;
    root_kids.emplace(std::move(kids));
  } catch (const Error&) {
    if (!tolerant) throw;
    notes->open_failed = true;
    return;
  }
  if (tolerant) num_sets = std::min<std::uint32_t>(num_sets, kMaxChildSlots);
  Parser::Children sets(p, *list, "surfel set");
  for (std::uint32_t s = 0; s < num_sets; ++s) {
    if (tolerant && sets.broken()) {
      // Every later set is unreachable too: counted, not built.
      notes->unreachable_sets = num_sets - s;
      break;
    }
    scene.sets.emplace_back();
    scene.sets.back().mutable_resolutions().clear();
    info.emplace_back();
    if (tolerant) notes->sets.emplace_back();
    SurfelSet& set = scene.sets.back();
    SetInfo& si = info.back();
    std::string what = "surfel set " + std::to_string(s);
    std::optional<Dir> sd;
    std::uint32_t num_res = 0;
    try {
      sd = sets.next();
      parse_set(p, *sd, set, si, num_res, what);
    } catch (const Error&) {
      if (!tolerant) throw;
      notes->sets.back().failed = true;
      continue;
    }
    if (tolerant) num_res = std::min<std::uint32_t>(num_res, kMaxChildSlots);
    Parser::Children kids(p, *sd, what + " resolution");
    for (std::uint32_t r = 0; r < num_res; ++r) {
      if (tolerant && kids.broken()) {
        // Every later resolution is unreachable too: counted, not built (a count of
        // up to 1024 in a tiny file must not create 1024 resolutions per set).
        notes->sets.back().unreachable_resolutions = num_res - r;
        break;
      }
      Resolution& res = set.mutable_resolutions().emplace_back();
      si.resolutions.emplace_back();
      if (tolerant) notes->sets.back().resolutions.emplace_back();
      std::string rwhat = what + " resolution " + std::to_string(r);
      try {
        Dir rd = kids.next();
        parse_resolution(p, rd, *si.plan, res, si.resolutions.back(), tolerant, rwhat);
      } catch (const Error&) {
        if (!tolerant) throw;
        notes->sets.back().resolutions.back().failed = true;
        continue;
      }
      const ResolutionInfo& ri = si.resolutions.back();
      if (tolerant && ri.available < ri.num_surfels) {
        notes->sets.back().resolutions.back().records_failed = true;
        notes->sets.back().resolutions.back().fail_at = ri.available;
        notes->sets.back().resolutions.back().num_surfels = ri.num_surfels;
      }
      std::uint64_t n = load ? ri.available : 0;
      EntryOrder entries = std::move(res.entries);
      si.plan->prepare(res, static_cast<std::size_t>(n));
      res.entries = std::move(entries);
      load_records(src, name, *si.plan, ri, 0, n, res, 0);
    }
    if (!tolerant) kids.close();
  }
  if (!tolerant) {
    // The whole tree must be present, including the closing directories of the set
    // list, of the root's children and of the top level (a file cut short loses them first).
    sets.close();
    root_kids->close();
    Dir top = p.read_dir(root_next, "top-level closing directory");
    if (!top.uplink_only) p.fail(top.offset, "expected the top-level closing UPLINK directory");
  }
}

}  // namespace sfl::detail
