#include "writer.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "detail.h"
#include "sfl/error.h"

namespace sfl::detail {

// ---- sinks -----------------------------------------------------------------

void MemorySink::write(const std::uint8_t* p, std::size_t n) {
  bytes.insert(bytes.end(), p, p + n);
  pos_ += n;
}
void MemorySink::patch32(std::uint64_t off, std::uint32_t v) { store_be32(bytes.data() + off, v); }
std::uint8_t* MemorySink::reserve(std::size_t n) {
  bytes.resize(static_cast<std::size_t>(pos_) + n);
  return bytes.data() + pos_;
}
void MemorySink::commit(std::size_t n) {
  pos_ += n;
  bytes.resize(static_cast<std::size_t>(pos_));
}

FileSink::FileSink(const std::filesystem::path& path) : file_(path), buf_(std::size_t{1} << 22) {}

void FileSink::flush() {
  file_.write(buf_.data(), used_);
  flushed_ += used_;
  used_ = 0;
}

void FileSink::write(const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    if (used_ == buf_.size()) flush();
    std::size_t k = std::min(n, buf_.size() - used_);
    std::memcpy(buf_.data() + used_, p, k);
    used_ += k;
    p += k;
    n -= k;
    pos_ += k;
  }
}

void FileSink::patch32(std::uint64_t off, std::uint32_t v) {
  if (off >= flushed_) {
    store_be32(buf_.data() + (off - flushed_), v);
    return;
  }
  std::uint8_t b[4];
  store_be32(b, v);
  if (off + 4 > flushed_) flush();  // straddles the flushed part and the buffer
  file_.write_at(off, b, 4);
}

std::uint8_t* FileSink::reserve(std::size_t n) {
  if (buf_.size() - used_ < n) {
    flush();
    if (buf_.size() < n) buf_.resize(n);
  }
  return buf_.data() + used_;
}

void FileSink::commit(std::size_t n) {
  used_ += n;
  pos_ += n;
}

void FileSink::finish() {
  flush();
  file_.commit();
}

// ---- entry helpers ---------------------------------------------------------

namespace {

OutEntry inline_entry(std::uint16_t tag, std::uint16_t type, std::uint32_t count,
                      std::uint32_t value) {
  OutEntry e{tag, type, count, std::vector<std::uint8_t>(4), false};
  store_be32(e.data.data(), value);
  return e;
}
OutEntry u32_entry(std::uint16_t tag, std::uint32_t v) { return inline_entry(tag, kUInt32, 1, v); }
OutEntry u32s_entry(std::uint16_t tag, const std::vector<std::uint32_t>& v) {
  OutEntry e{tag, kUInt32, static_cast<std::uint32_t>(v.size()), {}, v.size() > 1};
  e.data.resize(v.size() * 4);
  for (std::size_t i = 0; i < v.size(); ++i) store_be32(e.data.data() + 4 * i, v[i]);
  return e;
}
OutEntry floats_entry(std::uint16_t tag, const float* f, std::size_t n) {
  OutEntry e{tag, kFloat, static_cast<std::uint32_t>(n), {}, n > 1};
  e.data.resize(n * 4);
  for (std::size_t i = 0; i < n; ++i) store_bef(e.data.data() + 4 * i, f[i]);
  return e;
}
OutEntry string_entry(std::uint16_t tag, const std::string& s) {
  OutEntry e{tag, kAscii, static_cast<std::uint32_t>(s.size() + 1), {}, s.size() + 1 > 4};
  e.data.assign(s.begin(), s.end());
  e.data.push_back(0);
  return e;
}
OutEntry unknown_entry(const UnknownEntry& u) {
  OutEntry e{u.tag, u.type, u.count, u.data, u.out_of_line};
  if (!e.out_of_line) e.data.resize(4, 0);
  return e;
}
std::optional<OutEntry> opt_string(std::uint16_t tag, const std::optional<std::string>& s) {
  if (!s) return std::nullopt;
  return string_entry(tag, *s);
}
std::optional<OutEntry> opt_vec(std::uint16_t tag, const std::optional<Vec3f>& v) {
  if (!v) return std::nullopt;
  float f[3] = {v->x, v->y, v->z};
  return floats_entry(tag, f, 3);
}
std::optional<OutEntry> opt_mat(std::uint16_t tag, const std::optional<Mat4f>& m) {
  if (!m) return std::nullopt;
  return floats_entry(tag, m->data(), 16);
}
std::optional<OutEntry> opt_box(const std::optional<BoundingBox>& b) {
  if (!b) return std::nullopt;
  float f[6] = {b->min.x, b->min.y, b->min.z, b->max.x, b->max.y, b->max.z};
  return floats_entry(kBoundingBox, f, 6);
}
std::optional<OutEntry> opt_float(std::uint16_t tag, const std::optional<float>& v) {
  if (!v) return std::nullopt;
  return floats_entry(tag, &*v, 1);
}
bool contains(const EntryOrder& o, std::uint16_t tag) {
  return std::find(o.tags.begin(), o.tags.end(), tag) != o.tags.end();
}
/// Auto-written tags: present for new scenes, when the file had them, or when
/// the value differs from the reader's default.
bool auto_present(const EntryOrder& o, std::uint16_t tag, bool non_default) {
  return o.tags.empty() || contains(o, tag) || non_default;
}

}  // namespace

