/// @file sfl.h
/// @brief Umbrella header of libsfl, the Pointshop3D SFL reader/writer.
///
/// @code
///   sfl::Scene scene = sfl::read_file("bunny.sfl");
///   for (const sfl::SurfelSet& set : scene.sets) {
///     const sfl::Resolution& r = set.default_resolution();
///     std::span<const sfl::Vec3f> p = r.positions(), n = r.normals();
///   }
///   scene.sets[0].add_property(sfl::Property::TextureUv);
///   sfl::write_file("out.sfl", scene);
/// @endcode
#pragma once

#include "sfl/dump.h"
#include "sfl/error.h"
#include "sfl/files.h"
#include "sfl/io.h"
#include "sfl/number_text.h"
#include "sfl/properties.h"
#include "sfl/scene.h"
