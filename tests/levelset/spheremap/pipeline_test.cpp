// parameterize_model's checks before any work: bad models and options refused with the
// surfel named, a model that is not one closed genus-0 surface refused unless allowed.
#include "levelset/spheremap/pipeline.h"

#include "levelset/base/error.h"
#include "support/surface_samples.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using levelset::Error;
using levelset::ErrorKind;
using levelset::Vec3;
using levelset::spheremap::PipelineOptions;
using levelset::spheremap::validate_inputs;
using levelset::surfels::SurfelCloud;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The error validate_inputs throws (kind, message, surfel), or fails the test.
Error validation_error(const SurfelCloud& m, const PipelineOptions& o = {}) {
  try {
    validate_inputs(m, o);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "accepted";
  return levelset::internal_error("accepted");
}

TEST(ValidateInputs, GoodModelPasses) { EXPECT_NO_THROW(validate_inputs(mapping_test::fibonacci_sphere(200), {})); }

TEST(ValidateInputs, NonFiniteModelRefusedWithTheSurfel) {
  for (int field = 0; field < 4; ++field) {
    SurfelCloud m = mapping_test::fibonacci_sphere(200);
    if (field == 0) m.positions[17].y = kNaN;
    if (field == 1) m.normals[17].z = std::numeric_limits<double>::infinity();
    if (field == 2) m.radii[17] = kNaN;
    if (field == 3) m.normals[17] = Vec3(0.0);
    const Error e = validation_error(m);
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << field;
    EXPECT_EQ(e.context().surfel, std::optional<std::size_t>(17)) << field << ": " << e.what();
  }
}

TEST(CheckOrientation, InwardNormalsRefused) {
  SurfelCloud m = mapping_test::fibonacci_sphere(500);
  for (Vec3& n : m.normals) n = -n;
  EXPECT_NO_THROW(validate_inputs(m, {}));
  try {
    levelset::spheremap::check_orientation(m);
    ADD_FAILURE() << "inward normals accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("inward"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(levelset::spheremap::check_orientation(mapping_test::fibonacci_sphere(500)));
}

TEST(ValidateInputs, BadOptionsAreUsageErrors) {
  const SurfelCloud m = mapping_test::fibonacci_sphere(200);
  for (const Vec3& centre : {Vec3(kNaN, 0.0, 0.0), Vec3(1e300, 0.0, 0.0), Vec3(0.0, 0.0, 1.5)}) {
    PipelineOptions o;
    o.sphere.center = centre;
    EXPECT_EQ(validation_error(m, o).kind(), ErrorKind::Usage) << centre.x << " " << centre.z;
  }
  PipelineOptions pole;
  pole.sphere.pole = Vec3(0.0, kNaN, 1.0);
  EXPECT_EQ(validation_error(m, pole).kind(), ErrorKind::Usage);
  PipelineOptions voxel;
  voxel.voxel_size = kNaN;
  EXPECT_EQ(validation_error(m, voxel).kind(), ErrorKind::Usage);
}

TEST(ParameterizeModel, RefusesATorusUnlessAllowed) {
  const SurfelCloud torus = surface_samples::torus();
  try {
    (void)levelset::spheremap::parameterize_model(torus);
    ADD_FAILURE() << "a torus was mapped";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
  }
  PipelineOptions allow;
  allow.allow_open = true;
  allow.fallbacks.clear();
  allow.repair_folds = false;
  allow.first = levelset::spheremap::FirstEvolution::None;
  const SurfelCloud small = surface_samples::torus(30, 16);
  const auto r = levelset::spheremap::parameterize_model(small, allow);
  EXPECT_EQ(r.param.size(), small.size());
  EXPECT_EQ(r.surface.handles, 1u);
}

} // namespace