std::vector<OutEntry> WriterCore::order(
    const EntryOrder& ord, std::vector<std::pair<std::uint16_t, std::optional<Out>>> known) {
  std::vector<Out> out;
  std::vector<bool> done(known.size(), false);
  std::size_t u = 0;
  for (std::uint16_t tag : ord.tags) {
    bool emitted = false;
    for (std::size_t k = 0; k < known.size(); ++k) {
      if (known[k].first == tag && known[k].second && !done[k]) {
        out.push_back(std::move(*known[k].second));
        done[k] = emitted = true;
        break;
      }
    }
    if (!emitted && u < ord.unknown.size() && ord.unknown[u].tag == tag)
      out.push_back(unknown_entry(ord.unknown[u++]));
  }
  for (std::size_t k = 0; k < known.size(); ++k)
    if (known[k].second && !done[k]) out.push_back(std::move(*known[k].second));
  for (; u < ord.unknown.size(); ++u) out.push_back(unknown_entry(ord.unknown[u]));
  return out;
}


WriterCore::Blob WriterCore::build(const std::vector<Out>& entries) {
  Blob b;
  b.base = sink_.pos();
  std::size_t n = entries.size();
  b.bytes.assign(n * kEntrySize, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Out& e = entries[i];
    std::uint8_t* p = b.bytes.data() + i * kEntrySize;
    store_be16(p, e.tag);
    store_be16(p + 2, e.type);
    store_be32(p + 4, e.count);
    if (!e.out_of_line) {
      std::memcpy(p + 8, e.data.data(), std::min<std::size_t>(4, e.data.size()));
    } else if (!e.data.empty()) {
      while (b.bytes.size() % 4) b.bytes.push_back(0);
      std::uint64_t off = b.base + b.bytes.size();
      if (off > 0xFFFFFFFFu) fail("file exceeds 4 GiB, the limit of the format's 32-bit offsets");
      store_be32(b.bytes.data() + i * kEntrySize + 8, static_cast<std::uint32_t>(off));
      b.bytes.insert(b.bytes.end(), e.data.begin(), e.data.end());
    }
  }
  while (b.bytes.size() % 4) b.bytes.push_back(0);
  return b;
}

void WriterCore::fail(const std::string& what) { throw Error(name_, sink_.pos(), what); }

void WriterCore::check_offset() {
  if (sink_.pos() > 0xFFFFFFFFu) fail("file exceeds 4 GiB, the limit of the format's 32-bit offsets");
}

void WriterCore::write_blob(const Blob& b) {
  sink_.write(b.bytes.data(), b.bytes.size());
  check_offset();
}

void WriterCore::pad4() {
  static const std::uint8_t zeros[4] = {};
  if (sink_.pos() % 4) sink_.write(zeros, 4 - sink_.pos() % 4);
}

// ---- the writer ------------------------------------------------------------

