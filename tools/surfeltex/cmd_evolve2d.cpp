// surfeltex evolve2d: evolve a closed 2D curve with the level-set numerics (the 2D mode of
// levelset::Evolution2D) and write the curve and phi at chosen times as CSV and PNG, plus an
// overlay of all curves (as in the method's 2D star figures).
#include "command.h"
#include "finite.h"

#include "levelset/base/atomic_file.h"
#include "levelset/surfels/file_gate.h"
#include "evolve2d/evolution2d.h"
#include "levelset/texturemap/render.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace surfeltex::cli {
namespace {

using evolve2d::Grid2;
using levelset::Vec2;

struct Evolve2dCli {
  std::string curve_file, shape = "star:arms=5", output = ".", prefix = "evolve2d";
  std::string motion = "curvature", accuracy = "high";
  double b = 1.0, speed = 1.0, cfl = 0.5;
  std::optional<double> time;
  std::optional<long> steps;
  int resolution = 128, reinit_every = 5, snapshots = 5;
  std::vector<double> times;
  bool preserve_topology = false, no_png = false;
};

/// "star:arms=5,amplitude=0.3,radius=0.3" or "circle:radius=0.3" -> polygon in [-0.5, 0.5]^2.
std::vector<Vec2> shape_curve(const std::string& spec) {
  const std::string kind = spec.substr(0, spec.find(':'));
  double radius = 0.3, amplitude = 0.35;
  int arms = 5;
  if (spec.find(':') != std::string::npos) {
    std::stringstream rest(spec.substr(spec.find(':') + 1));
    std::string item;
    while (std::getline(rest, item, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw CLI::ValidationError("--shape", "expected key=value, got '" + item + "'");
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      try {
        if (key == "arms") arms = std::stoi(value);
        else if (key == "radius") radius = std::stod(value);
        else if (key == "amplitude") amplitude = std::stod(value);
        else throw CLI::ValidationError("--shape", "unknown key '" + key + "' (arms, radius, amplitude)");
      } catch (const std::logic_error&) {
        throw CLI::ValidationError("--shape", "bad value '" + value + "' for " + key);
      }
    }
  }
  try {
    if (kind == "circle") return evolve2d::circle_curve(Vec2(0.0), radius);
    if (kind == "star") return evolve2d::star_curve(Vec2(0.0), radius, amplitude, arms);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--shape", e.what());
  }
  throw CLI::ValidationError("--shape", "unknown shape '" + kind + "' (star, circle)");
}

/// Text curve: one "x y" point per line ('#' comments), a closed polygon.
std::vector<Vec2> read_curve(const std::string& path) {
  std::istringstream in(levelset::surfels::read_input_file(path));
  std::vector<Vec2> pts;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    Vec2 p;
    if (!(row >> p.x >> p.y) || !std::isfinite(p.x) || !std::isfinite(p.y))
      throw std::runtime_error(path + ": line " + std::to_string(number) + ": expected two numbers 'x y'");
    pts.push_back(p);
  }
  if (pts.size() < 3) throw std::runtime_error(path + ": a closed curve needs at least 3 points");
  return pts;
}

void write_text(const std::filesystem::path& target, const std::string& text) {
  levelset::write_file_atomically(target, text);
}

using Rgb = std::array<float, 3>;

void write_png(const std::filesystem::path& target, int w, int h, const std::vector<float>& pixels) {
  levelset::texturemap::RgbImage image;
  image.width = w;
  image.height = h;
  image.pixels = pixels;
  levelset::texturemap::write_image(image, target.string());
}

/// Pixel size and the world point of pixel (x, y) (y up).
struct Raster {
  int size;
  evolve2d::GridGeometry2 g;
  [[nodiscard]] Vec2 world(int x, int y) const {
    const double extent = g.spacing * (g.dims.x - 1);
    return g.origin + extent * Vec2((x + 0.5) / size, 1.0 - (y + 0.5) / size);
  }
  [[nodiscard]] glm::ivec2 pixel(const Vec2& p) const {
    const double extent = g.spacing * (g.dims.x - 1);
    const Vec2 q = (p - g.origin) / extent;
    return glm::ivec2(int(q.x * size), int((1.0 - q.y) * size));
  }
};

void draw_curve(const Raster& r, const std::vector<std::pair<Vec2, Vec2>>& segments, const Rgb& colour,
                std::vector<float>& pixels) {
  for (const auto& [a, b] : segments) {
    const int n = 2 + int(8.0 * glm::length(b - a) / (r.g.spacing * (r.g.dims.x - 1)) * r.size);
    for (int k = 0; k <= n; ++k) {
      const glm::ivec2 p = r.pixel(a + (b - a) * (double(k) / n));
      if (p.x < 0 || p.y < 0 || p.x >= r.size || p.y >= r.size) continue;
      for (int c = 0; c < 3; ++c) pixels[(std::size_t(p.y) * std::size_t(r.size) + std::size_t(p.x)) * 3 + std::size_t(c)] = colour[std::size_t(c)];
    }
  }
}

/// phi as a diverging colour map (blue inside, red outside) with the zero contour in black.
std::vector<float> phi_image(const Raster& r, const Grid2& phi, double band) {
  std::vector<float> px(std::size_t(r.size) * std::size_t(r.size) * 3);
  for (int y = 0; y < r.size; ++y)
    for (int x = 0; x < r.size; ++x) {
      const double v = std::clamp(phi.value(r.world(x, y)) / band, -1.0, 1.0);
      const float t = float(std::abs(v));
      const Rgb c = v < 0 ? Rgb{1 - t, 1 - 0.6f * t, 1.0f} : Rgb{1.0f, 1 - 0.6f * t, 1 - t};
      for (int k = 0; k < 3; ++k) px[(std::size_t(y) * std::size_t(r.size) + std::size_t(x)) * 3 + std::size_t(k)] = c[std::size_t(k)];
    }
  draw_curve(r, evolve2d::zero_contour(phi), Rgb{0, 0, 0}, px);
  return px;
}

std::string curve_csv(const std::vector<std::pair<Vec2, Vec2>>& segments) {
  std::ostringstream out;
  out.precision(9);
  out << "x0,y0,x1,y1\n";
  for (const auto& [a, b] : segments) out << a.x << ',' << a.y << ',' << b.x << ',' << b.y << '\n';
  return out.str();
}

std::string phi_csv(const Grid2& phi) {
  std::ostringstream out;
  out.precision(9);
  out << "i,j,x,y,phi\n";
  const auto& g = phi.geometry();
  for (int j = 0; j < g.dims.y; ++j)
    for (int i = 0; i < g.dims.x; ++i) {
      const Vec2 p = g.node_to_world(evolve2d::Index2(i, j));
      out << i << ',' << j << ',' << p.x << ',' << p.y << ',' << phi.values()[phi.index(i, j)] << '\n';
    }
  return out.str();
}

int run(const Evolve2dCli& o) {
  const std::vector<Vec2> curve = o.curve_file.empty() ? shape_curve(o.shape) : read_curve(o.curve_file);
  // Domain: the curve's bounding square, with a margin of 15 %.
  Vec2 lo(1e300), hi(-1e300);
  for (const Vec2& p : curve) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double extent = std::max(hi.x - lo.x, hi.y - lo.y) * 1.3;
  if (!(extent > 0.0)) throw std::runtime_error("the curve is degenerate");
  evolve2d::GridGeometry2 g;
  g.dims = evolve2d::Index2(o.resolution);
  g.spacing = extent / (o.resolution - 1);
  g.origin = 0.5 * (lo + hi) - Vec2(0.5 * extent);
  Grid2 phi = evolve2d::grid_from_polygon(g, curve);

  evolve2d::Evolution2DOptions opt;
  opt.accuracy = levelset::numerics::accuracy_from_string(o.accuracy);
  opt.cfl = o.cfl;
  opt.reinit_every = o.reinit_every;
  opt.preserve_topology = o.preserve_topology;
  if (o.motion == "curvature") {
    opt.motion.curvature_coefficient = o.b;
  } else if (o.motion == "normal") {
    opt.motion.normal_speed = o.speed;
  } else if (o.motion == "normal+curvature") {
    opt.motion.normal_speed = o.speed;
    opt.motion.curvature_coefficient = o.b;
  } else { // rotation about the domain centre, one period per time unit
    const Vec2 c = g.origin + Vec2(0.5 * extent);
    opt.motion.velocity = [c](const Vec2& p, double) { return 2 * M_PI * Vec2(-(p.y - c.y), p.x - c.x); };
  }
  evolve2d::Evolution2D evo(phi, opt);

  // Snapshot schedule: explicit --times, or --snapshots evenly spaced over --time / --steps.
  std::vector<double> times = o.times;
  const double dt0 = evo.stable_dt();
  const double total = o.time ? *o.time : (o.steps ? double(*o.steps) * dt0 : 0.0);
  if (times.empty()) {
    if (!(total > 0.0)) throw CLI::ValidationError("--time", "give --time, --steps or --times");
    for (int k = 0; k < o.snapshots; ++k) times.push_back(total * k / std::max(1, o.snapshots - 1));
  }
  std::sort(times.begin(), times.end());

  const std::filesystem::path dir(o.output);
  {
    std::vector<std::filesystem::path> outputs{dir / (o.prefix + "_summary.csv")};
    if (!o.no_png) outputs.push_back(dir / (o.prefix + "_curves.png"));
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::string stem = o.prefix + "_" + std::to_string(k);
      for (const char* suffix : {"_curve.csv", "_phi.csv", ".png"})
        if (!o.no_png || std::string_view(suffix) != ".png") outputs.push_back(dir / (stem + suffix));
    }
    const std::vector<std::filesystem::path> inputs =
        o.curve_file.empty() ? std::vector<std::filesystem::path>{} : std::vector<std::filesystem::path>{o.curve_file};
    levelset::surfels::check_outputs(inputs, outputs);
  }
  std::filesystem::create_directories(dir);
  const Raster raster{std::max(512, o.resolution), g};
  std::vector<float> overlay(std::size_t(raster.size) * std::size_t(raster.size) * 3, 1.0f);
  std::ostringstream summary;
  summary << "index,time,steps,area,segments\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (o.steps && !o.time && o.times.empty() && k + 1 == times.size()) {
      while (evo.steps() < *o.steps) evo.step();
    } else {
      evo.advance_to(times[k]);
    }
    const auto segments = evolve2d::zero_contour(phi);
    const std::string stem = o.prefix + "_" + std::to_string(k);
    write_text(dir / (stem + "_curve.csv"), curve_csv(segments));
    write_text(dir / (stem + "_phi.csv"), phi_csv(phi));
    if (!o.no_png) write_png(dir / (stem + ".png"), raster.size, raster.size, phi_image(raster, phi, opt.half_width * g.spacing));
    const float shade = times.size() > 1 ? 0.75f * float(k) / float(times.size() - 1) : 0.0f;
    draw_curve(raster, segments, Rgb{shade, shade, 0.9f - shade}, overlay);
    summary << k << ',' << evo.time() << ',' << evo.steps() << ',' << evolve2d::enclosed_area(phi) << ','
            << segments.size() << '\n';
  }
  if (!o.no_png) write_png(dir / (o.prefix + "_curves.png"), raster.size, raster.size, overlay);
  write_text(dir / (o.prefix + "_summary.csv"), summary.str());
  std::cout << summary.str();
  return 0;
}

