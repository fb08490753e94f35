#include "levelset/texturemap/stats_json.h"

#include <nlohmann/json.hpp>

#include <string>

namespace levelset::texturemap {
namespace {

nlohmann::json vec_json(const Vec3& v) { return {v.x, v.y, v.z}; }

nlohmann::json grid_json(const numerics::GridGeometry& g) {
  return {{"dims", {g.dims.x, g.dims.y, g.dims.z}}, {"spacing", g.spacing}, {"origin", vec_json(g.origin)}};
}

nlohmann::json harmonic_json(const spheremap::HarmonicStats& h) {
  return {{"grid", grid_json(h.grid)},
          {"unknowns", h.unknowns},
          {"iterations", h.iterations},
          {"relative_residual", h.relative_residual},
          {"stalled", h.stalled},
          {"seconds_sdf", h.seconds_sdf},
          {"seconds_solve", h.seconds_solve},
          {"seconds_trace", h.seconds_trace}};
}

nlohmann::json tutte_json(const spheremap::TutteStats& t) {
  return {{"pole", t.pole},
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

nlohmann::json hierarchical_json(const spheremap::HierarchicalStats& h) {
  return {{"edges", h.graph_edges},   {"collapses", h.collapses}, {"relaxed_collapses", h.relaxed_collapses},
          {"sweeps", h.sweeps},       {"moves", h.moves},         {"energy", h.energy},
          {"seconds_graph", h.seconds_graph}, {"seconds_simplify", h.seconds_simplify},
          {"seconds_refine", h.seconds_refine}};
}

} // namespace

nlohmann::json to_json(const TextureDistortion& d) {
  return {{"triangles", d.triangles},          {"inverted", d.inverted},
          {"angle_distortion_deg_mean", d.angle_mean}, {"angle_distortion_deg_p95", d.angle_p95},
          {"area_distortion_mean", d.area_mean},       {"area_distortion_p95", d.area_p95}};
}

nlohmann::json to_json(const PatchReport& r) {
  nlohmann::json j;
  j["requested"] = std::string(to_string(r.requested));
  j["used"] = std::string(to_string(r.used));
  if (!r.fallback.empty()) j["fallback"] = r.fallback;
  j["surfels"] = r.surfels;
  j["margin_surfels"] = r.margin;
  j["distortion"]["sphere"] = to_json(r.sphere);
  if (r.surface_built) j["distortion"]["surface"] = to_json(r.surface);
  const PatchContinuity& c = r.continuity;
  j["continuity"] = {{"inside_edges", c.inside_edges}, {"inside_uv_step_mean", c.inside_mean},
                     {"inside_uv_step_max", c.inside_max}, {"border_edges", c.border_edges},
                     {"border_uv_jump_mean", c.border_mean}, {"border_uv_jump_max", c.border_max},
                     {"border_shift_from_sphere_mean", c.shift_mean}, {"border_shift_from_sphere_max", c.shift_max}};
  return j;
}

nlohmann::json to_json(const surfelgraph::SurfaceCheck& c) {
  return {{"closed_genus0", c.closed_genus0()}, {"summary", c.summary()},  {"components", c.components},
          {"stray_surfels", c.stray_surfels},   {"genus", c.handles},      {"holes", c.holes},
          {"boundary_edges", c.boundary_edges}, {"small_handles", c.small_handles}};
}

nlohmann::json to_json(const spheremap::ModelParameterization& r, std::size_t surfels, bool repaired) {
  nlohmann::json p;
  p["surfels"] = surfels;
  p["first_evolution"] = std::string(spheremap::to_string(r.evolution.mode));
  p["projection"] = std::string(spheremap::to_string(r.param.projection));
  p["center"] = vec_json(r.param.frame.center);
  p["pole"] = vec_json(r.param.frame.pole);
  p["zero"] = vec_json(r.param.frame.zero);
  p["surface"] = to_json(r.surface);
  p["seconds_check"] = r.seconds_check;
  p["star_fraction_before"] = r.evolution.star_fraction_before;
  p["star_fraction_after"] = r.evolution.star_fraction_after;
  if (r.evolution.ran) {
    p["steps"] = r.evolution.steps;
    p["steps_run"] = r.evolution.steps_run;
    p["folded_kept"] = r.evolution.folded_kept;
    p["evolution_time"] = r.evolution.time;
    p["grid"] = grid_json(r.evolution.grid);
    p["seconds_sdf"] = r.evolution.seconds_sdf;
    p["seconds_evolve"] = r.evolution.seconds_evolve;
    p["stop_reached"] = r.evolution.stop_reached;
    p["min_curvature"] = r.evolution.min_curvature;
  } else {
    p["steps"] = 0;
  }
  p["seconds_projection"] = r.seconds_projection;
  if (r.harmonic) p["harmonic"] = harmonic_json(*r.harmonic);
  if (r.tutte) p["tutte"] = tutte_json(*r.tutte);
  if (r.hierarchical) p["hierarchical"] = hierarchical_json(*r.hierarchical);
  for (const spheremap::FallbackOutcome& f : r.fallbacks) {
    nlohmann::json& fallback = p[std::string(spheremap::to_string(f.projection)) + "_fallback"];
    fallback = {{"kept", f.kept}};
    if (f.error.empty()) {
      fallback["folded"] = f.folded;
      fallback["coincident"] = f.coincident;
    } else {
      fallback["error"] = f.error; // it mapped nothing: no fold count
    }
  }
  if (repaired) {
    p["repair"] = {{"folded_before", r.repair.folded_before}, {"folded_after", r.repair.folded_after},
                   {"moved", r.repair.moved},                 {"rounds", r.repair.rounds},
                   {"sweeps", r.repair.sweeps},               {"global_sweeps", r.repair.global_sweeps},
                   {"updates", r.repair.updates},             {"budget_spent", r.repair.budget_spent},
                   {"seconds", r.repair.seconds}};
  }
  return p;
}

nlohmann::json to_json(const spheremap::QualityReport& q) {
  nlohmann::json j;
  j["surfels"] = q.surfels;
  j["mapped"] = q.mapped;
  j["folded"] = q.folded;
  j["coincident"] = q.coincident;
  if (q.mesh) {
    j["mesh"] = {{"triangles", q.mesh->triangles},
                 {"degenerate", q.mesh->degenerate},
                 {"collapsed", q.mesh->collapsed},
                 {"unmapped", q.mesh->unmapped},
                 {"flipped", q.mesh->flipped},
                 {"flipped_fraction", q.mesh->flipped_fraction},
                 {"angle_distortion_deg_mean", q.mesh->angle_distortion_mean},
                 {"angle_distortion_deg_p95", q.mesh->angle_distortion_p95},
                 {"area_distortion_mean", q.mesh->area_distortion_mean},
                 {"area_distortion_p95", q.mesh->area_distortion_p95}};
  }
  return j;
}

nlohmann::json to_json(const MapResult& result, const TextureSet& textures) {
  nlohmann::json m;
  m["anchors"] = result.anchors;
  std::size_t anchored = 0;
  for (auto a : result.mapping.anchored) anchored += a;
  m["surfels_in_anchor_triangles"] = anchored;
  m["surfels_per_texture"] = result.mapping.per_texture;
  nlohmann::json files = nlohmann::json::object();
  for (int id = 0; id < kMaxTextures; ++id)
    if (textures.has(id)) files[std::to_string(id)] = textures.path(id);
  m["textures"] = files;
  nlohmann::json patches = nlohmann::json::object();
  for (const PatchReport& r : result.patches) patches[std::to_string(r.texture)] = to_json(r);
  m["patches"] = patches;
  return m;
}

nlohmann::json to_json(const UpsampleResult& result) {
  return {{"inserted", result.inserted.size()},
          {"refined", result.refined},
          {"texels_per_spacing_before", result.texels_before},
          {"texels_per_spacing_after", result.texels_after},
          {"capped", result.capped},
          {"spacing_scale", result.spacing_scale}};
}

nlohmann::json to_json(const numerics::EvolveStats& s) {
  nlohmann::json j;
  j["steps"] = s.steps;
  j["time"] = s.time;
  j["dt_last"] = s.dt_last;
  j["grid"] = grid_json(s.grid);
  j["grid"]["spacing_source"] = s.spacing_source;
  j["active_voxels_mean"] = s.active_voxels_mean;
  j["seconds_sdf"] = s.seconds_sdf;
  j["seconds_evolve"] = s.seconds_evolve;
  j["ns_per_voxel_step"] = s.ns_per_voxel_step;
  j["surfels_in"] = s.surfels_in;
  j["surfels_out"] = s.surfels_out;
  j["peak_rss_mb"] = s.peak_rss_mb;
  j["stop_reached"] = s.stop_reached;
  j["stop_reason"] = s.stop_reason;
  j["negative_surfels"] = s.negative_surfels;
  j["min_curvature"] = s.min_curvature;
  j["star_fraction"] = s.star_fraction;
  j["max_residual_voxels"] = s.max_residual;
  j["unconverged"] = s.unconverged;
  j["coincident_pairs"] = s.coincident_pairs;
  j["separated_pairs"] = s.separated_pairs;
  j["reseated_surfels"] = s.reseated_surfels;
  j["repaired_normals"] = s.repaired_normals;
  j["topology_rejections"] = s.topology_rejections;
  j["reinitializations"] = s.reinitializations;
  return j;
}

} // namespace levelset::texturemap
