// Pipeline stages shared by the subcommands (see support_model.h).
#include "support_model.h"

#include "support_batch.h"
#include "support_import.h"

#include <sfl/io.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace surfeltex::cli {
namespace lm = levelset::mapping;

namespace {

nlohmann::json vec_json(const levelset::Vec3& v) { return {v.x, v.y, v.z}; }

bool is_sfl(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".sfl";
}

/// Stage guard: start on construction, end on destruction (also on exceptions).
struct Stage {
  ProgressBar& bar;
  Stage(ProgressBar& b, const std::string& name) : bar(b) { bar.start(name); }
  ~Stage() { bar.end(); }
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;
};

} // namespace

levelset::Vec3 to_vec3(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 3) throw UsageError(what + ": expected 3 numbers x,y,z");
  return {v[0], v[1], v[2]};
}

LoadedModel read_model(const std::string& path, ProgressBar& bar) {
  const Stage stage(bar, "read");
  LoadedModel m;
  if (is_sfl(path)) {
    m.scene = sfl::read_file(path);
    m.surfels = lm::surfels_from_scene(m.scene);
  } else {
    m.surfels = import_surfels(path);
    m.scene = lm::scene_from_surfels(m.surfels, std::filesystem::path(path).stem().string());
  }
  return m;
}

void write_model(const LoadedModel& model, const std::string& path, ProgressBar& bar) {
  const Stage stage(bar, "write");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  sfl::write_file(path, model.scene);
}

void ParameterizeCli::add_to(CLI::App& app) {
  app.add_option("--first-evolution", first,
                 "First evolution: auto (none if already star-shaped, else star), none, curvature "
                 "(until mean curvature >= 0), star (until star-shaped about the centroid)")
      ->check(CLI::IsMember({"auto", "none", "curvature", "star"}))
      ->capture_default_str();
  app.add_option("--projection", projection,
                 "Second evolution to the sphere: radial (from the centre), raycast (along the normal), "
                 "normal (constant-speed normal motion = Gauss map), harmonic (field lines of a harmonic "
                 "field out to a sphere; any genus-0 shape, no first evolution needed), tutte (convex-combination "
                 "embedding of the surfels' neighbour graph; no first evolution either), hierarchical (coarse-to-fine "
                 "embedding of that graph, which does not crowd thin parts)")
      ->check(CLI::IsMember({"radial", "raycast", "normal", "harmonic", "tutte", "hierarchical"}))
      ->capture_default_str();
  app.add_option("--harmonic-resolution", harmonic_resolution,
                 "Harmonic projection: grid cells across the outer sphere's diameter")
      ->check(CLI::Range(8, lm::HarmonicOptions::kMaxResolution))
      ->capture_default_str();
  app.add_option("--pole", pole, "Pole axis (theta = 0) as x,y,z [default 0,0,1]")->delimiter(',')->expected(3);
  app.add_option("--zero", zero, "phi = 0 direction as x,y,z [default 1,0,0]")->delimiter(',')->expected(3);
  app.add_option("--pole-surfel", pole_surfel, "Pole axis through this surfel (index)");
  app.add_option("--zero-surfel", zero_surfel, "phi = 0 direction through this surfel (index)");
  app.add_option("--center", center, "Sphere centre x,y,z [default: centroid]")->delimiter(',')->expected(3);
  app.add_option("--resolution", resolution,
                 "First-evolution grid cells along the longest axis (0: auto, 64 or more for dense models "
                 "up to 128; -1: heuristic from the surfel radii, much slower)")
      ->check(CLI::Range(-1, 4096))
      ->capture_default_str();
  app.add_flag("--no-repair", no_repair, "Skip the fold-over repair on the sphere after the projection");
  app.add_flag("--no-tutte-fallback", no_tutte_fallback,
               "Do not try the Tutte embedding when the chosen projection leaves folded surfels");
  app.add_flag("--no-hierarchical-fallback", no_hierarchical_fallback,
               "Do not try the coarse-to-fine embedding when the projections before it leave folded surfels");
  app.add_flag("--no-harmonic-fallback", no_harmonic_fallback,
               "Do not try the harmonic projection when the chosen one leaves folded surfels");
  app.add_option("--max-steps", max_steps, "Step limit of the first evolution (star: stops there, the repair does the rest)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--mesh", mesh, "Triangle mesh (.off, same vertex order) for flip and distortion figures")
      ->check(CLI::ExistingFile);
}

