#include "sflbridge.h"

#if SURFELTEX_VIEWER_SFL
#include <sfl/sfl.h>

#include <QFileInfo>
#include <QMatrix4x4>

#include <cmath>
#include <stdexcept>

namespace surfeltex {

namespace {

bool isIdentity(const sfl::Mat4f& m) { return m == sfl::kIdentity; }

QVector3D transformPoint(const sfl::Mat4f& m, const sfl::Vec3f& p) {
  return QVector3D(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                   m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                   m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
}

QVector3D transformNormal(const sfl::Mat4f& m, const sfl::Vec3f& n) {
  // Normals transform with the inverse transpose of the linear part.
  const QMatrix4x4 full(m[0], m[1], m[2], 0, m[4], m[5], m[6], 0, m[8], m[9], m[10], 0, 0, 0, 0, 1);
  bool invertible = false;
  const QMatrix4x4 inverse = full.inverted(&invertible);
  const QMatrix4x4 normalMatrix = invertible ? inverse.transposed() : full;
  return normalMatrix.mapVector(QVector3D(n.x, n.y, n.z)).normalized();
}

bool isRgbModel(sfl::ColorModel model) {
  return model == sfl::ColorModel::Rgb || model == sfl::ColorModel::Rgba ||
         model == sfl::ColorModel::L || model == sfl::ColorModel::LA;
}

} // namespace

bool sflBridgeAvailable() { return true; }

SurfelData readSfl(const QString& path) {
  auto scene = std::make_shared<sfl::Scene>();
  try {
    *scene = sfl::read_file(path.toStdString());
  } catch (const sfl::Error& e) {
    throw std::runtime_error(e.what());
  }
  SurfelData data;
  data.title = scene->header.title ? QString::fromStdString(*scene->header.title)
                                   : QFileInfo(path).completeBaseName();
  bool anyColors = false, allUv = true;
  for (const sfl::SurfelSet& set : scene->sets) {
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    const auto positions = res.positions();
    const auto normals = res.normals();
    const auto radii = res.radii();
    const auto colors = res.diffuse_colors();
    const auto uvs = res.texture_uvs();
    const bool rgb = !colors.empty() && isRgbModel(set.properties().color_model());
    anyColors = anyColors || rgb;
    allUv = allUv && !uvs.empty();
    const sfl::Mat4f m = set.transform_or_identity();
    const bool identity = isIdentity(m);
    const std::size_t n = res.size();
    if (positions.size() != n)
      throw std::runtime_error((path + ": surfel set without positions").toStdString());
    for (std::size_t i = 0; i < n; ++i) {
      data.positions.push_back(identity ? QVector3D(positions[i].x, positions[i].y, positions[i].z)
                                        : transformPoint(m, positions[i]));
      QVector3D normal(0, 0, 1);
      if (!normals.empty())
        normal = identity ? QVector3D(normals[i].x, normals[i].y, normals[i].z).normalized()
                          : transformNormal(m, normals[i]);
      data.normals.push_back(normal);
      data.radii.push_back(radii.empty() ? 0.0f : radii[i]);
      data.colors.push_back(rgb ? Rgb{colors[i].r, colors[i].g, colors[i].b} : Rgb{200, 200, 200});
      data.uvs.push_back(uvs.empty() ? QVector2D() : QVector2D(uvs[i].x, uvs[i].y));
    }
  }
  if (data.positions.empty()) throw std::runtime_error((path + ": no surfels").toStdString());
  if (!allUv) data.uvs.clear();
  data.hasColors = anyColors;
  // Surfels without a radius: a splat of about the mean spacing (bounding-box estimate).
  bool missingRadius = false;
  for (float r : data.radii) missingRadius = missingRadius || !(r > 0.0f);
  if (missingRadius) {
    QVector3D lo = data.positions[0], hi = lo;
    for (const QVector3D& p : data.positions)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    const float area = 4.0f * float(M_PI) * std::pow(0.5f * (hi - lo).length(), 2.0f);
    const float r = std::sqrt(area / float(data.positions.size()) / float(M_PI)) * 1.2f;
    for (float& radius : data.radii)
      if (!(radius > 0.0f)) radius = r;
  }
  data.source = std::move(scene);
  return data;
}

void writeSfl(const QString& path, const SurfelData& data) {
  data.validate();
  sfl::Scene scene;
  std::size_t total = 0;
  if (data.source) {
    for (const sfl::SurfelSet& set : data.source->sets)
      if (!set.resolutions().empty()) total += set.default_resolution().size();
  }
  const bool keepSource = data.source && total == data.size();
  if (keepSource) {
    scene = *data.source;
  } else {
    sfl::PropertySet props({sfl::Property::Position, sfl::Property::Normal, sfl::Property::Radius},
                           sfl::NormalCompression::None, sfl::ColorModel::None);
    scene = sfl::make_scene(props, data.size());
    scene.header.title = data.title.toStdString();
    scene.sets[0].identifier = data.title.isEmpty() ? std::string("surfels") : data.title.toStdString();
    sfl::Resolution& res = scene.sets[0].mutable_default_resolution();
    auto positions = res.mutable_positions();
    auto normals = res.mutable_normals();
    auto radii = res.mutable_radii();
    for (std::size_t i = 0; i < data.size(); ++i) {
      positions[i] = {data.positions[i].x(), data.positions[i].y(), data.positions[i].z()};
      normals[i] = {data.normals[i].x(), data.normals[i].y(), data.normals[i].z()};
      radii[i] = data.radii[i];
    }
  }
  std::size_t offset = 0;
  for (sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    if (data.hasColors) {
      sfl::PropertySet props = set.properties();
      if (!props.has(sfl::Property::DiffuseColor)) props.add(sfl::Property::DiffuseColor);
      const sfl::ColorModel model = props.color_model();
      if (model != sfl::ColorModel::Rgb && model != sfl::ColorModel::Rgba)
        props.set_color_model(sfl::ColorModel::Rgb);
      if (!(props == set.properties())) set.set_properties(props);
    }
    if (!data.uvs.empty() && !set.properties().has(sfl::Property::TextureUv))
      set.add_property(sfl::Property::TextureUv);
    sfl::Resolution& res = set.mutable_default_resolution();
    const std::size_t n = res.size();
    if (data.hasColors) {
      auto colors = res.mutable_diffuse_colors();
      for (std::size_t i = 0; i < n; ++i) {
        const Rgb& c = data.colors[offset + i];
        colors[i].r = c[0];
        colors[i].g = c[1];
        colors[i].b = c[2];
      }
    }
    if (!data.uvs.empty()) {
      auto uvs = res.mutable_texture_uvs();
      for (std::size_t i = 0; i < n; ++i)
        uvs[i] = {data.uvs[offset + i].x(), data.uvs[offset + i].y()};
    }
    offset += n;
  }
  try {
    sfl::write_file(path.toStdString(), scene);
  } catch (const sfl::Error& e) {
    throw std::runtime_error(e.what());
  }
}

} // namespace surfeltex
#else // libsfl's reader/writer not available in this tree yet
#include <stdexcept>

namespace surfeltex {
bool sflBridgeAvailable() { return false; }
SurfelData readSfl(const QString& path) {
  throw std::runtime_error((path + ": SFL is not supported by this build").toStdString());
}
void writeSfl(const QString& path, const SurfelData&) {
  throw std::runtime_error((path + ": SFL is not supported by this build").toStdString());
}
} // namespace surfeltex
#endif