Runner setup(CLI::App& app) {
  auto o = std::make_shared<Evolve2dCli>();
  app.add_option("curve", o->curve_file, "closed curve as text, one 'x y' point per line (else --shape)")
      ->check(CLI::ExistingFile);
  app.add_option("--shape", o->shape, "analytic curve: star:arms=5[,radius=0.3,amplitude=0.35] or circle[:radius=R]")
      ->check([](const std::string& s) {
        try {
          (void)shape_curve(s);
        } catch (const CLI::ValidationError& e) {
          return std::string(e.what());
        }
        return std::string();
      });
  app.add_option("-o,--output", o->output, "output folder (created)");
  app.add_option("--prefix", o->prefix, "file name prefix");
  app.add_option("--motion", o->motion, "curvature | normal | normal+curvature | rotation")
      ->check(CLI::IsMember({"curvature", "normal", "normal+curvature", "rotation"}));
  app.add_option("--b", o->b, "curvature coefficient b (speed -b kappa)")->check(CLI::NonNegativeNumber & finite_number());
  app.add_option("--speed", o->speed, "normal speed a")->check(finite_number());
  auto* t = app.add_option("--time", o->time, "total time")->check(CLI::PositiveNumber & finite_number());
  auto* s = app.add_option("--steps", o->steps, "total steps")->check(CLI::PositiveNumber);
  t->excludes(s);
  app.add_option("--times", o->times, "snapshot times (instead of --snapshots)")->delimiter(',');
  app.add_option("--snapshots", o->snapshots, "snapshots evenly spaced over --time / --steps")
      ->check(CLI::Range(1, 1000));
  app.add_option("--accuracy", o->accuracy, "low | medium | high | very-high")
      ->check(CLI::IsMember({"low", "medium", "high", "very-high"}));
  app.add_option("--resolution", o->resolution, "grid nodes per side")->check(CLI::Range(16, 4096));
  app.add_option("--cfl", o->cfl, "CFL number")->check(CLI::Range(0.01, 1.0) & finite_number());
  app.add_option("--reinit-every", o->reinit_every, "reinitialise every N steps (0: only by distance)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--preserve-topology", o->preserve_topology, "refuse sign changes that split or merge the curve");
  app.add_flag("--no-png", o->no_png, "write CSV only");
  return [o] { return run(*o); };
}

} // namespace

SURFELTEX_COMMAND(evolve2d, "evolve a closed 2D curve (level set) and write curves and phi as CSV/PNG", setup);

} // namespace surfeltex::cli
