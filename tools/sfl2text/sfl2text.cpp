// sfl2text: SFL surfel files as text (positions/normals, columns, summary, canonical dump,
// JSON). Every mode streams the surfels chunk by chunk (bounded memory).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "json_output.h"
#include "sfl/sfl.h"
#include "text_output.h"

namespace {

namespace fs = std::filesystem;
using sfl2text::put_number;
using sfl2text::TextOutput;

constexpr const char* kTool = "sfl2text";
/// Surfels decoded at a time: a few MB of columns, whatever the file's size.
constexpr std::size_t kChunk = 65536;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Selection {
  long set = -1;         // -1: every set
  long resolution = -1;  // -1: the default resolution
};

sfl::ReadOptions print_warnings() {
  return {[](const sfl::Warning& w) { sfl2text::print_warning(kTool, w); }};
}

/// The (set index, resolution index) pairs a selection picks, in file order.
std::vector<std::pair<std::size_t, std::size_t>> select(const sfl::Scene& scene,
                                                        const Selection& sel,
                                                        const std::string& file) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (sel.set >= 0 && static_cast<std::size_t>(sel.set) >= scene.sets.size())
    throw sfl::Error(file, sfl::Error::kNoOffset,
                     "no surfel set " + std::to_string(sel.set) + " (the file has " +
                         std::to_string(scene.sets.size()) + ")");
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    if (sel.set >= 0 && static_cast<std::size_t>(sel.set) != s) continue;
    const sfl::SurfelSet& set = scene.sets[s];
    std::size_t r = sel.resolution >= 0 ? static_cast<std::size_t>(sel.resolution) : set.res0();
    if (r >= set.resolutions().size()) {
      if (sel.resolution < 0 && set.resolutions().empty()) continue;  // nothing to print
      throw sfl::Error(file, sfl::Error::kNoOffset,
                       "surfel set " + std::to_string(s) + " has no resolution " +
                           std::to_string(r) + " (it has " +
                           std::to_string(set.resolutions().size()) + ")");
    }
    out.emplace_back(s, r);
  }
  return out;
}

/// Calls `chunk(resolution, index of its first surfel)` for the surfels of one
/// resolution, decoding only `props`.
template <class Chunk>
void for_each_chunk(sfl::StreamReader& reader, std::size_t s, std::size_t r,
                    std::span<const sfl::Property> props, Chunk&& chunk) {
  sfl::Resolution part;
  const std::size_t n = reader.num_surfels(s, r);
  for (std::size_t first = 0; first < n; first += kChunk) {
    reader.read(s, r, first, kChunk, part, props);
    chunk(part, first);
  }
}

/// One property's values on a line: the column of a chunk, or the property's default
/// (0, alpha 255) when the set does not store it.
class ColumnPrinter {
 public:
  ColumnPrinter(const sfl::Resolution& r, sfl::Property p) : view_(r.view(p)) {
    if (view_.size == 0) {
      std::string text;
      for (std::size_t c = 0; c < view_.components; ++c) {
        if (c) text += ' ';
        text += r.value(p, 0, c) == 255.0 ? "255" : "0";
      }
      default_ = text;
    }
  }
  /// Longest text of one surfel's values.
  std::size_t max_chars() const { return view_.components * (sfl::kMaxG9Chars + 1) + 1; }

  char* put(char* p, std::size_t i, bool first) const {
    if (view_.size == 0) {
      if (!first) *p++ = ' ';
      std::memcpy(p, default_.data(), default_.size());
      return p + default_.size();
    }
    const std::size_t k = view_.components;
    for (std::size_t c = 0; c < k; ++c, first = false) {
      switch (view_.type) {
        case sfl::ScalarType::Float32:
          p = put_number(p, static_cast<const float*>(view_.data)[i * k + c], first);
          break;
        case sfl::ScalarType::UInt8:
          p = put_integer(p, static_cast<const std::uint8_t*>(view_.data)[i * k + c], first);
          break;
        case sfl::ScalarType::UInt16:
          p = put_integer(p, static_cast<const std::uint16_t*>(view_.data)[i * k + c], first);
          break;
        case sfl::ScalarType::UInt32:
          p = put_integer(p, static_cast<const std::uint32_t*>(view_.data)[i * k + c], first);
          break;
      }
    }
    return p;
  }

 private:
  static char* put_integer(char* p, std::uint32_t v, bool first) {
    if (!first) *p++ = ' ';
    return std::to_chars(p, p + 10, v).ptr;
  }
  sfl::ColumnView view_;
  std::string default_;
};