lm::PipelineOptions ParameterizeCli::options() const {
  lm::PipelineOptions o;
  o.first = lm::first_evolution_from_string(first);
  o.sphere.projection = lm::projection_from_string(projection);
  if (!pole.empty()) o.sphere.pole = to_vec3(pole, "--pole");
  if (!zero.empty()) o.sphere.zero = to_vec3(zero, "--zero");
  if (!center.empty()) o.sphere.center = to_vec3(center, "--center");
  o.sphere.pole_surfel = pole_surfel;
  o.sphere.zero_surfel = zero_surfel;
  o.resolution = resolution;
  o.sphere.harmonic.resolution = harmonic_resolution;
  o.max_steps = max_steps;
  o.repair_folds = !no_repair;
  o.tutte_fallback = !no_tutte_fallback;
  o.hierarchical_fallback = !no_hierarchical_fallback;
  o.harmonic_fallback = !no_harmonic_fallback;
  return o;
}

void MapCli::add_to(CLI::App& app) {
  app.add_option("-t,--texture", textures, "Texture image as ID=IMAGE (ID 0-7), repeatable");
  app.add_option("-a,--anchors", anchors, "Anchor file (JSON, see docs/user-guide.md)")->check(CLI::ExistingFile);
  app.add_option("--layout", layout,
                 "Default coordinates: theta-phi ((u,v) = (theta/pi, phi/2pi)) or phi-theta (equirectangular)")
      ->check(CLI::IsMember({"theta-phi", "phi-theta"}))
      ->capture_default_str();
  app.add_option("--wrap", wrap, "Texture wrap mode: repeat or clamp")
      ->check(CLI::IsMember({"repeat", "clamp"}))
      ->capture_default_str();
  app.add_option("--filter", filter, "Texture filter: mipmap (surfel footprint) or bilinear")
      ->check(CLI::IsMember({"mipmap", "bilinear"}))
      ->capture_default_str();
}

