// sfl2text: SFL surfel files as text (positions/normals, columns, summary, canonical dump, JSON).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sfl/sfl.h"
#include "text_output.h"

namespace {

using sfl2text::append_number;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Selection {
  long set = -1;         // -1: every set
  long resolution = -1;  // -1: the default resolution
};

/// The (set index, resolution) pairs a selection picks, in file order.
std::vector<std::pair<std::size_t, const sfl::Resolution*>> select(const sfl::Scene& scene,
                                                                    const Selection& sel,
                                                                    const std::string& file) {
  std::vector<std::pair<std::size_t, const sfl::Resolution*>> out;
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
    out.emplace_back(s, &set.resolutions()[r]);
  }
  return out;
}

void append_vec3(std::string& out, const sfl::Resolution& r, sfl::Property p, std::size_t i) {
  for (std::size_t c = 0; c < 3; ++c) {
    if (c) out += ' ';
    append_number(out, r.value(p, i, c));
  }
  out += '\n';
}

int positions_normals(const std::string& in, const std::string& pos_out, const std::string& nrm_out) {
  sfl::Scene scene = sfl::read_file(in);
  std::string pos, nrm;
  for (const auto& [s, r] : select(scene, {}, in)) {
    (void)s;
    for (std::size_t i = 0; i < r->size(); ++i) {
      append_vec3(pos, *r, sfl::Property::Position, i);
      append_vec3(nrm, *r, sfl::Property::Normal, i);
    }
  }
  sfl2text::write_text(pos_out, pos);
  sfl2text::write_text(nrm_out, nrm);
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

int columns(const std::string& in, const std::vector<sfl::Property>& props, const Selection& sel,
            const std::string& out_path) {
  sfl::Scene scene = sfl::read_file(in);
  std::string out;
  for (const auto& [s, r] : select(scene, sel, in)) {
    (void)s;
    for (std::size_t i = 0; i < r->size(); ++i) {
      bool first = true;
      for (sfl::Property p : props) {
        bool is_float = sfl::property_scalar_type(p) == sfl::ScalarType::Float32;
        for (std::size_t c = 0; c < sfl::property_components(p); ++c) {
          if (!first) out += ' ';
          first = false;
          double v = r->value(p, i, c);
          if (is_float) append_number(out, v);
          else out += std::to_string(static_cast<std::uint64_t>(v));
        }
      }
      out += '\n';
    }
  }
  sfl2text::write_text(out_path, out);
  return sfl2text::kExitOk;
}

std::string fmt_vec(const sfl::Vec3f& v) {
  std::string s;
  append_number(s, v.x);
  s += ' ';
  append_number(s, v.y);
  s += ' ';
  append_number(s, v.z);
  return s;
}

int info(const std::string& in, const std::string& out_path) {
  sfl::Scene scene = sfl::read_file(in);
  const sfl::Header& h = scene.header;
  std::string o = "file: " + in + "\n";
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
  append_number(o, h.units());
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
      const sfl::Resolution& res = set.resolutions()[r];
      o += "    resolution " + std::to_string(r) + ": " + std::to_string(res.size()) + " surfels";
      auto p = res.positions();
      if (!p.empty()) {
        sfl::Vec3f lo = p[0], hi = p[0];
        for (const sfl::Vec3f& v : p) {
          lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
          hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
        }
        o += ", positions in " + fmt_vec(lo) + " .. " + fmt_vec(hi);
      }
      o += "\n";
    }
  }
  sfl2text::write_text(out_path, o);
  return sfl2text::kExitOk;
}

int dump(const std::string& in, const std::string& out_path) {
  std::ifstream f(in, std::ios::binary);
  if (!f) throw sfl::Error(in, sfl::Error::kNoOffset, "cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), {});
  sfl2text::write_text(out_path, sfl::dump_bytes(bytes));
  sfl::read_memory(bytes, in);  // damaged files: the dump shows where, the exit code says so
  return sfl2text::kExitOk;
}

nlohmann::ordered_json vec_json(const sfl::Vec3f& v) { return {v.x, v.y, v.z}; }

nlohmann::ordered_json column_json(const sfl::Resolution& r, sfl::Property p) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  std::size_t k = sfl::property_components(p);
  bool is_float = sfl::property_scalar_type(p) == sfl::ScalarType::Float32;
  for (std::size_t i = 0; i < r.size(); ++i) {
    auto value = [&](std::size_t c) -> nlohmann::ordered_json {
      double v = r.value(p, i, c);
      if (is_float) return static_cast<float>(v);
      return static_cast<std::uint64_t>(v);
    };
    if (k == 1) {
      a.push_back(value(0));
    } else {
      nlohmann::ordered_json e = nlohmann::ordered_json::array();
      for (std::size_t c = 0; c < k; ++c) e.push_back(value(c));
      a.push_back(std::move(e));
    }
  }
  return a;
}

