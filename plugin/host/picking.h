#pragma once
/// @file picking.h
/// @brief Surfel picking: which splat a view ray hits first.

#include "camera.h"
#include "surfelscene.h"

#include <cstdint>
#include <vector>

namespace surfeltex {

/// What a view ray hits.
struct PickHit {
  int surfel = -1;     ///< the picked surfel (-1: the ray hits nothing)
  float distance = 0;  ///< distance along the ray to the nearest disc it crosses
};

/// The surfel hit by `ray`. A surfel is hit when the ray crosses its disc (centre, normal,
/// radius) in front of the origin. Among the discs hit within two of their radii of the
/// nearest hit (overlapping splats of the same surface), the one whose centre is closest
/// to the ray wins (the lower index on a tie), so clicking on a surfel's centre picks that
/// surfel. Tests every surfel: the reference for SurfelPicker.
PickHit pickSurfelHit(const SurfelData& data, const Ray& ray);
/// pickSurfelHit(...).surfel
int pickSurfel(const SurfelData& data, const Ray& ray);

/// The same picks as pickSurfelHit, through an index built once per model: the surfels in
/// spatially coherent blocks (Morton order), each with a bounding sphere of its discs, so
/// a ray tests the blocks' spheres and the surfels of the blocks it crosses only.
class SurfelPicker {
public:
  /// Indexes `data`, which must outlive the picker or the next build().
  void build(const SurfelData& data);
  void clear();
  PickHit pick(const Ray& ray) const;

private:
  struct Block {
    QVector3D centre;
    float radius;
    int begin, end; ///< range in m_order
  };
  const SurfelData* m_data = nullptr;
  std::vector<std::uint32_t> m_order;
  std::vector<Block> m_blocks;
};

} // namespace surfeltex
