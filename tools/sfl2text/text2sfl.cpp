// text2sfl: builds an SFL file from "x y z nx ny nz radius [r g b]" lines, the way
// the models in tests/data/models-sfl were made: title and set identifier = file
// stem, right/up/back vectors and an identity camera and set transform, POSITION,
// NORMAL (cubic-32, as Pointshop3D's default export), RADIUS and DIFFUSE_COLOR
// (RGB when the input has colours, otherwise RGBA white).
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "sfl/sfl.h"
#include "text_output.h"

namespace {

struct Row {
  double v[10];
  std::size_t n = 0;
};

/// Parses the text; every non-empty line (after '#' comments) must hold 7 or 10 finite
/// numbers within the float range.
std::vector<Row> parse(const std::string& text, const std::string& file) {
  std::vector<Row> rows;
  std::size_t line_no = 0, pos = 0, width = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line_no;
    const char* p = text.data() + pos;
    const char* end = text.data() + eol;
    if (const void* hash = std::memchr(p, '#', static_cast<std::size_t>(end - p)))
      end = static_cast<const char*>(hash);
    Row row;
    for (;;) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',')) ++p;
      if (p >= end) break;
      if (row.n == 10)
        throw sfl::Error(file, static_cast<std::uint64_t>(p - text.data()),
                         "line " + std::to_string(line_no) + ": more than 10 numbers");
      if (*p == '+') ++p;
      const auto at = static_cast<std::uint64_t>(p - text.data());
      double& v = row.v[row.n];
      auto [q, ec] = std::from_chars(p, end, v);
      const std::string line = "line " + std::to_string(line_no) + ": ";
      if (ec == std::errc::result_out_of_range ||
          (ec == std::errc() && std::isfinite(v) && std::fabs(v) > std::numeric_limits<float>::max()))
        throw sfl::Error(file, at, line + std::string(p, q) + " is beyond the float range of SFL");
      if (ec != std::errc()) throw sfl::Error(file, at, line + "expected a number");
      if (!std::isfinite(v))
        throw sfl::Error(file, at, line + "expected a finite number, found '" + std::string(p, q) + "'");
      ++row.n;
      p = q;
    }
    if (row.n > 0) {
      if (row.n != 7 && row.n != 10)
        throw sfl::Error(file, pos,
                         "line " + std::to_string(line_no) +
                             ": expected 7 or 10 numbers (x y z nx ny nz radius [r g b]), got " +
                             std::to_string(row.n));
      if (width && row.n != width)
        throw sfl::Error(file, pos,
                         "line " + std::to_string(line_no) + ": expected " + std::to_string(width) +
                             " numbers like the first line, got " + std::to_string(row.n));
      width = row.n;
      if (row.n == 10)
        for (std::size_t c = 7; c < 10; ++c)
          if (!(row.v[c] >= 0 && row.v[c] <= 255))
            throw sfl::Error(file, pos,
                             "line " + std::to_string(line_no) + ": expected a colour value 0..255");
      rows.push_back(row);
    }
    pos = eol + 1;
  }
  return rows;
}

sfl::Scene build(const std::vector<Row>& rows, const std::string& name) {
  bool colors = !rows.empty() && rows.front().n == 10;
  sfl::PropertySet props({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius,
                          sfl::Property::DiffuseColor},
                         sfl::NormalCompression::Cubic32,
                         colors ? sfl::ColorModel::Rgb : sfl::ColorModel::Rgba);
  sfl::Scene scene = sfl::make_scene(props, rows.size());
  scene.header.title = name;
  scene.header.right_vector = sfl::Vec3f{1, 0, 0};
  scene.header.up_vector = sfl::Vec3f{0, 1, 0};
  scene.header.back_vector = sfl::Vec3f{0, 0, 1};
  scene.header.scene_camera_transform = sfl::kIdentity;
  sfl::SurfelSet& set = scene.sets[0];
  set.identifier = name;
  set.transform = sfl::kIdentity;
  sfl::Resolution& r = set.mutable_resolution(0);
  auto pos = r.mutable_positions();
  auto nrm = r.mutable_normals();
  auto rad = r.mutable_radii();
  auto dif = r.mutable_diffuse_colors();
  std::vector<std::uint32_t> codes(rows.size());
  auto f = [](double v) { return static_cast<float>(v); };
  auto byte = [](double v) { return static_cast<std::uint8_t>(v + 0.5); };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double* v = rows[i].v;
    pos[i] = {f(v[0]), f(v[1]), f(v[2])};
    nrm[i] = {f(v[3]), f(v[4]), f(v[5])};
    // Encoded from the parsed doubles, as the original library does.
    codes[i] = sfl::encode_normal(sfl::NormalCompression::Cubic32, v[3], v[4], v[5]);
    rad[i] = f(v[6]);
    dif[i] = colors ? sfl::Rgba8{byte(v[7]), byte(v[8]), byte(v[9]), 255} : sfl::Rgba8{255, 255, 255, 255};
  }
  r.set_normal_codes(sfl::NormalCompression::Cubic32, std::move(codes));
  return scene;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "text2sfl: build an SFL file from lines \"x y z nx ny nz radius [r g b]\" (colours 0-255),\n"
      "as Pointshop3D models: title and set identifier = input file stem, cubic-32 normals.",
      "text2sfl"};
  std::string in, out, name;
  app.add_option("input", in, "IN.txt (x y z nx ny nz radius [r g b] per line)")->required();
  app.add_option("-o,--output", out, "OUT.sfl")->required();
  app.add_option("--name", name, "Title and set identifier (default: the input file stem)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "text2sfl: error: %s\n", e.what());
    return sfl2text::kExitUsage;
  }
  try {
    const std::filesystem::path inputs[] = {in}, outputs[] = {out};
    sfl::check_outputs(inputs, outputs);
    std::string text = sfl::InputFile(in).read_text();
    if (name.empty()) name = std::filesystem::path(in).stem().string();
    sfl::write_file(out, build(parse(text, in), name));
    return sfl2text::kExitOk;
  } catch (const sfl::Error& e) {
    std::fprintf(stderr, "text2sfl: error: %s\n", e.what());
    return sfl2text::exit_code(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "text2sfl: error: %s: %s\n", in.c_str(), e.what());
    return sfl2text::kExitBadInput;
  }
}
