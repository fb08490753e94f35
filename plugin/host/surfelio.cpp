#include "surfelio.h"

#include "levelset/base/error.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/surfels/xyzn.h"

#include <sfl/io.h>

#include <QFileInfo>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace surfeltex {

namespace su = levelset::surfels;

namespace {

constexpr Rgb kDefaultGrey{200, 200, 200};

Rgb toRgb(const levelset::Vec3& colour) {
  auto byte = [](double c) { return std::uint8_t(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); };
  return {byte(colour.x), byte(colour.y), byte(colour.z)};
}

levelset::Vec3 toColour(const Rgb& c) { return {c[0] / 255.0, c[1] / 255.0, c[2] / 255.0}; }

/// The cloud to write: the displayed colours when the data has some.
su::SurfelCloud cloudToWrite(const SurfelData& data) {
  su::SurfelCloud cloud = data.cloud;
  cloud.colours.clear();
  if (data.hasColors)
    for (const Rgb& c : data.colors) cloud.colours.push_back(toColour(c));
  return cloud;
}

} // namespace

bool isXyznFile(const QString& path) {
  const QString suffix = QFileInfo(path).suffix().toLower();
  return suffix == QLatin1String("xyzn") || suffix == QLatin1String("txt");
}

SurfelData surfelDataFromCloud(su::SurfelCloud cloud, const QString& title) {
  SurfelData data;
  data.title = title;
  data.hasColors = !cloud.colours.empty();
  data.colors.assign(cloud.size(), kDefaultGrey);
  for (std::size_t i = 0; i < cloud.colours.size(); ++i) data.colors[i] = toRgb(cloud.colours[i]);
  data.cloud = std::move(cloud);
  return data;
}

SurfelData readSurfelFile(const QString& path) {
  const std::string name = path.toStdString();
  if (!QFileInfo::exists(path)) throw levelset::bad_input("no such file", {.file = name});
  if (isXyznFile(path)) return surfelDataFromCloud(su::read_xyzn(name), QFileInfo(path).completeBaseName());
  auto scene = std::make_shared<sfl::Scene>(sfl::read_file(name));
  SurfelData data = surfelDataFromCloud(su::cloud_from_scene(*scene), scene->header.title
                                                                          ? QString::fromStdString(*scene->header.title)
                                                                          : QFileInfo(path).completeBaseName());
  for (const levelset::Vec2& uv : su::stored_texture_uvs(*scene)) data.uvs.emplace_back(float(uv.x), float(uv.y));
  data.source = std::move(scene);
  return data;
}

void writeSurfelFile(const QString& path, const SurfelData& data) {
  data.validate();
  const su::SurfelCloud cloud = cloudToWrite(data);
  if (isXyznFile(path)) return su::write_xyzn(cloud, path.toStdString());
  const bool keepSource = data.source && su::surfel_count(*data.source) == data.size();
  sfl::Scene scene = keepSource ? *data.source
                                : su::scene_from_cloud(cloud, data.title.isEmpty() ? "surfels" : data.title.toStdString());
  if (keepSource && data.hasColors) su::store_colours(scene, cloud.colours);
  if (!data.uvs.empty()) {
    std::vector<levelset::Vec2> uvs;
    for (const QVector2D& uv : data.uvs) uvs.emplace_back(uv.x(), uv.y());
    su::store_texture_uvs(scene, uvs);
  }
  sfl::write_file(path.toStdString(), scene);
}

SurfelData makeSphere(int count) {
  su::SurfelCloud cloud;
  const std::size_t n = std::size_t(std::max(count, 1));
  cloud.radii.assign(n, 1.25 * std::sqrt(4.0 * 3.14159265358979 / double(n)));
  const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * double(i);
    const levelset::Vec3 p(r * std::cos(a), r * std::sin(a), z);
    cloud.positions.push_back(p);
    cloud.normals.push_back(glm::normalize(p));
  }
  return surfelDataFromCloud(std::move(cloud), QStringLiteral("sphere"));
}

} // namespace surfeltex