/// Writes one line per surfel of `r` with the values of `props`.
void print_lines(TextOutput& out, const sfl::Resolution& r, std::span<const sfl::Property> props) {
  std::vector<ColumnPrinter> columns;
  std::size_t line = 1;
  for (sfl::Property p : props) {
    columns.emplace_back(r, p);
    line += columns.back().max_chars();
  }
  for (std::size_t i = 0; i < r.size(); ++i) {
    char* p = out.reserve(line);
    for (std::size_t c = 0; c < columns.size(); ++c) p = columns[c].put(p, i, c == 0);
    *p++ = '\n';
    out.commit(p);
  }
}

int positions_normals(const fs::path& in, const fs::path& pos_path, const fs::path& nrm_path) {
  sfl::StreamReader reader(in, print_warnings());
  TextOutput pos(pos_path), nrm(nrm_path);
  const sfl::Property position[] = {sfl::Property::Position};
  const sfl::Property normal[] = {sfl::Property::Normal};
  const sfl::Property both[] = {sfl::Property::Position, sfl::Property::Normal};
  for (const auto& [s, r] : select(reader.structure(), {}, in.string()))
    for_each_chunk(reader, s, r, both, [&](const sfl::Resolution& part, std::size_t) {
      print_lines(pos, part, position);
      print_lines(nrm, part, normal);
    });
  pos.finish();
  nrm.finish();
  return sfl2text::kExitOk;
}

std::vector<sfl::Property> parse_columns(const std::string& list) {
  std::vector<sfl::Property> props;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    std::string name = list.substr(start, end - start);
    auto p = sfl::property_from_name(name);
    if (!p) throw UsageError("unknown property '" + name + "' in --columns");
    props.push_back(*p);
    start = end + 1;
  }
  return props;
}

int columns(const fs::path& in, const std::vector<sfl::Property>& props, const Selection& sel,
            const fs::path& out_path) {
  sfl::StreamReader reader(in, print_warnings());
  TextOutput out(out_path);
  for (const auto& [s, r] : select(reader.structure(), sel, in.string()))
    for_each_chunk(reader, s, r, props,
                   [&](const sfl::Resolution& part, std::size_t) { print_lines(out, part, props); });
  out.finish();
  return sfl2text::kExitOk;
}

std::string fmt_vec(const sfl::Vec3f& v) {
  std::string s;
  sfl::append_g9(s, v.x);
  s += ' ';
  sfl::append_g9(s, v.y);
  s += ' ';
  sfl::append_g9(s, v.z);
  return s;
}

/// The bounds of a resolution's positions, decoding nothing else.
std::optional<std::pair<sfl::Vec3f, sfl::Vec3f>> position_bounds(sfl::StreamReader& reader,
                                                                 std::size_t s, std::size_t r) {
  std::optional<std::pair<sfl::Vec3f, sfl::Vec3f>> bounds;
  const sfl::Property position[] = {sfl::Property::Position};
  for_each_chunk(reader, s, r, position, [&](const sfl::Resolution& part, std::size_t) {
    auto p = part.positions();
    if (p.empty()) return;
    if (!bounds) bounds.emplace(p[0], p[0]);
    sfl::Vec3f lo = bounds->first, hi = bounds->second;
    for (const sfl::Vec3f& v : p) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    bounds.emplace(lo, hi);
  });
  return bounds;
}

int info(const fs::path& in, const fs::path& out_path) {
  sfl::StreamReader reader(in, print_warnings());
  const sfl::Scene& scene = reader.structure();
  const sfl::Header& h = scene.header;
  std::string o = "file: " + in.string() + "\n";
  auto str = [&](const char* k, const std::optional<std::string>& v) {
    if (v) o += std::string(k) + ": " + *v + "\n";
  };
  str("title", h.title);
  str("author", h.author);
  str("application", h.application);
  str("description", h.description);
  if (h.version) o += "version: " + std::to_string(*h.version) + "\n";
  str("date", h.date);
  o += "axes: right " + fmt_vec(h.right()) + ", up " + fmt_vec(h.up()) + ", back " +
       fmt_vec(h.back()) + "\n";
  o += "default units: ";
  sfl::append_g9(o, h.units());
  o += "\n";
  if (h.bounding_box)
    o += "bounding box: " + fmt_vec(h.bounding_box->min) + " .. " + fmt_vec(h.bounding_box->max) + "\n";
  o += "surfel sets: " + std::to_string(scene.sets.size()) + "\n";
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    const sfl::PropertySet& props = set.properties();
    o += "set " + std::to_string(s) + ": \"" + set.identifier_or_default(s) + "\"\n";
    o += "  properties:";
    for (sfl::Property p : sfl::kAllProperties)
      if (props.has(p)) o += " " + std::string(sfl::property_key(p));
    o += "\n";
    if (props.has(sfl::Property::Normal))
      o += "  normal compression: " + std::string(sfl::normal_compression_name(props.normal_compression())) + "\n";
    o += "  colour model: " + std::string(sfl::color_model_name(props.color_model())) + "\n";
    o += "  record size: " + std::to_string(set.write_layout().surfel_size) + " bytes\n";
    if (set.transform) o += "  transform: set\n";
    if (set.bounding_box)
      o += "  bounding box (object): " + fmt_vec(set.bounding_box->min) + " .. " +
           fmt_vec(set.bounding_box->max) + "\n";
    if (!set.markers.empty()) o += "  markers: " + std::to_string(set.markers.size()) + "\n";
    o += "  resolutions: " + std::to_string(set.resolutions().size()) + " (default " +
         std::to_string(set.res0()) + ")\n";
    for (std::size_t r = 0; r < set.resolutions().size(); ++r) {
      o += "    resolution " + std::to_string(r) + ": " +
           std::to_string(reader.num_surfels(s, r)) + " surfels";
      if (auto b = position_bounds(reader, s, r))
        o += ", positions in " + fmt_vec(b->first) + " .. " + fmt_vec(b->second);
      o += "\n";
    }
  }
  TextOutput out(out_path);
  out.write(o);
  out.finish();
  return sfl2text::kExitOk;
}