WriterCore::WriterCore(Sink& sink, std::string name, const Header& h)
    : sink_(sink), name_(std::move(name)), header_(h) {
  std::uint8_t head[kHeaderSize] = {'G', 'F', 'L', 'F', 0, 0, 0, 0, 'S', 'F', 'L', 'F',
                                    0,   0,   0,   0,   0, 0, 0, 0x14};
  sink_.write(head, sizeof head);
  const EntryOrder& o = h.entries;
  std::optional<Out> version;
  if (h.version) version = u32_entry(kVersion, *h.version);
  std::optional<Out> list_idx;
  if (auto_present(o, kSetListIdx, false)) list_idx = u32_entry(kSetListIdx, 0);
  std::vector<Out> entries = order(
      o, {{kTitle, opt_string(kTitle, h.title)},
          {kAuthor, opt_string(kAuthor, h.author)},
          {kApplicationTag, opt_string(kApplicationTag, h.application)},
          {kDescription, opt_string(kDescription, h.description)},
          {kVersion, version},
          {kDate, opt_string(kDate, h.date)},
          {kRightVec, opt_vec(kRightVec, h.right_vector)},
          {kUpVec, opt_vec(kUpVec, h.up_vector)},
          {kBackVec, opt_vec(kBackVec, h.back_vector)},
          {kDefaultUnits, opt_float(kDefaultUnits, h.default_units)},
          {kSceneCamera, opt_mat(kSceneCamera, h.scene_camera_transform)},
          {kBoundingBox, opt_box(h.bounding_box)},
          {kSetListIdx, list_idx}});
  entries.push_back(u32_entry(kNumChildren, 2));
  entries.push_back(inline_entry(kDownlink, k2Offset, 0, 0));
  Blob b = build(entries);
  std::size_t dl = entries.size() - 1;
  store_be32(b.bytes.data() + dl * kEntrySize + 8, static_cast<std::uint32_t>(b.base + b.bytes.size()));
  root_next_ = b.entry_pos(dl) + 4;
  write_blob(b);
}

void WriterCore::ensure_list(bool has_sets) {
  if (list_written_) return;
  list_written_ = true;
  const EntryOrder& o = header_.list_entries;
  std::optional<Out> num;
  if (auto_present(o, kNumSurfelSets, has_sets)) num = u32_entry(kNumSurfelSets, 0);
  std::vector<Out> entries = order(o, {{kNumSurfelSets, num}});
  std::size_t num_idx = 0;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].tag == kNumSurfelSets && num) num_idx = i + 1;
  if (has_sets) {
    entries.push_back(u32_entry(kNumChildren, 1));
    entries.push_back(inline_entry(kDownlink, k2Offset, 0, 0));
  } else {
    entries.push_back(inline_entry(kLink, kOffset, 1, 0));
  }
  Blob b = build(entries);
  std::uint32_t after = static_cast<std::uint32_t>(b.base + b.bytes.size());
  std::size_t last = entries.size() - 1;
  store_be32(b.bytes.data() + last * kEntrySize + 8, after);
  if (num_idx) list_num_sets_ = b.entry_pos(num_idx - 1) + 8;
  list_children_ = b.entry_pos(last - 1) + 8;
  list_next_ = b.entry_pos(last) + 4;
  write_blob(b);
}

void WriterCore::begin_set(const SurfelSet& set, std::optional<std::size_t> hint) {
  if (finished_ || in_set_) fail("begin_set called inside a set or after finish");
  ensure_list(true);
  if (num_sets_ + 1 >= kMaxChildSlots) fail("too many surfel sets (the format allows 1023)");
  set_ = SurfelSet();
  set_.identifier = set.identifier;
  set_.transform = set.transform;
  set_.units = set.units;
  set_.bounding_box = set.bounding_box;
  set_.res0_index = set.res0_index;
  set_.format_version = set.format_version;
  set_.markers = set.markers;
  set_.feature_relations = set.feature_relations;
  set_.entries = set.entries;
  set_.mutable_resolutions().clear();
  set_.set_properties(set.properties());
  layout_ = set.write_layout();
  plan_.emplace(set.properties(), layout_);
  if (!plan_->overflows().empty())
    fail("surfel size " + std::to_string(layout_.surfel_size) + " smaller than property " +
         std::string(property_name(plan_->overflows().front().property)));
  set_hint_ = hint;
  in_set_ = true;
  set_dir_written_ = false;
  num_res_ = 0;
  ++num_sets_;
}

