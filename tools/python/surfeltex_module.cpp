// The Python module `surfeltex` (docs/python.md): read / write SFL and PLY, parameterize,
// map textures, render and measure, with numpy arrays, the CLI's option names and defaults
// (spelt by the library's enum tables) and the library's errors as Python exceptions.
#include "python_interrupter.h"

#include "levelset/base/error.h"
#include "levelset/base/view.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfels/import.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/model.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/surfels/surfel_table.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/render.h"
#include "levelset/texturemap/stats_json.h"

#include <sfl/error.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;
namespace su = levelset::surfels;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;
using levelset::Vec2;
using levelset::Vec3;

namespace surfeltex::python {
namespace {

/// A model: the SFL scene and its surfels (what `surfeltex` reads and writes).
struct Cloud {
  su::LoadedModel model;
};

/// A parameterization with the figures of the run that computed it.
struct Param {
  sm::Parameterization param;
  nlohmann::json stats;
};

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <typename Vec>
py::array_t<double> rows(const std::vector<Vec>& values, py::ssize_t columns) {
  py::array_t<double> out({py::ssize_t(values.size()), columns});
  auto view = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < view.shape(0); ++i)
    for (py::ssize_t k = 0; k < columns; ++k) view(i, k) = values[std::size_t(i)][int(k)];
  return out;
}

template <typename T>
py::array_t<T> column(const std::vector<T>& values) {
  py::array_t<T> out(py::ssize_t(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

std::vector<Vec3> vec3_rows(const DoubleArray& a, const char* what, std::optional<std::size_t> n = std::nullopt) {
  if (a.ndim() != 2 || a.shape(1) != 3) throw levelset::usage_error(std::string(what) + ": expected an (N, 3) array");
  if (n && std::size_t(a.shape(0)) != *n)
    throw levelset::usage_error(std::string(what) + ": " + std::to_string(a.shape(0)) + " rows for " +
                                std::to_string(*n) + " points");
  const auto view = a.unchecked<2>();
  std::vector<Vec3> out(std::size_t(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[std::size_t(i)] = Vec3(view(i, 0), view(i, 1), view(i, 2));
  return out;
}

std::optional<Vec3> optional_vec3(const std::optional<std::vector<double>>& v, const char* what) {
  if (!v) return std::nullopt;
  if (v->size() != 3) throw levelset::usage_error(std::string(what) + ": expected 3 numbers x, y, z");
  return Vec3((*v)[0], (*v)[1], (*v)[2]);
}

py::object json_to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// Cloud(positions, normals=None, radii=None, colours=None): numpy points in, the model an
/// import of them gives (normals estimated and radii completed as `surfeltex import` does),
/// stored as an SFL scene holds it.
Cloud cloud_from_arrays(const DoubleArray& positions, const std::optional<DoubleArray>& normals,
                        const std::optional<DoubleArray>& radii, const std::optional<DoubleArray>& colours) {
  su::SurfelCloud cloud;
  cloud.positions = vec3_rows(positions, "positions");
  const std::size_t n = cloud.size();
  if (n == 0) throw levelset::bad_input("positions: no points");
  cloud.normals = normals ? vec3_rows(*normals, "normals", n) : su::estimate_normals(cloud.positions);
  if (radii) {
    if (radii->ndim() != 1 || std::size_t(radii->shape(0)) != n)
      throw levelset::usage_error("radii: expected an (N,) array of " + std::to_string(n) + " values");
    cloud.radii.assign(radii->data(), radii->data() + n);
  }
  su::complete_radii(cloud);
  if (colours) cloud.colours = vec3_rows(*colours, "colours (RGB in [0, 1])", n);
  Cloud out;
  out.model.scene = su::scene_from_cloud(cloud, "python");
  out.model.cloud = su::cloud_from_scene(out.model.scene);
  return out;
}

sm::PipelineOptions pipeline_options(const py::kwargs& kw) {
  // The names and defaults of `surfeltex parameterize` (options.cpp), with '-' as '_'.
  sm::PipelineOptions o;
  for (const auto& [key, value] : kw) {
    const std::string name = py::str(key);
    if (value.is_none()) continue; // None: the default, as an option not given
    if (name == "first_evolution") o.first = sm::first_evolution_from_string(value.cast<std::string>());
    else if (name == "projection") o.sphere.projection = sm::projection_from_string(value.cast<std::string>());
    else if (name == "pole") o.sphere.pole = *optional_vec3(value.cast<std::vector<double>>(), "pole");
    else if (name == "zero") o.sphere.zero = *optional_vec3(value.cast<std::vector<double>>(), "zero");
    else if (name == "center") o.sphere.center = optional_vec3(value.cast<std::optional<std::vector<double>>>(), "center");
    else if (name == "pole_surfel") o.sphere.pole_surfel = value.cast<std::optional<std::size_t>>();
    else if (name == "zero_surfel") o.sphere.zero_surfel = value.cast<std::optional<std::size_t>>();
    else if (name == "resolution") o.resolution = value.cast<int>();
    else if (name == "harmonic_resolution") o.sphere.harmonic.resolution = value.cast<int>();
    else if (name == "max_steps") o.max_steps = value.cast<std::int64_t>();
    else if (name == "threads") o.threads = value.cast<int>();
    else if (name == "no_repair") o.repair_folds = !value.cast<bool>();
    else if (name == "no_tutte_fallback" || name == "no_hierarchical_fallback" || name == "no_harmonic_fallback") {
      const sm::SphereProjection p = name == "no_tutte_fallback"          ? sm::SphereProjection::Tutte
                                     : name == "no_hierarchical_fallback" ? sm::SphereProjection::Hierarchical
                                                                          : sm::SphereProjection::Harmonic;
      if (value.cast<bool>()) std::erase(o.fallbacks, p);
    } else {
      throw levelset::usage_error("parameterize: unknown option '" + name + "'");
    }
  }
  if (o.resolution < -1 || o.resolution > 4096) throw levelset::usage_error("resolution: expected -1 .. 4096");
  if (o.sphere.harmonic.resolution < 8 || o.sphere.harmonic.resolution > sm::HarmonicOptions::kMaxResolution)
    throw levelset::usage_error("harmonic_resolution: expected 8 .. " + std::to_string(sm::HarmonicOptions::kMaxResolution));
  if (o.max_steps <= 0) throw levelset::usage_error("max_steps: expected a positive number");
  if (o.threads < 0) throw levelset::usage_error("threads: expected 0 (all) or more");
  return o;
}

Param parameterize(const Cloud& cloud, const py::object& progress, const py::kwargs& kw) {
  const sm::PipelineOptions options = pipeline_options(kw);
  const sm::ModelParameterization r = call_without_gil(
      progress, [&](levelset::Interrupter* in) { return sm::parameterize_model(cloud.model.cloud, options, in); });
  return {r.param, tx::to_json(r, cloud.model.cloud.size(), options.repair_folds)};
}

/// The stored parameterization of a cloud read from a file that has one.
Param stored_parameterization(const Cloud& cloud, const std::string& layout) {
  sm::ParameterizationOptions frame;
  frame.layout = sm::uv_layout_from_string(layout);
  return {sm::parameterization_from_directions(su::stored_directions(cloud.model.scene), cloud.model.cloud.positions,
                                               frame),
          {{"reused", true}}};
}

Cloud map_textures(const Cloud& cloud, const std::optional<Param>& given, const std::map<int, std::string>& textures,
                   const py::object& anchors, const std::string& layout, const std::string& wrap,
                   const std::string& filter, const py::object& progress) {
  if (textures.empty()) throw levelset::usage_error("map_textures: give at least one texture, e.g. {0: 'earth.jpg'}");
  Param p = given ? *given : stored_parameterization(cloud, layout);
  p.param.layout = sm::uv_layout_from_string(layout);
  tx::AnchorSet anchor_set;
  if (py::isinstance<py::str>(anchors)) anchor_set = tx::read_anchors(anchors.cast<std::string>());
  else if (!anchors.is_none())
    anchor_set = tx::parse_anchors(py::module_::import("json").attr("dumps")(anchors).cast<std::string>(), "anchors");
  const tx::TextureOptions texture_options{tx::texture_wrap_from_string(wrap), tx::texture_filter_from_string(filter)};
  Cloud out = cloud;
  call_without_gil(progress, [&](levelset::Interrupter* in) {
    tx::TextureSet set(texture_options);
    for (const auto& [id, path] : textures) set.load(id, path);
    su::store_directions(out.model.scene, p.param.directions);
    const tx::MapResult result = tx::map_textures(out.model.cloud, p.param, anchor_set, set, {}, in);
    tx::store_result(out.model.scene, result);
    out.model.cloud.colours = result.colours;
    out.model.textures = tx::texture_names(set);
    return 0;
  });
  return out;
}

py::array_t<float> render(const Cloud& cloud, const std::string& view, const std::string& size,
                          const py::object& progress) {
  tx::RenderOptions options;
  options.view = levelset::parse_view(view);
  std::tie(options.width, options.height) = levelset::parse_size(size);
  const su::SurfelCloud& c = cloud.model.cloud;
  const tx::RgbImage image = call_without_gil(progress, [&](levelset::Interrupter* in) {
    tx::SplatInput input;
    input.positions = &c.positions;
    input.normals = &c.normals;
    input.radii = &c.radii;
    input.colours = &c.colours;
    return tx::render_surfels(input, options, in);
  });
  py::array_t<float> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  std::copy(image.pixels.begin(), image.pixels.end(), out.mutable_data());
  return out;
}

py::object quality(const Cloud& cloud, const std::optional<Param>& given, const std::optional<std::string>& mesh_path,
                   const py::object& progress) {
  const Param p = given ? *given : stored_parameterization(cloud, "theta-phi");
  std::optional<su::TriangleMesh> mesh;
  if (mesh_path) mesh = su::read_off(*mesh_path);
  const sm::QualityReport q = call_without_gil(progress, [&](levelset::Interrupter* in) {
    return sm::measure_quality(cloud.model.cloud.positions, cloud.model.cloud.normals, p.param.directions,
                               mesh ? &*mesh : nullptr, in);
  });
  return json_to_python(tx::to_json(q));
}

/// The exception classes: Error (RuntimeError) with kind, file, line, byte_offset, surfel;
/// BadInputError; UsageError (also a ValueError). Cancelled becomes KeyboardInterrupt.
struct ErrorClasses {
  py::handle base, bad_input, usage;
};
ErrorClasses& error_classes() {
  static ErrorClasses classes;
  return classes;
}

void raise_error(levelset::ErrorKind kind, const std::string& what, const std::string& file,
                 std::optional<std::size_t> line, std::optional<std::uint64_t> offset, std::optional<std::size_t> surfel) {
  const ErrorClasses& c = error_classes();
  const py::handle cls = kind == levelset::ErrorKind::BadInput ? c.bad_input
                         : kind == levelset::ErrorKind::Usage  ? c.usage
                                                               : c.base;
  py::object error = cls(what);
  error.attr("kind") = std::string(levelset::to_string(kind));
  error.attr("file") = file.empty() ? py::object(py::none()) : py::object(py::str(file));
  error.attr("line") = line ? py::object(py::int_(*line)) : py::object(py::none());
  error.attr("byte_offset") = offset ? py::object(py::int_(*offset)) : py::object(py::none());
  error.attr("surfel") = surfel ? py::object(py::int_(*surfel)) : py::object(py::none());
  PyErr_SetObject(cls.ptr(), error.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const levelset::Cancelled&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
  } catch (const levelset::Error& e) {
    const levelset::ErrorContext& c = e.context();
    raise_error(e.kind(), e.what(), c.file, c.line, c.byte_offset, c.surfel);
  } catch (const sfl::Error& e) {
    const auto kind = e.kind() == sfl::ErrorKind::Usage ? levelset::ErrorKind::Usage
                      : e.kind() == sfl::ErrorKind::Io  ? levelset::ErrorKind::Internal
                                                        : levelset::ErrorKind::BadInput;
    raise_error(kind, e.what(), e.file(), std::nullopt,
                e.offset() == sfl::Error::kNoOffset ? std::nullopt : std::optional<std::uint64_t>(e.offset()),
                std::nullopt);
  } catch (const std::filesystem::filesystem_error& e) {
    raise_error(levelset::ErrorKind::Internal, e.what(), e.path1().string(), std::nullopt, std::nullopt, std::nullopt);
  }
}

template <typename E>
std::vector<std::string> spellings(std::span<const levelset::EnumName<E>> table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.name);
  return names;
}

} // namespace
} // namespace surfeltex::python

PYBIND11_MODULE(surfeltex, m) {
  using namespace surfeltex::python;
  using py::arg;
  m.doc() = "Texture mapping of closed surfel models without meshing them (docs/python.md)";

  ErrorClasses& errors = error_classes();
  errors.base = PyErr_NewException("surfeltex.Error", PyExc_RuntimeError, nullptr);
  errors.bad_input = PyErr_NewException("surfeltex.BadInputError", errors.base.ptr(), nullptr);
  const py::tuple usage_bases = py::make_tuple(errors.base, py::handle(PyExc_ValueError));
  errors.usage = PyErr_NewException("surfeltex.UsageError", usage_bases.ptr(), nullptr);
  m.attr("Error") = errors.base;
  m.attr("BadInputError") = errors.bad_input;
  m.attr("UsageError") = errors.usage;
  py::register_exception_translator(&translate);

  py::class_<Cloud>(m, "Cloud", "Surfels: an SFL scene and its points in world coordinates")
      .def(py::init(&cloud_from_arrays), arg("positions"), arg("normals") = py::none(), arg("radii") = py::none(),
           arg("colours") = py::none(),
           "From numpy arrays: positions (N, 3); normals (N, 3), estimated if None; radii (N,), estimated "
           "where None or not > 0; colours (N, 3) RGB in [0, 1]")
      .def("__len__", [](const Cloud& c) { return c.model.cloud.size(); })
      .def("__repr__", [](const Cloud& c) { return "<surfeltex.Cloud of " + std::to_string(c.model.cloud.size()) + " surfels>"; })
      .def_property_readonly("positions", [](const Cloud& c) { return rows(su::table_from_model(c.model).positions, 3); },
                             "(N, 3) float64, world coordinates")
      .def_property_readonly("normals", [](const Cloud& c) { return rows(su::table_from_model(c.model).normals, 3); })
      .def_property_readonly("radii", [](const Cloud& c) { return column(su::table_from_model(c.model).radii); })
      .def_property_readonly("colours", [](const Cloud& c) -> py::object {
        const auto colours = su::table_from_model(c.model).colours;
        if (colours.empty()) return py::none();
        py::array_t<std::uint8_t> out({py::ssize_t(colours.size()), py::ssize_t(4)});
        std::copy(colours.front().data(), colours.front().data() + 4 * colours.size(), out.mutable_data());
        return out;
      }, "(N, 4) uint8 RGBA, or None")
      .def_property_readonly("uv", [](const Cloud& c) -> py::object {
        const auto uvs = su::table_from_model(c.model).uvs;
        return uvs.empty() ? py::object(py::none()) : py::object(rows(uvs, 2));
      }, "(N, 2) texture coordinates, or None")
      .def_property_readonly("theta_phi", [](const Cloud& c) -> py::object {
        const auto angles = su::table_from_model(c.model).theta_phi;
        return angles.empty() ? py::object(py::none()) : py::object(rows(angles, 2));
      }, "(N, 2) the stored parameterization in radians, or None")
      .def_property_readonly("flags", [](const Cloud& c) -> py::object {
        const auto flags = su::table_from_model(c.model).flags;
        return flags.empty() ? py::object(py::none()) : py::object(column(flags));
      }, "(N,) uint32 SFL FLAGS (texture ID in bits 28-30), or None")
      .def_property_readonly("textures", [](const Cloud& c) { return c.model.textures; },
                             "texture file names by ID");

  py::class_<Param>(m, "Parameterization", "One direction on the unit sphere per surfel")
      .def("__len__", [](const Param& p) { return p.param.size(); })
      .def_property_readonly("directions", [](const Param& p) { return rows(p.param.directions, 3); })
      .def_property_readonly("projection", [](const Param& p) { return std::string(sm::to_string(p.param.projection)); })
      .def_property_readonly("stats", [](const Param& p) { return json_to_python(p.stats); },
                             "the figures `surfeltex parameterize --stats` writes");

  m.def("read", [](const std::string& path) {
    return call_without_gil(py::none(), [&](levelset::Interrupter*) { return Cloud{su::load_model(path)}; });
  }, arg("path"), "Reads an SFL file, a PLY file (with its stored parameterization), or a mesh / point file");
  m.def("write", [](const std::string& path, const Cloud& cloud, const std::string& format, bool ascii) {
    const su::SaveOptions options{su::model_format_from_string(format),
                                  ascii ? su::PlyEncoding::Ascii : su::PlyEncoding::Binary};
    call_without_gil(py::none(), [&](levelset::Interrupter*) {
      su::save_model(cloud.model, path, options);
      return 0;
    });
  }, arg("path"), arg("cloud"), arg("format") = "auto", arg("ascii") = false,
        "Writes SFL or PLY (by the extension, or format='sfl' / 'ply'); ascii=True for a text PLY");
  m.def("parameterize", &parameterize, arg("cloud"), py::kw_only(), arg("progress") = py::none(),
        "The spherical parameterization; the options of `surfeltex parameterize` as keywords "
        "(first_evolution, projection, pole, zero, pole_surfel, zero_surfel, center, resolution, "
        "harmonic_resolution, max_steps, threads, no_repair, no_tutte_fallback, "
        "no_hierarchical_fallback, no_harmonic_fallback)");
  m.def("map_textures", &map_textures, arg("cloud"), arg("param") = py::none(), py::kw_only(),
        arg("textures") = std::map<int, std::string>{}, arg("anchors") = py::none(), arg("layout") = "theta-phi",
        arg("wrap") = "repeat", arg("filter") = "mipmap", arg("progress") = py::none(),
        "A copy of the cloud texture-mapped: textures {ID: image}, anchors a JSON file or its list; "
        "param None uses the cloud's stored parameterization");
  m.def("render", &render, arg("cloud"), py::kw_only(), arg("view") = "front", arg("size") = "800x800",
        arg("progress") = py::none(), "An (H, W, 3) float32 sRGB image of the splats");
  m.def("quality", &quality, arg("cloud"), arg("param") = py::none(), py::kw_only(), arg("mesh") = py::none(),
        arg("progress") = py::none(), "The quality figures of a parameterization (`surfeltex parameterize --stats`)");

  py::dict choices;
  choices["first_evolution"] = spellings(sm::first_evolution_names());
  choices["projection"] = spellings(sm::projection_names());
  choices["layout"] = spellings(sm::uv_layout_names());
  choices["wrap"] = spellings(tx::texture_wrap_names());
  choices["filter"] = spellings(tx::texture_filter_names());
  choices["format"] = spellings(su::model_format_names());
  m.attr("choices") = choices;
}
