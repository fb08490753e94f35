#pragma once
/// @file schemes.h
/// @brief Finite-difference kernels: one-sided derivatives (first-order upwind, ENO2,
/// ENO3, WENO5), the Godunov Hamiltonian for normal motion, and central-difference
/// mean curvature. Pure functions of values, independent of any grid
/// (Osher & Fedkiw, "Level Set Methods and Dynamic Implicit Surfaces", ch. 3, 6, 7).
///
/// One-sided derivative kernels take the 7 values v[0..6] = phi(x_{i-3} .. x_{i+3}) along
/// one axis (v[3] is the node itself) and 1/h, and return D^- phi_i and D^+ phi_i.

#include <algorithm>
#include "levelset/base/error.h"
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace levelset::numerics {

/// Spatial discretisation of the hyperbolic terms.
enum class SpatialScheme { Upwind1, Eno2, Eno3, Weno5 };

[[nodiscard]] inline const char* to_string(SpatialScheme s) {
  switch (s) {
  case SpatialScheme::Upwind1: return "upwind1";
  case SpatialScheme::Eno2: return "eno2";
  case SpatialScheme::Eno3: return "eno3";
  case SpatialScheme::Weno5: return "weno5";
  }
  return "?";
}
[[nodiscard]] inline SpatialScheme spatial_scheme_from_string(std::string_view s) {
  if (s == "upwind1") return SpatialScheme::Upwind1;
  if (s == "eno2") return SpatialScheme::Eno2;
  if (s == "eno3") return SpatialScheme::Eno3;
  if (s == "weno5") return SpatialScheme::Weno5;
  throw usage_error("unknown spatial scheme '" + std::string(s) + "' (upwind1, eno2, eno3, weno5)");
}

namespace detail {
template <typename R>
constexpr R smaller_abs(R a, R b) { return std::abs(a) <= std::abs(b) ? a : b; }
} // namespace detail

/// First-order one-sided differences: D^- = (v3 - v2)/h, D^+ = (v4 - v3)/h. O(h).
template <typename R>
inline void upwind1_derivatives(const R* v, R inv_h, R& dm, R& dp) {
  dm = (v[3] - v[2]) * inv_h;
  dp = (v[4] - v[3]) * inv_h;
}

/// Second-order ENO (O-F eq. 3.24 ff.): the first difference plus the smaller of the two
/// adjacent second divided differences. O(h^2) where phi is smooth.
template <typename R>
inline void eno2_derivatives(const R* v, R inv_h, R& dm, R& dp) {
  // undivided second differences centred at i-1, i, i+1
  const R d2m = v[3] - R(2) * v[2] + v[1];
  const R d20 = v[4] - R(2) * v[3] + v[2];
  const R d2p = v[5] - R(2) * v[4] + v[3];
  dm = (v[3] - v[2] + R(0.5) * detail::smaller_abs(d2m, d20)) * inv_h;
  dp = (v[4] - v[3] - R(0.5) * detail::smaller_abs(d20, d2p)) * inv_h;
}

/// Third-order ENO (O-F section 3.3): Newton divided differences, stencil chosen by the
/// smaller second and then third difference. O(h^3) where phi is smooth.
template <typename R>
inline void eno3_derivatives(const R* v, R inv_h, R& dm, R& dp) {
  // With h = 1: D1[j+1/2] = v[j+1]-v[j]; D2[j] = (D1[j+1/2]-D1[j-1/2])/2; D3[j+1/2] = (D2[j+1]-D2[j])/3.
  // Array positions: node i is index 3.
  R d1[6], d2[5], d3[4];
  for (int j = 0; j < 6; ++j) d1[j] = v[j + 1] - v[j];       // d1[j] = D1[j + 1/2]
  for (int j = 0; j < 5; ++j) d2[j] = R(0.5) * (d1[j + 1] - d1[j]); // d2[j] = D2[j + 1]
  for (int j = 0; j < 4; ++j) d3[j] = (d2[j + 1] - d2[j]) / R(3); // d3[j] = D3[j + 3/2]
  auto eno = [&](int k) { // derivative at node 3 from the interval starting at node k
    R q = d1[k];
    int ks;
    R c;
    // D2[k] = d2[k-1], D2[k+1] = d2[k]
    if (std::abs(d2[k - 1]) <= std::abs(d2[k])) {
      c = d2[k - 1];
      ks = k - 1;
    } else {
      c = d2[k];
      ks = k;
    }
    q += c * R(2 * (3 - k) - 1);
    // D3[ks+1/2] = d3[ks-1], D3[ks+3/2] = d3[ks]
    const R cs = detail::smaller_abs(d3[ks - 1], d3[ks]);
    const int m = 3 - ks;
    q += cs * R(3 * m * m - 6 * m + 2);
    return q * inv_h;
  };
  dm = eno(2);
  dp = eno(3);
}

/// WENO5 combination of the five one-sided differences a1..a5 (O-F eq. 3.28-3.39,
/// Jiang & Peng 2000). O(h^5) where phi is smooth, ENO3-like near kinks.
template <typename R>
inline R weno5(R a1, R a2, R a3, R a4, R a5, R eps) {
  const R p1 = a1 / R(3) - R(7) / R(6) * a2 + R(11) / R(6) * a3;
  const R p2 = -a2 / R(6) + R(5) / R(6) * a3 + a4 / R(3);
  const R p3 = a3 / R(3) + R(5) / R(6) * a4 - a5 / R(6);
  const R s1 = R(13) / R(12) * (a1 - R(2) * a2 + a3) * (a1 - R(2) * a2 + a3) +
               R(0.25) * (a1 - R(4) * a2 + R(3) * a3) * (a1 - R(4) * a2 + R(3) * a3);
  const R s2 = R(13) / R(12) * (a2 - R(2) * a3 + a4) * (a2 - R(2) * a3 + a4) + R(0.25) * (a2 - a4) * (a2 - a4);
  const R s3 = R(13) / R(12) * (a3 - R(2) * a4 + a5) * (a3 - R(2) * a4 + a5) +
               R(0.25) * (R(3) * a3 - R(4) * a4 + a5) * (R(3) * a3 - R(4) * a4 + a5);
  const R w1 = R(0.1) / ((s1 + eps) * (s1 + eps));
  const R w2 = R(0.6) / ((s2 + eps) * (s2 + eps));
  const R w3 = R(0.3) / ((s3 + eps) * (s3 + eps));
  return (w1 * p1 + w2 * p2 + w3 * p3) / (w1 + w2 + w3);
}

/// Fifth-order WENO one-sided derivatives (O-F section 3.4).
template <typename R>
inline void weno5_derivatives(const R* v, R inv_h, R& dm, R& dp) {
  const R d0 = (v[1] - v[0]) * inv_h, d1 = (v[2] - v[1]) * inv_h, d2 = (v[3] - v[2]) * inv_h;
  const R d3 = (v[4] - v[3]) * inv_h, d4 = (v[5] - v[4]) * inv_h, d5 = (v[6] - v[5]) * inv_h;
  // eps as O-F suggest: 1e-6 * max(a_i^2) + tiny
  const R mx = std::max(std::max(std::max(d0 * d0, d1 * d1), std::max(d2 * d2, d3 * d3)), std::max(d4 * d4, d5 * d5));
  const R eps = R(1e-6) * mx + R(1e-12); // floor keeps (s + eps)^2 normal in float
  dm = weno5(d0, d1, d2, d3, d4, eps);
  dp = weno5(d5, d4, d3, d2, d1, eps);
}

/// Dispatch on a compile-time scheme.
template <SpatialScheme S, typename R>
inline void one_sided_derivatives(const R* v, R inv_h, R& dm, R& dp) {
  if constexpr (S == SpatialScheme::Upwind1) upwind1_derivatives(v, inv_h, dm, dp);
  else if constexpr (S == SpatialScheme::Eno2) eno2_derivatives(v, inv_h, dm, dp);
  else if constexpr (S == SpatialScheme::Eno3) eno3_derivatives(v, inv_h, dm, dp);
  else weno5_derivatives(v, inv_h, dm, dp);
}

/// Godunov's scheme for one axis of |grad phi|^2 under phi_t + F |grad phi| = 0
/// (O-F eq. 6.3-6.4): for F > 0 the upwind choice is max(max(D^-,0)^2, min(D^+,0)^2),
/// for F < 0 max(min(D^-,0)^2, max(D^+,0)^2).
template <typename R>
inline R godunov_axis_sqr(bool positive_speed, R dm, R dp) {
  // both sides computed, then selected: loops over nodes vectorise (a comparison made only
  // on one branch could trap, so the compiler would keep the branch)
  const R dm_plus = std::max(dm, R(0)), dm_minus = std::min(dm, R(0));
  const R dp_plus = std::max(dp, R(0)), dp_minus = std::min(dp, R(0));
  const R a = positive_speed ? dm_plus : dm_minus, b = positive_speed ? dp_minus : dp_plus;
  return std::max(a * a, b * b);
}

/// Upwind derivative for convection phi_t + u phi_x = 0: D^- if u > 0, else D^+.
template <typename R>
inline R upwind_select(R u, R dm, R dp) { return u > R(0) ? dm : dp; }

/// Mean curvature from central differences (O-F eq. 1.8), times |grad phi|:
/// kappa |grad phi| = [phi_x^2 (phi_yy + phi_zz) + phi_y^2 (phi_xx + phi_zz) + phi_z^2 (phi_xx + phi_yy)
///                    - 2 (phi_x phi_y phi_xy + phi_x phi_z phi_xz + phi_y phi_z phi_yz)] / |grad phi|^2.
/// Inputs are derivative values; returns kappa |grad phi| (0 where grad phi vanishes).
template <typename R>
inline R curvature_times_gradient(R px, R py, R pz, R pxx, R pyy, R pzz, R pxy, R pxz, R pyz, R tiny) {
  const R g2 = px * px + py * py + pz * pz;
  const R num = px * px * (pyy + pzz) + py * py * (pxx + pzz) + pz * pz * (pxx + pyy) -
                R(2) * (px * py * pxy + px * pz * pxz + py * pz * pyz);
  return num / (g2 + tiny);
}

/// Mean curvature kappa = div(grad phi / |grad phi|) from the derivative values.
template <typename R>
inline R mean_curvature(R px, R py, R pz, R pxx, R pyy, R pzz, R pxy, R pxz, R pyz, R tiny) {
  const R g = std::sqrt(px * px + py * py + pz * pz);
  return curvature_times_gradient(px, py, pz, pxx, pyy, pzz, pxy, pxz, pyz, tiny) / (g + std::sqrt(tiny));
}

/// Mean curvature from a 3x3x3 neighbourhood (index neighbor_index(dx,dy,dz) = (dz+1)*9+(dy+1)*3+dx+1).
template <typename R>
inline R box_curvature(const R* b, R inv_h) {
  auto at = [b](int dx, int dy, int dz) { return b[(dz + 1) * 9 + (dy + 1) * 3 + (dx + 1)]; };
  const R c = at(0, 0, 0);
  const R i2 = R(0.5) * inv_h, ih2 = inv_h * inv_h, i4 = R(0.25) * ih2;
  const R px = (at(1, 0, 0) - at(-1, 0, 0)) * i2, py = (at(0, 1, 0) - at(0, -1, 0)) * i2,
          pz = (at(0, 0, 1) - at(0, 0, -1)) * i2;
  const R pxx = (at(1, 0, 0) - R(2) * c + at(-1, 0, 0)) * ih2;
  const R pyy = (at(0, 1, 0) - R(2) * c + at(0, -1, 0)) * ih2;
  const R pzz = (at(0, 0, 1) - R(2) * c + at(0, 0, -1)) * ih2;
  const R pxy = (at(1, 1, 0) - at(1, -1, 0) - at(-1, 1, 0) + at(-1, -1, 0)) * i4;
  const R pxz = (at(1, 0, 1) - at(1, 0, -1) - at(-1, 0, 1) + at(-1, 0, -1)) * i4;
  const R pyz = (at(0, 1, 1) - at(0, 1, -1) - at(0, -1, 1) + at(0, -1, -1)) * i4;
  return mean_curvature(px, py, pz, pxx, pyy, pzz, pxy, pxz, pyz, R(1e-20));
}

} // namespace levelset::numerics
