#pragma once
/// @file surfelscene.h
/// @brief The surfel scene the viewer shows and plug-ins edit: the library's surfel cloud
/// (every stage's one type), the displayed colours and optional texture coordinates, plus
/// the file it came from.

#include "levelset/surfels/cloud.h"

#include <QObject>
#include <QString>
#include <QVector2D>
#include <QVector3D>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace sfl {
struct Scene;
}

namespace surfeltex {

using Rgb = std::array<std::uint8_t, 3>;

inline QVector3D toQVector(const levelset::Vec3& v) { return QVector3D(float(v.x), float(v.y), float(v.z)); }

/// The surfels shown (texture coordinates empty or one per surfel).
struct SurfelData {
  levelset::surfels::SurfelCloud cloud; ///< positions, normals, radii (and the file's colours) in world coordinates
  std::vector<Rgb> colors;         ///< displayed diffuse colour per surfel
  std::vector<QVector2D> uvs;      ///< texture coordinates, empty if none
  /// The image of every texture ID ("" where none): what the textured splat mode draws at
  /// the coordinates (the texture IDs are the source scene's, FLAGS bits 28-30).
  std::array<QString, 8> textureImages;
  bool hasColors = false;          ///< colours came from the file or a plug-in (else a default grey)
  QString title;                   ///< scene / set name
  /// The SFL scene the surfels came from (the default resolutions of all its sets, in
  /// order), kept so that saving keeps every other field; null for xyzn or new data.
  std::shared_ptr<const sfl::Scene> source;

  std::size_t size() const { return cloud.size(); }
  QVector3D position(std::size_t i) const { return toQVector(cloud.positions[i]); }
  QVector3D normal(std::size_t i) const { return toQVector(cloud.normals[i]); }
  float radius(std::size_t i) const { return float(cloud.radii[i]); }
  /// Throws levelset::Error if the arrays disagree in length.
  void validate() const;
};

class SurfelScene : public QObject {
  Q_OBJECT
public:
  explicit SurfelScene(QObject* parent = nullptr);

  const SurfelData& data() const { return m_data; }
  int surfelCount() const { return static_cast<int>(m_data.size()); }
  bool isEmpty() const { return m_data.size() == 0; }
  QString fileName() const { return m_fileName; }
  bool isModified() const { return m_modified; }

  /// Axis-aligned bounds (both zero when empty).
  QVector3D boundsMin() const { return m_min; }
  QVector3D boundsMax() const { return m_max; }

  /// Replaces everything (new file). Emits geometryChanged().
  void setData(SurfelData data, const QString& fileName);
  /// Replaces the colours (size must match). Emits colorsChanged().
  void setColors(std::vector<Rgb> colors);
  /// Replaces the texture coordinates (size must match or be empty). Emits texturingChanged().
  void setTextureCoordinates(std::vector<QVector2D> uvs);
  /// Replaces the image files by texture ID. Emits texturingChanged() when they differ.
  void setTextureImages(const std::array<QString, 8>& images);
  /// Replaces the SFL scene kept for saving (same surfel count), e.g. after a plug-in
  /// stored its results in it.
  void setSource(std::shared_ptr<const sfl::Scene> source);
  void setFileName(const QString& fileName);
  void setModified(bool modified);
  void clear();

signals:
  void geometryChanged();
  void colorsChanged();
  void texturingChanged();
  void modifiedChanged(bool modified);
  void fileNameChanged(const QString& fileName);

private:
  void updateBounds();

  SurfelData m_data;
  QString m_fileName;
  bool m_modified = false;
  QVector3D m_min, m_max;
};

} // namespace surfeltex
