#pragma once
/// @file surfel_tracker.h
/// @brief Moves every surfel with the evolving interface (a StepObserver).
///
/// Each surfel keeps the method's interface-point record: original position, current
/// position, grid cell and current normal. Per time step the tracker integrates
/// dx/dt = v(x) (the field's interpolated velocity) with the same TVD-RK scheme as phi
/// (on_stage), then projects each point back onto phi = 0 along grad phi with a few
/// Newton steps x -= phi grad phi / |grad phi|^2 (on_step_end). No surfel is ever dropped;
/// points that cannot be projected stay where the velocity put them and are counted.
/// All per-surfel work runs through levelset::parallel_for.

#include "levelset/numerics/field_sampler.h"
#include "levelset/numerics/step_observer.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace levelset::numerics {

/// The interface-point record of one surfel.
struct TrackedSurfel {
  Vec3 original{0.0}; ///< input position (never changes)
  Vec3 position{0.0}; ///< current position on (or near) phi = 0
  Index3 cell{0};     ///< grid cell holding `position`: floor(world_to_index(position))
  Vec3 normal{0.0};   ///< grad phi / |grad phi| at `position` (outward, unit)
};

struct SurfelTrackerOptions {
  /// Newton iterations of the projection onto phi = 0 after every step.
  int projection_iterations = 5;
  /// Stop projecting once |phi| < projection_tolerance x h.
  double projection_tolerance = 1e-3;
  /// Largest single Newton move, in voxels (guards against tiny gradients).
  double max_projection_move = 2.0;
  /// After each projection, surfels closer than min_separation x h are pushed apart
  /// within the tangent plane (along their difference, so their order is kept) to that
  /// distance and re-projected; gradient lines converge at rounding tips, where the
  /// projection alone would make surfels coincide. 0 disables.
  double min_separation = 1e-3;
  /// Surfels still more than this many voxels off phi = 0 after the projection are lost:
  /// the surface left them behind faster than they move (a thin part held by the topology
  /// constraint retracts along its axis, while its surfels move across it). Each is put at
  /// the nearest surfel that is not lost and projected from there. 0 disables (so do 0
  /// projection iterations).
  double reseat_distance = 0.5;
  /// parallel_for grain (0 = serial).
  std::int64_t grain = 256;
};

/// Two surfels closer than the coincidence tolerance (indices i < j).
struct CoincidentPair {
  std::size_t first = 0;
  std::size_t second = 0;
  double distance = 0.0;
};

namespace detail {
class CellSortedPoints;
} // namespace detail

class SurfelTracker final : public StepObserver {
public:
  /// @param positions #N initial surfel positions; @param normals #N initial normals
  ///        (may be empty: then the first projection sets them).
  explicit SurfelTracker(std::span<const Vec3> positions, std::span<const Vec3> normals = {},
                         const SurfelTrackerOptions& options = {});
  ~SurfelTracker() override;
  SurfelTracker(SurfelTracker&&) noexcept;
  SurfelTracker& operator=(SurfelTracker&&) noexcept;

  void on_stage(const FieldSampler& field, double dt, int stage, int stages) override;
  void on_step_end(const FieldSampler& field, double time, int step) override;

  /// Projects every surfel onto phi = 0 of `field` and updates cells and normals.
  /// Called by on_step_end; call it once before the first step to snap the input points
  /// onto the discrete zero set. @return number of surfels whose |phi| is still above
  /// the tolerance after the Newton iterations.
  std::size_t project(const FieldSampler& field);

  [[nodiscard]] const std::vector<TrackedSurfel>& surfels() const { return surfels_; }
  [[nodiscard]] std::size_t size() const { return surfels_.size(); }
  /// Replaces the records (e.g. loaded from an evolved state). Sizes must match size().
  void set_surfels(std::vector<TrackedSurfel> surfels);

  [[nodiscard]] std::vector<Vec3> positions() const;
  [[nodiscard]] std::vector<Vec3> normals() const;
  /// Mean curvature of `field` at every tracked position.
  [[nodiscard]] std::vector<double> curvatures(const FieldSampler& field) const;
  /// phi of `field` at every tracked position.
  [[nodiscard]] std::vector<double> residuals(const FieldSampler& field) const;

  /// Pushes apart surfels closer than options.min_separation x h (see there) and
  /// re-projects them. Called by on_step_end after project(). @return pairs separated.
  std::size_t separate(const FieldSampler& field);

  /// Surfels whose last projection did not converge.
  [[nodiscard]] std::size_t unconverged_last() const { return unconverged_last_; }
  /// Close pairs pushed apart, summed over all steps.
  [[nodiscard]] std::size_t separated_total() const { return separated_total_; }
  /// Lost surfels put back on the surface (see SurfelTrackerOptions::reseat_distance),
  /// summed over all projections.
  [[nodiscard]] std::size_t reseated_total() const { return reseated_total_; }
  /// Number of completed steps seen by on_step_end.
  [[nodiscard]] int steps() const { return steps_; }
  /// The surfel indices sorted by grid cell, block by block, as of the last separation
  /// (empty before it, or with min_separation = 0). Loops over the surfels in this order
  /// read the grid's nodes one block after the other; the tracker's own loops use it.
  [[nodiscard]] std::span<const std::uint32_t> spatial_order() const;

private:
  std::vector<TrackedSurfel> surfels_;
  std::vector<Vec3> step_start_; ///< x at the start of the step (RK stage 0 input)
  std::vector<Vec3> points_;     ///< the positions, for the pair separation
  /// The pair separation's neighbour structure, kept sorted from step to step.
  std::unique_ptr<detail::CellSortedPoints> close_;
  SurfelTrackerOptions options_;
  std::size_t project_subset(const FieldSampler& field, const std::vector<std::size_t>* subset);
  /// fn(i) for every surfel i < n, in parallel, in spatial_order() when there is one.
  template <typename Fn>
  void for_each_surfel(std::int64_t n, Fn&& fn) const;
  void reseat_lost(const FieldSampler& field);

  std::size_t unconverged_last_ = 0;
  std::size_t separated_total_ = 0;
  std::size_t reseated_total_ = 0;
  int steps_ = 0;
};

/// All pairs of points closer than `tolerance` (KD-tree radius query), sorted by (first, second).
[[nodiscard]] std::vector<CoincidentPair> find_coincident(std::span<const Vec3> points,
                                                          double tolerance);

} // namespace levelset::numerics