lm::Parameterization run_parameterize(LoadedModel& model, const ParameterizeCli& cli, ProgressBar& bar,
                                      nlohmann::json& stats) {
  lm::PipelineOptions o = cli.options();
  lm::ModelParameterization r;
  {
    const Stage stage(bar, "parameterize");
    r = lm::parameterize_model(model.surfels, o, &bar);
  }
  lm::round_to_stored(r.param); // measured and mapped as every later run reads it back
  lm::store_parameterization(model.scene, r.param);
  nlohmann::json& p = stats["parameterization"];
  p["surfels"] = model.surfels.size();
  p["first_evolution"] = std::string(lm::to_string(r.evolution.mode));
  p["projection"] = std::string(lm::to_string(r.param.projection));
  p["center"] = vec_json(r.param.frame.center);
  p["pole"] = vec_json(r.param.frame.pole);
  p["zero"] = vec_json(r.param.frame.zero);
  p["star_fraction_before"] = r.evolution.star_fraction_before;
  p["star_fraction_after"] = r.evolution.star_fraction_after;
  if (r.evolution.ran) {
    p["steps"] = r.evolution.steps;
    p["steps_run"] = r.evolution.steps_run;
    p["folded_kept"] = r.evolution.folded_kept;
    p["evolution_time"] = r.evolution.time;
    p["grid"] = {{"dims", {r.evolution.grid.dims.x, r.evolution.grid.dims.y, r.evolution.grid.dims.z}},
                 {"spacing", r.evolution.grid.spacing},
                 {"origin", vec_json(r.evolution.grid.origin)}};
    p["seconds_sdf"] = r.evolution.seconds_sdf;
    p["seconds_evolve"] = r.evolution.seconds_evolve;
    p["stop_reached"] = r.evolution.stop_reached;
    p["min_curvature"] = r.evolution.min_curvature;
  } else {
    p["steps"] = 0;
  }
  p["seconds_projection"] = r.seconds_projection;
  if (r.harmonic) {
    const lm::HarmonicStats& h = *r.harmonic;
    p["harmonic"] = {{"grid", {{"dims", {h.grid.dims.x, h.grid.dims.y, h.grid.dims.z}},
                               {"spacing", h.grid.spacing},
                               {"origin", vec_json(h.grid.origin)}}},
                     {"unknowns", h.unknowns},
                     {"iterations", h.iterations},
                     {"relative_residual", h.relative_residual},
                     {"stalled", h.stalled},
                     {"seconds_sdf", h.seconds_sdf},
                     {"seconds_solve", h.seconds_solve},
                     {"seconds_trace", h.seconds_trace}};
  }
  if (r.tutte) {
    const lm::TutteStats& t = *r.tutte;
    p["tutte"] = {{"pole", t.pole},
                  {"unknowns", t.unknowns},
                  {"candidate_edges", t.candidate_edges},
                  {"crossing_edges", t.crossing_edges},
                  {"twisted_edges", t.twisted_edges},
                  {"reordered_rings", t.reordered_rings},
                  {"handle_cuts", t.handle_cuts},
                  {"cut_edges", t.cut_edges},
                  {"chords", t.chords},
                  {"normal_flips", t.normal_flips},
                  {"delaunay_flips", t.delaunay_flips},
                  {"faces", t.faces},
                  {"edges", t.edges},
                  {"unreachable", t.unreachable},
                  {"weights", t.cotangent ? "cotangent" : "mean value"},
                  {"folded_cotangent", t.folded_cotangent},
                  {"folded_mean_value", t.folded_mean_value},
                  {"balance_iterations", t.balance_iterations},
                  {"centroid_offset", t.centroid_offset},
                  {"seconds_graph", t.seconds_graph},
                  {"seconds_solve", t.seconds_solve},
                  {"seconds_balance", t.seconds_balance}};
  }
  if (r.hierarchical) {
    const lm::HierarchicalStats& h = *r.hierarchical;
    p["hierarchical"] = {{"edges", h.graph_edges},
                         {"collapses", h.collapses},
                         {"relaxed_collapses", h.relaxed_collapses},
                         {"sweeps", h.sweeps},
                         {"moves", h.moves},
                         {"energy", h.energy},
                         {"seconds_graph", h.seconds_graph},
                         {"seconds_simplify", h.seconds_simplify},
                         {"seconds_refine", h.seconds_refine}};
  }
  for (const lm::FallbackOutcome& f : r.fallbacks) {
    nlohmann::json& fallback = p[std::string(lm::to_string(f.projection)) + "_fallback"];
    fallback = {{"kept", f.kept}};
    if (f.error.empty()) {
      fallback["folded"] = f.folded;
      fallback["coincident"] = f.coincident;
    } else {
      fallback["error"] = f.error; // it mapped nothing: no fold count
    }
  }
  if (o.repair_folds) {
    p["repair"] = {{"folded_before", r.repair.folded_before}, {"folded_after", r.repair.folded_after},
                   {"moved", r.repair.moved},                 {"rounds", r.repair.rounds},
                   {"sweeps", r.repair.sweeps},               {"global_sweeps", r.repair.global_sweeps},
                   {"seconds", r.repair.seconds},
                   {"time_limit_hit", r.repair.time_limit_hit}};
  }
  return r.param;
}

lm::Parameterization stored_or_new_parameterization(LoadedModel& model, const ParameterizeCli& cli,
                                                    lm::UvLayout layout, bool quiet, ProgressBar& bar,
                                                    nlohmann::json& stats) {
  if (lm::has_parameterization(model.scene)) {
    lm::ParameterizationOptions o = cli.options().sphere;
    o.layout = layout;
    stats["parameterization"]["reused"] = true;
    return lm::load_parameterization(model.scene, model.surfels, o);
  }
  if (!quiet && !bar.drawing()) say(false, "note: the model has no stored parameterization; computing one");
  lm::Parameterization p = run_parameterize(model, cli, bar, stats);
  p.layout = layout;
  stats["parameterization"]["reused"] = false;
  return p;
}

