#pragma once
/// @file picking.h
/// @brief Surfel picking: which splat a view ray hits first.

#include "camera.h"
#include "surfelscene.h"

namespace surfeltex {

/// Index of the surfel hit by `ray`, or -1. A surfel is hit when the ray crosses its disc
/// (centre, normal, radius) in front of the origin. Among the discs hit within one radius
/// of the nearest hit (overlapping splats of the same surface), the one whose centre is
/// closest to the ray wins, so clicking on a surfel's centre picks that surfel.
int pickSurfel(const SurfelData& data, const Ray& ray);

} // namespace surfeltex