int json(const std::string& in, const std::string& out_path) {
  sfl::Scene scene = sfl::read_file(in);
  const sfl::Header& h = scene.header;
  nlohmann::ordered_json j;
  auto& hj = j["header"];
  auto opt_str = [&](const char* k, const std::optional<std::string>& v) {
    hj[k] = v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  opt_str("title", h.title);
  opt_str("author", h.author);
  opt_str("application", h.application);
  opt_str("description", h.description);
  hj["version"] = h.version ? nlohmann::ordered_json(*h.version) : nlohmann::ordered_json(nullptr);
  opt_str("date", h.date);
  hj["right_vector"] = vec_json(h.right());
  hj["up_vector"] = vec_json(h.up());
  hj["back_vector"] = vec_json(h.back());
  hj["default_units"] = h.units();
  hj["scene_camera_transform"] = h.camera();
  hj["bounding_box"] = h.bounding_box ? nlohmann::ordered_json{vec_json(h.bounding_box->min),
                                                               vec_json(h.bounding_box->max)}
                                      : nlohmann::ordered_json(nullptr);
  j["surfel_sets"] = nlohmann::ordered_json::array();
  for (std::size_t s = 0; s < scene.sets.size(); ++s) {
    const sfl::SurfelSet& set = scene.sets[s];
    const sfl::PropertySet& props = set.properties();
    nlohmann::ordered_json sj;
    sj["identifier"] = set.identifier_or_default(s);
    sj["format_version"] = set.format_version;
    sj["transform"] = set.transform_or_identity();
    sj["bounding_box"] = set.bounding_box ? nlohmann::ordered_json{vec_json(set.bounding_box->min),
                                                                   vec_json(set.bounding_box->max)}
                                          : nlohmann::ordered_json(nullptr);
    sj["property_words"] = props.words();
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (sfl::Property p : sfl::kAllProperties)
      if (props.has(p)) names.push_back(sfl::property_key(p));
    sj["properties"] = names;
    sj["normal_compression"] = props.has(sfl::Property::Normal)
                                   ? nlohmann::ordered_json(sfl::normal_compression_name(props.normal_compression()))
                                   : nlohmann::ordered_json(nullptr);
    sj["color_model"] = sfl::color_model_name(props.color_model());
    sj["surfel_size"] = set.write_layout().surfel_size;
    sj["markers"] = nlohmann::ordered_json::array();
    for (const sfl::Marker& m : set.markers)
      sj["markers"].push_back({{"surfel", m.surfel}, {"u", m.u}, {"v", m.v}});
    sj["feature_relations"] = nlohmann::ordered_json::array();
    for (const sfl::FeatureRelation& f : set.feature_relations)
      sj["feature_relations"].push_back({f.from, f.to});
    sj["res0_index"] = set.res0();
    sj["resolutions"] = nlohmann::ordered_json::array();
    for (const sfl::Resolution& r : set.resolutions()) {
      nlohmann::ordered_json rj;
      rj["num_surfels"] = r.size();
      auto& cols = rj["columns"];
      cols = nlohmann::ordered_json::object();
      for (sfl::Property p : r.columns()) cols[std::string(sfl::property_key(p))] = column_json(r, p);
      sj["resolutions"].push_back(std::move(rj));
    }
    j["surfel_sets"].push_back(std::move(sj));
  }
  sfl2text::write_text(out_path, j.dump(1) + "\n");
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
      return positions_normals(files[0], files[1], files[2]);
    }
    if (files.size() != 1) throw UsageError("expected exactly one input file");
    if (want_info) return info(files[0], out);
    if (want_dump) return dump(files[0], out);
    if (want_json) return json(files[0], out);
    return columns(files[0], parse_columns(column_list), sel, out);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sfl2text: error: %s\nRun with --help for more information.\n", e.what());
    return sfl2text::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sfl2text: error: %s\n", e.what());
    return sfl2text::kExitBadInput;
  }
}
