#pragma once
/// @file vec.h
/// @brief The vector type every module shares: world-space points and vectors in double
/// precision (GLM).

#include <glm/vec3.hpp>

namespace levelset {

using Vec3 = glm::dvec3; ///< world-space point or vector

} // namespace levelset