int dump(const fs::path& in, const fs::path& out_path) {
  TextOutput out(out_path);
  sfl::dump_file(in, [&](std::string_view piece) { out.write(piece); });
  out.finish();
  // Damaged files: the dump shows where, the strict reader's message and the exit code say so.
  sfl::StreamReader check(in, print_warnings());
  return sfl2text::kExitOk;
}

int json(const fs::path& in, const fs::path& out_path) {
  sfl::StreamReader reader(in, print_warnings());
  TextOutput out(out_path);
  sfl2text::write_json(reader, out);
  out.finish();
  return sfl2text::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "sfl2text: print Pointshop3D SFL surfel files as text.\n"
      "  sfl2text IN.sfl POSITIONS.txt NORMALS.txt   x y z / nx ny nz per surfel\n"
      "  sfl2text --info IN.sfl                      readable summary\n"
      "  sfl2text --columns LIST IN.sfl [-o OUT]     chosen properties, one line per surfel\n"
      "  sfl2text --dump IN.sfl                      canonical text dump\n"
      "  sfl2text --json IN.sfl                      everything as JSON",
      "sfl2text"};
  std::vector<std::string> files;
  bool want_info = false, want_dump = false, want_json = false;
  std::string column_list, out = "-";
  Selection sel;
  app.add_flag("--info", want_info, "Print a readable summary");
  app.add_flag("--dump", want_dump, "Print the canonical text dump (tests/data/sfl/README.md)");
  app.add_flag("--json", want_json, "Print everything as JSON");
  app.add_option("--columns", column_list,
                 "Comma-separated property names: position,normal,radius,diffuse_color,texture_uv,flags,...");
  auto* out_option =
      app.add_option("-o,--output", out, "Output file for --info/--columns/--dump/--json (default stdout)");
  app.add_option("--set", sel.set, "Only this surfel set (0-based) for --columns");
  app.add_option("--resolution", sel.resolution, "This resolution instead of the default one (--columns)");
  app.add_option("files", files, "IN.sfl [POSITIONS.txt NORMALS.txt]")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "sfl2text: error: %s\n", e.what());
    return sfl2text::kExitUsage;
  }
  try {
    int modes = want_info + want_dump + want_json + !column_list.empty();
    if (modes > 1) throw UsageError("--info, --dump, --json and --columns exclude each other");
    if (modes == 0) {
      if (files.size() != 3) throw UsageError("expected IN.sfl POSITIONS.txt NORMALS.txt");
      if (out_option->count() > 0)
        throw UsageError("-o is for --info, --columns, --dump and --json; name the two outputs after IN.sfl");
      const fs::path inputs[] = {files[0]}, outputs[] = {files[1], files[2]};
      sfl::check_outputs(inputs, outputs);
      return positions_normals(files[0], files[1], files[2]);
    }
    if (files.size() != 1) throw UsageError("expected exactly one input file");
    const fs::path inputs[] = {files[0]}, outputs[] = {out};
    sfl::check_outputs(inputs, outputs);
    if (want_info) return info(files[0], out);
    if (want_dump) return dump(files[0], out);
    if (want_json) return json(files[0], out);
    return columns(files[0], parse_columns(column_list), sel, out);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sfl2text: error: %s\nRun with --help for more information.\n", e.what());
    return sfl2text::kExitUsage;
  } catch (const sfl::Error& e) {
    std::fprintf(stderr, "sfl2text: error: %s\n", e.what());
    return sfl2text::exit_code(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sfl2text: error: %s: %s\n", files.empty() ? "" : files[0].c_str(), e.what());
    return sfl2text::kExitBadInput;
  }
}
