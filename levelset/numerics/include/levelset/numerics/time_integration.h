#pragma once
/// @file time_integration.h
/// @brief Total-variation-diminishing Runge–Kutta schemes (Shu & Osher; O-F section 3.5)
/// written as Euler substeps and convex combinations.
///
/// Each stage s computes  phi^(s+1) = alpha_s * phi^n + beta_s * (phi^(s) + dt * L(phi^(s))),
/// with phi^(0) = phi^n. The last stage's output is phi^(n+1).
///   Euler:   (0, 1)
///   TVD-RK2: (0, 1), (1/2, 1/2)                 -- Heun
///   TVD-RK3: (0, 1), (3/4, 1/4), (1/3, 2/3)

#include <stdexcept>
#include "levelset/base/error.h"
#include <string>
#include <string_view>

namespace levelset::numerics {

enum class TimeScheme { Euler, TvdRk2, TvdRk3 };

[[nodiscard]] inline const char* to_string(TimeScheme s) {
  switch (s) {
  case TimeScheme::Euler: return "euler";
  case TimeScheme::TvdRk2: return "tvd-rk2";
  case TimeScheme::TvdRk3: return "tvd-rk3";
  }
  return "?";
}
[[nodiscard]] inline TimeScheme time_scheme_from_string(std::string_view s) {
  if (s == "euler") return TimeScheme::Euler;
  if (s == "tvd-rk2") return TimeScheme::TvdRk2;
  if (s == "tvd-rk3") return TimeScheme::TvdRk3;
  throw usage_error("unknown time scheme '" + std::string(s) + "' (euler, tvd-rk2, tvd-rk3)");
}

/// Number of stages (= evaluations of L) of a scheme.
[[nodiscard]] constexpr int stage_count(TimeScheme s) {
  return s == TimeScheme::Euler ? 1 : (s == TimeScheme::TvdRk2 ? 2 : 3);
}

/// Convex-combination weights of one stage.
struct RkStage {
  double alpha; ///< weight of phi^n
  double beta;  ///< weight of the Euler substep from the stage input
  double time_offset; ///< time of the stage input, as a fraction of dt after t^n
};

[[nodiscard]] constexpr RkStage rk_stage(TimeScheme s, int stage) {
  if (s == TimeScheme::TvdRk2) return stage == 0 ? RkStage{0.0, 1.0, 0.0} : RkStage{0.5, 0.5, 1.0};
  if (s == TimeScheme::TvdRk3) {
    if (stage == 0) return {0.0, 1.0, 0.0};
    if (stage == 1) return {0.75, 0.25, 1.0};
    return {1.0 / 3.0, 2.0 / 3.0, 0.5};
  }
  return {0.0, 1.0, 0.0};
}

} // namespace levelset::numerics