void run_map(LoadedModel& model, const lm::Parameterization& param, const MapCli& cli, ProgressBar& bar,
             nlohmann::json& stats) {
  lm::TextureOptions to;
  to.wrap = lm::texture_wrap_from_string(cli.wrap);
  to.filter = cli.filter == "bilinear" ? lm::TextureFilter::Bilinear : lm::TextureFilter::Mipmap;
  lm::TextureSet textures(to);
  {
    const Stage stage(bar, "load textures");
    for (const std::string& t : cli.textures) {
      const auto [id, image] = lm::parse_texture_argument(t);
      textures.load(id, image);
    }
  }
  std::vector<lm::ResolvedAnchor> anchors;
  if (!cli.anchors.empty()) anchors = lm::resolve_anchors(lm::read_anchors(cli.anchors), model.surfels.positions);
  for (const lm::ResolvedAnchor& a : anchors)
    if (!textures.has(a.texture))
      throw lm::TextureError("anchors use texture " + std::to_string(a.texture) + " but no --texture " +
                             std::to_string(a.texture) + "=IMAGE was given");
  const lm::SurfelMapping mapping = lm::map_coordinates(param, anchors, &model.surfels.positions, &bar);
  std::vector<levelset::mapping::Vec2> footprints;
  if (to.filter == lm::TextureFilter::Mipmap) {
    const Stage stage(bar, "footprints");
    footprints = lm::texture_footprints(model.surfels.positions, model.surfels.radii, mapping);
  }
  const std::vector<glm::dvec3> colours = lm::lookup_colours(mapping, textures, footprints, model.surfels.colours, &bar);
  lm::store_mapping(model.scene, mapping, colours);
  model.surfels.colours = colours;
  nlohmann::json& m = stats["mapping"];
  m["anchors"] = anchors.size();
  std::size_t anchored = 0;
  for (auto a : mapping.anchored) anchored += a;
  m["surfels_in_anchor_triangles"] = anchored;
  m["surfels_per_texture"] = mapping.per_texture;
  nlohmann::json tex = nlohmann::json::object();
  for (int id = 0; id < lm::kMaxTextures; ++id)
    if (textures.has(id)) tex[std::to_string(id)] = textures.path(id);
  m["textures"] = tex;
}

lm::QualityReport run_quality(const LoadedModel& model, const lm::Parameterization& param,
                              const std::string& mesh_path, ProgressBar& bar, nlohmann::json& stats) {
  std::optional<lm::TriangleMesh> mesh;
  if (!mesh_path.empty()) mesh = lm::read_off(mesh_path);
  const lm::QualityReport q = lm::measure_quality(model.surfels.positions, model.surfels.normals, param.directions,
                                                  mesh ? &*mesh : nullptr, {}, &bar);
  nlohmann::json& j = stats["quality"];
  j["surfels"] = q.surfels;
  j["mapped"] = q.mapped;
  j["local_foldovers"] = q.local_foldovers;
  j["coincident"] = q.coincident;
  j["neighbours"] = q.neighbours;
  if (q.mesh) {
    j["mesh"] = {{"triangles", q.mesh->triangles},
                 {"degenerate", q.mesh->degenerate},
                 {"collapsed", q.mesh->collapsed},
                 {"flipped", q.mesh->flipped},
                 {"flipped_fraction", q.mesh->flipped_fraction},
                 {"angle_distortion_deg_mean", q.mesh->angle_distortion_mean},
                 {"angle_distortion_deg_p95", q.mesh->angle_distortion_p95},
                 {"area_distortion_mean", q.mesh->area_distortion_mean},
                 {"area_distortion_p95", q.mesh->area_distortion_p95}};
  }
  return q;
}

std::string quality_summary(const lm::QualityReport& q) {
  std::string s = "mapped " + std::to_string(q.mapped) + "/" + std::to_string(q.surfels) + " surfels, " +
                  std::to_string(q.local_foldovers) + " local fold-overs (k=" + std::to_string(q.neighbours) + ")";
  if (q.coincident > 0) s += ", " + std::to_string(q.coincident) + " surfels on another's direction";
  if (q.mesh) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "; mesh: %zu/%zu triangles flipped (%.4f%%), angle distortion mean %.2f deg p95 %.2f deg, "
                  "area distortion mean %.3f p95 %.3f",
                  q.mesh->flipped, q.mesh->triangles - q.mesh->degenerate, 100.0 * q.mesh->flipped_fraction,
                  q.mesh->angle_distortion_mean, q.mesh->angle_distortion_p95, q.mesh->area_distortion_mean,
                  q.mesh->area_distortion_p95);
    s += buf;
    if (q.mesh->collapsed > 0) s += ", " + std::to_string(q.mesh->collapsed) + " triangles collapsed";
    if (q.mesh->degenerate > 0) s += " (" + std::to_string(q.mesh->degenerate) + " degenerate triangles not measured)";
  }
  return s;
}

void run_render(const LoadedModel& model, const lm::RenderOptions& options, const std::string& path,
                ProgressBar& bar) {
  lm::SplatInput in;
  in.positions = &model.surfels.positions;
  in.normals = &model.surfels.normals;
  in.radii = &model.surfels.radii;
  in.colours = &model.surfels.colours;
  const lm::RgbImage image = lm::render_surfels(in, options, &bar);
  const Stage stage(bar, "write image");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  lm::write_image(image, path);
}

} // namespace surfeltex::cli