void WriterCore::ensure_set_dir(bool has_children) {
  if (set_dir_written_) return;
  set_dir_written_ = true;
  const SurfelSet& s = set_;
  const EntryOrder& o = s.entries;
  std::optional<Out> num_res, version, indices, offsets, res0, markers_i, markers_u, markers_v,
      rels;
  std::size_t hint = set_hint_.value_or(has_children ? 1 : 0);
  if (auto_present(o, kNumResolutions, hint != 1 || !has_children))
    num_res = u32_entry(kNumResolutions, has_children ? static_cast<std::uint32_t>(hint) : 0);
  if (auto_present(o, kFormatVersion, s.format_version != 0))
    version = u32_entry(kFormatVersion, s.format_version);
  if (layout_.explicit_offsets) {
    std::vector<std::uint32_t> offs;
    OutEntry ie{kPropIndices, kUInt16, static_cast<std::uint32_t>(layout_.fields.size()), {},
                layout_.fields.size() > 2};
    for (const FieldLayout& f : layout_.fields) {
      ie.data.push_back(static_cast<std::uint8_t>(f.bit >> 8));
      ie.data.push_back(static_cast<std::uint8_t>(f.bit));
      offs.push_back(f.offset);
    }
    indices = ie;
    offsets = u32s_entry(kPropOffsets, offs);
  }
  if (s.res0_index) res0 = u32_entry(kRes0Idx, *s.res0_index);
  if (!s.markers.empty()) {
    std::vector<std::uint32_t> idx;
    std::vector<float> u, v;
    for (const Marker& m : s.markers) {
      idx.push_back(m.surfel);
      u.push_back(m.u);
      v.push_back(m.v);
    }
    markers_i = u32s_entry(kMarkerIdx, idx);
    markers_u = floats_entry(kMarkerU, u.data(), u.size());
    markers_v = floats_entry(kMarkerV, v.data(), v.size());
  }
  if (!s.feature_relations.empty()) {
    std::vector<std::uint32_t> r;
    for (const FeatureRelation& f : s.feature_relations) {
      r.push_back(f.from);
      r.push_back(f.to);
    }
    rels = u32s_entry(kFeatureRels, r);
  }
  std::vector<Out> entries =
      order(o, {{kNumResolutions, num_res},
                {kFormatVersion, version},
                {kSurfelSize, u32_entry(kSurfelSize, layout_.surfel_size)},
                {kProperties, u32s_entry(kProperties, s.properties().words())},
                {kPropIndices, indices},
                {kPropOffsets, offsets},
                {kRes0Idx, res0},
                {kIdentifier, opt_string(kIdentifier, s.identifier)},
                {kTransform, opt_mat(kTransform, s.transform)},
                {kSetUnits, opt_float(kSetUnits, s.units)},
                {kBoundingBox, opt_box(s.bounding_box)},
                {kMarkerIdx, markers_i},
                {kMarkerU, markers_u},
                {kMarkerV, markers_v},
                {kFeatureRels, rels}});
  std::size_t num_idx = 0;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].tag == kNumResolutions && num_res && !entries[i].out_of_line) {
      num_idx = i + 1;
      break;
    }
  if (has_children) {
    entries.push_back(u32_entry(kNumChildren, 1));
    entries.push_back(inline_entry(kDownlink, k2Offset, 0, 0));
  } else {
    entries.push_back(inline_entry(kLink, kOffset, 1, 0));
  }
  Blob b = build(entries);
  std::size_t last = entries.size() - 1;
  store_be32(b.bytes.data() + last * kEntrySize + 8,
             static_cast<std::uint32_t>(b.base + b.bytes.size()));
  set_num_res_.reset();
  if (num_idx) set_num_res_ = b.entry_pos(num_idx - 1) + 8;
  set_children_ = b.entry_pos(last - 1) + 8;
  set_next_ = b.entry_pos(last) + 4;
  write_blob(b);
}

