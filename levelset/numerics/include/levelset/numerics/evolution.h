#pragma once
/// @file evolution.h
/// @brief The evolution driver: advances a narrow-band level set under
///   phi_t + V(x,t).grad(phi) + (a - b kappa) |grad phi| = 0
/// with upwinded hyperbolic terms (Godunov for the normal speed), central-difference
/// curvature, TVD Runge–Kutta in time, periodic reinitialisation, band upkeep and
/// optional topology preservation.
///
/// Example (mean curvature flow with surfel tracking):
/// @code
///   levelset::numerics::EvolutionOptions opt;
///   opt.motion.curvature_coefficient = 1.0;   // speed -kappa
///   opt.accuracy = levelset::numerics::Accuracy::High;  // TVD-RK2 + ENO3
///   opt.preserve_topology = true;
///   levelset::numerics::Evolution evo(phi, opt);        // borrows phi (a levelset::numerics::LevelSet)
///   while (!done) evo.step(&tracker);         // tracker: a levelset::numerics::StepObserver
/// @endcode

#include "levelset/base/error.h"
#include "levelset/numerics/level_set.h"
#include "levelset/numerics/schemes.h"
#include "levelset/numerics/step_observer.h"
#include "levelset/numerics/time_integration.h"

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace levelset::numerics {

/// Accuracy levels, each a (time scheme, spatial scheme) pair for the hyperbolic terms.
enum class Accuracy {
  Low,     ///< forward Euler + first-order upwind
  Medium,  ///< forward Euler + ENO2
  High,    ///< TVD-RK2 + ENO3
  VeryHigh ///< TVD-RK3 + WENO5
};

[[nodiscard]] const char* to_string(Accuracy a);            ///< "low", "medium", "high", "very-high"
[[nodiscard]] Accuracy accuracy_from_string(std::string_view s); ///< also accepts "very_high"; throws
[[nodiscard]] const char* display_name(Accuracy a);         ///< e.g. "High (TVD-RK2 + ENO3)"
[[nodiscard]] TimeScheme time_scheme(Accuracy a);
[[nodiscard]] SpatialScheme spatial_scheme(Accuracy a);

/// Which curvature moves a band node under the curvature term -b kappa.
/// Smallest band half-width (voxels) CurvatureSpeed::Extension supports: the curvature nodes'
/// fourth-order stencils reach 1.75 h + 2 h from the front.
inline constexpr double kExtensionMinHalfWidth = 4.0;

enum class CurvatureSpeed {
  /// Extension where it applies and is safe (curvature the only motion term, band
  /// half-width >= 5, no topology preservation), else Node (the default).
  /// Evolution::options() reports the one chosen.
  Auto,
  /// The mean curvature of the node's own level set, by central differences. Near the
  /// band's edge that stencil reads the clamp, and the error it makes there reaches the
  /// front over time: the observed order with a 3-voxel band is 1.3 (docs/numerics.md).
  Node,
  /// The mean curvature of the front at the node's closest point (velocity extension,
  /// Adalsteinsson & Sethian 1999): the speed is constant along the normals, so a distance
  /// function stays one and the band's edge never enters a curvature stencil. Nodes where
  /// phi is not a distance (| |grad phi| - 1 | >= 0.3) keep their own curvature. The front
  /// curvature is fourth-order: second order on the shrinking sphere (docs/numerics.md).
  /// Needs a band half-width >= 4 and curvature as the only motion term (no convection,
  /// normal speed or volume preservation).
  Extension,
};

[[nodiscard]] const char* to_string(CurvatureSpeed s);                ///< "auto", "node", "extension"
[[nodiscard]] CurvatureSpeed curvature_speed_from_string(std::string_view s); ///< throws

/// Settings of an Evolution.
struct EvolutionOptions {
  Motion motion;                   ///< convection, normal speed a, curvature coefficient b
  Accuracy accuracy = Accuracy::High;
  double cfl = 0.5;                ///< alpha in the time-step rule (see stable_dt())
  /// Reinitialise every N steps; 0 (the default) = only on demand (reinit_distance,
  /// reinit_when_thin). Each reinitialisation costs the front a little, so a fixed period
  /// drifts more than on demand (docs/numerics.md).
  int reinit_every = 0;
  /// Also reinitialise once the interface may have moved this many voxels since the last
  /// reinitialisation (bound: elapsed time x max hyperbolic speed); 0 = off. Keeps the band
  /// valid under fast hyperbolic motion, where a CFL-0.5 step moves the front half a voxel.
  double reinit_distance = 1.0;
  /// Also reinitialise when the band has become too thin for the stencils: some node within
  /// half a voxel of the front has a far-field (clamped) node two nodes away along an axis
  /// (the front moved towards the band's edge, or the level sets bunched up). Detected in
  /// the update kernel itself, so it costs no extra pass; independent of the thread count.
  /// With reinit_every = 0 the level set is reinitialised only when needed.
  bool reinit_when_thin = true;
  /// Also reinitialise a block once its level sets have drifted from a distance function next
  /// to the front: | |grad phi|^2 - 1 | above this at a node of phi^n with |phi| < h whose 6
  /// neighbours lie in the band (first-order Godunov gradient, 1 across the kinks of a
  /// distance function; measured by the update kernel, so it costs no extra pass). 0 = off.
  double reinit_gradient_tolerance = 0.0;
  /// A block the drift trigger would reinitialise waits until this many steps have passed
  /// since its last reinitialisation: where phi cannot be a distance (a thin part the flow
  /// is collapsing), a call every step would hold the collapse back.
  int reinit_gradient_interval = 5;
  /// On-demand reinitialisations (distance, thin band, gradient) cover only the blocks that
  /// asked for one and their 26 neighbours; false = the whole band. The distance is then
  /// counted per block, from the curvature next to the front in that block and its
  /// neighbours. Periodic ones (reinit_every) always cover the whole band.
  bool reinit_local = true;
  int reinit_iterations = 0;       ///< pseudo-time iterations per reinitialisation; 0 = auto (2 x band)
  CurvatureSpeed curvature_speed = CurvatureSpeed::Auto;
  bool preserve_topology = false;  ///< Han–Xu–Prince simple-point constraint on sign changes
  int threads = 0;                 ///< > 0: set_thread_count(threads) on construction; 0: keep
  double max_dt = std::numeric_limits<double>::infinity(); ///< upper bound on a step's dt
  Interrupter* interrupter = nullptr; ///< checked once per step (throws Cancelled)
};

/// Counters of an Evolution.
struct EvolutionStats {
  std::int64_t steps = 0;
  double time = 0.0;
  double last_dt = 0.0;
  std::int64_t active_voxels = 0;      ///< nodes with |phi| < band after the last step
  std::int64_t blocks = 0;             ///< allocated 8^3 blocks after the last step
  std::int64_t reinitializations = 0;  ///< reinitialisations run (every N steps or by distance)
  std::int64_t topology_rejections = 0; ///< sign changes refused as non-simple (total)
  std::int64_t band_changes = 0;        ///< blocks added + removed (total)
  std::int64_t thin_band_reinitializations = 0; ///< of which triggered by reinit_when_thin
  std::int64_t reinitialized_blocks = 0; ///< blocks covered by the reinitialisations (total)
};

/// Thrown by EvolutionT::step() when the front has come so close to the grid's boundary
/// (within the stencils' reach, kHalo = 3 nodes) that its update reads the far field beyond
/// the grid where phi is still a distance: the flow would go on with a wrong front. The grid must hold the
/// motion's reach (GridBoundsOptions::reach; the surfel pipeline sizes it from the stop time).
/// A BadInput error: the input's motion does not fit the grid it was given.
class FrontAtBoundary final : public Error {
public:
  explicit FrontAtBoundary(std::string message) : Error(ErrorKind::BadInput, std::move(message)) {}
};

/// What the update kernel saw in one block's input (for the reinitialisation triggers).
struct SubstepReport {
  double front_curvature = 0.0; ///< max |kappa| over nodes with |phi| < h
  bool thin = false;            ///< a node with |phi| < h/2 has a clamped node 2 nodes away along an axis
  bool sign_changed = false;    ///< a node's sign differs from phi^n's (filled with the band statistics)
  /// max | |grad phi|^2 - 1 | (Godunov gradient) over the nodes with |phi| < h whose 6
  /// neighbours lie in the band
  double gradient_error = 0.0;
};

/// Time stepping of a LevelSetT<Real>; the level set is borrowed and must outlive this.
template <typename Real>
class EvolutionT {
public:
  EvolutionT(LevelSetT<Real>& level_set, EvolutionOptions options);

  /// One time step of size stable_dt() (capped by max_dt). Calls observer->on_stage for each
  /// RK stage with a sampler of that stage's input (before phi is advanced) and
  /// observer->on_step_end after reinitialisation / band upkeep. Returns dt.
  /// @throw FrontAtBoundary if the front lies within kHalo nodes of the grid's boundary after
  ///        the step.
  double step(StepObserver* observer = nullptr);
  /// Steps until time() == t (the last step is shortened). Returns the number of steps.
  std::int64_t advance_to(double t, StepObserver* observer = nullptr);

  /// Largest stable dt for the current phi (sum rule):
  ///   dt = cfl / ( max(|Vx|+|Vy|+|Vz|)/h + |a_eff|/h + 2 d b / h^2 ),  d = 3.
  [[nodiscard]] double stable_dt() const;

  [[nodiscard]] double time() const { return stats_.time; }
  [[nodiscard]] std::int64_t steps() const { return stats_.steps; }
  [[nodiscard]] double last_dt() const { return stats_.last_dt; }
  [[nodiscard]] std::int64_t active_voxel_count() const { return stats_.active_voxels; }
  [[nodiscard]] const EvolutionStats& stats() const { return stats_; }
  [[nodiscard]] const EvolutionOptions& options() const { return options_; }
  /// Grid coordinates of the nodes whose sign change topology preservation refused in the
  /// last step (empty without preserve_topology), in the fixed visiting order.
  [[nodiscard]] const std::vector<Index3>& refused_nodes() const { return refused_; }
  /// The level set; write access marks the cached node fields stale.
  [[nodiscard]] LevelSetT<Real>& level_set() {
    fields_valid_ = false;
    return *ls_;
  }
  [[nodiscard]] const LevelSetT<Real>& level_set() const { return *ls_; }
  /// Sampler of the current time level, with this evolution's motion (for velocity()). It
  /// interpolates node gradients and curvatures computed once per time level (NodeFields,
  /// shared with the observer's end-of-step sampler); valid until the next step.
  [[nodiscard]] LevelSetSampler<Real> sampler() const;

private:
  double take_step(double dt, StepObserver* observer);
  /// The on-demand reinitialisation after a step: which blocks ask for one, and running it.
  /// @return whether one ran.
  bool reinitialize_on_demand(double dt, bool periodic);
  /// Throws FrontAtBoundary if a node next to the front (|phi| < h) lies within kHalo nodes
  /// of the grid's boundary.
  void check_band_inside() const;
  void update_mean_curvature();

  LevelSetT<Real>* ls_;
  EvolutionOptions options_;
  EvolutionStats stats_;
  std::vector<Real> stage_a_, stage_b_, next_; ///< RK stage outputs; next_ = phi^n after a step
  std::vector<Real> front_curvature_; ///< scratch of CurvatureSpeed::Extension
  mutable NodeFieldsT<Real> fields_; ///< node gradients / curvatures of one time level
  mutable bool fields_valid_ = false; ///< fields_ match the current values
  double moved_since_reinit_ = 0.0; ///< voxels the front may have moved since the last reinitialisation
  /// Per block position (coarse table index), for local reinitialisations: the voxels its
  /// front may have moved and the steps since its last reinitialisation.
  struct BlockClock {
    float moved = 0.0f;
    std::int32_t steps = 0;
  };
  std::vector<BlockClock> block_clock_;
  std::vector<std::int64_t> reinit_blocks_; ///< scratch: the slots of a local reinitialisation
  std::vector<SubstepReport> reports_, stage_reports_; ///< per block, from the update kernel
  std::vector<BlockBandStats> band_stats_;             ///< per block, of the last stage's output
  std::vector<std::int64_t> changed_blocks_;           ///< blocks with a sign change in the last step
  std::vector<Index3> refused_;        ///< nodes refused by the topology constraint in the last step
  mutable double hyperbolic_speed_ = 0.0; ///< max |V|_1 + |a_eff| from the last stable_dt()
};

using Evolution = EvolutionT<float>;
using EvolutionD = EvolutionT<double>;

extern template class EvolutionT<float>;
extern template class EvolutionT<double>;

/// Computes one Euler substep out = alpha * phi0 + beta * (in + dt * L(in)) over every block,
/// clamped to the band, where L is the right-hand side of the motion at time t.
/// Exposed for tests and for drivers that compose their own schemes.
template <typename Real>
void euler_substep(const SparseGrid<Real>& grid, const Motion& motion, SpatialScheme scheme, double t, double dt,
                   const Real* in, const Real* phi0, double alpha, double beta, Real* out);
/// The same, also filling report[b] for every block b (report has block_count() entries).
/// last_stage: snap values within 1e-2 h of the band edge to it (the overload above does);
/// false for the intermediate stages of a Runge–Kutta step. With `band` (block_count()
/// entries) every block's block_band_stats() of `out` is stored there and
/// report[b].sign_changed says whether a node of out has another sign than in phi0 (phi0 is
/// phi^n in the last stage; alpha == 0 reads `in` instead).
template <typename Real>
void euler_substep(const SparseGrid<Real>& grid, const Motion& motion, SpatialScheme scheme, double t, double dt,
                   const Real* in, const Real* phi0, double alpha, double beta, Real* out, SubstepReport* report,
                   bool last_stage, BlockBandStats* band = nullptr);

} // namespace levelset::numerics