void WriterCore::begin_resolution(const Resolution* proto) {
  if (!in_set_ || in_res_) fail("begin_resolution called outside a set or inside a resolution");
  if (num_res_ + 1 >= kMaxChildSlots) fail("too many resolutions (the format allows 1023)");
  ensure_set_dir(true);
  static const EntryOrder kEmpty;
  const EntryOrder& o = proto ? proto->entries : kEmpty;
  bool nonempty = !proto || !proto->empty();
  std::optional<Out> num, data;
  if (auto_present(o, kNumSurfels, nonempty)) num = u32_entry(kNumSurfels, 0);
  if (auto_present(o, kRslData, nonempty)) data = OutEntry{kRslData, kLdb, 0, {0, 0, 0, 0}, false};
  std::vector<Out> entries = order(o, {{kNumSurfels, num}, {kRslData, data}});
  std::size_t num_idx = 0, data_idx = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].tag == kNumSurfels && num && !num_idx) num_idx = i + 1;
    if (entries[i].tag == kRslData && data && !data_idx && entries[i].type == kLdb &&
        !entries[i].out_of_line)
      data_idx = i + 1;
  }
  entries.push_back(inline_entry(kLink, kOffset, 1, 0));
  Blob b = build(entries);
  res_num_.reset();
  if (num_idx) res_num_ = b.entry_pos(num_idx - 1) + 8;
  res_data_ = data_idx ? b.entry_pos(data_idx - 1) + 4 : 0;
  res_link_ = b.entry_pos(entries.size() - 1) + 8;
  write_blob(b);
  data_start_ = sink_.pos();
  num_surfels_ = 0;
  in_res_ = true;
  ++num_res_;
}

void WriterCore::write(const Resolution& chunk, std::size_t first, std::size_t n) {
  if (!in_res_) fail("write called outside a resolution");
  if (first > chunk.size() || chunk.size() - first < n) fail("write: surfel range out of bounds");
  const std::size_t rs = plan_->record_size();
  if (num_surfels_ + n > 0xFFFFFFFFu) fail("too many surfels in one resolution (limit 2^32-1)");
  if (rs == 0) {
    num_surfels_ += n;
    return;
  }
  const std::size_t chunk_records = std::max<std::size_t>(1, (std::size_t{1} << 20) / rs);
  for (std::size_t done = 0; done < n;) {
    std::size_t k = std::min(n - done, chunk_records);
    std::uint8_t* dst = sink_.reserve(k * rs);
    plan_->encode(chunk, first + done, k, dst);
    sink_.commit(k * rs);
    check_offset();
    done += k;
  }
  num_surfels_ += n;
}

void WriterCore::end_resolution() {
  if (!in_res_) fail("end_resolution called outside a resolution");
  std::uint64_t bytes = num_surfels_ * plan_->record_size();
  if (bytes > 0xFFFFFFFFu) fail("surfel records exceed 4 GiB");
  if (res_num_) sink_.patch32(*res_num_, static_cast<std::uint32_t>(num_surfels_));
  if (res_data_) {
    sink_.patch32(res_data_, static_cast<std::uint32_t>(bytes));
    sink_.patch32(res_data_ + 4, bytes ? static_cast<std::uint32_t>(data_start_) : 0);
  }
  pad4();
  check_offset();
  sink_.patch32(res_link_, static_cast<std::uint32_t>(sink_.pos()));
  in_res_ = false;
}

void WriterCore::end_set() {
  if (!in_set_ || in_res_) fail("end_set called outside a set or inside a resolution");
  if (!set_dir_written_) {
    ensure_set_dir(false);
  } else {
    std::uint32_t after = static_cast<std::uint32_t>(sink_.pos() + kEntrySize);
    OutEntry up = inline_entry(kUplink, kOffset, 1, after);
    write_blob(build({up}));
    sink_.patch32(set_next_, after);
    sink_.patch32(set_children_, num_res_ + 1);
    if (set_num_res_) sink_.patch32(*set_num_res_, num_res_);
  }
  in_set_ = false;
}

void WriterCore::finish() {
  if (finished_ || in_set_) fail("finish called inside a set or twice");
  if (!list_written_) {
    ensure_list(false);
  } else {
    std::uint32_t after = static_cast<std::uint32_t>(sink_.pos() + kEntrySize);
    write_blob(build({inline_entry(kUplink, kOffset, 1, after)}));
    sink_.patch32(list_next_, after);
    sink_.patch32(list_children_, num_sets_ + 1);
    if (list_num_sets_) sink_.patch32(*list_num_sets_, num_sets_);
  }
  std::uint32_t u0 = static_cast<std::uint32_t>(sink_.pos() + kEntrySize);
  write_blob(build({inline_entry(kUplink, kOffset, 1, u0)}));
  sink_.patch32(root_next_, u0);
  write_blob(build({inline_entry(kUplink, kOffset, 1, 0)}));
  finished_ = true;
}

}  // namespace sfl::detail
