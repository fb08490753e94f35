#include "surfelscene.h"

#include "levelset/base/error.h"

#include <limits>
#include <stdexcept>

namespace surfeltex {

void SurfelData::validate() const {
  cloud.validate();
  if (colors.size() != size()) throw levelset::bad_input("colours differ in length from the surfels");
  if (!uvs.empty() && uvs.size() != size())
    throw levelset::bad_input("texture coordinates differ in length from the surfels");
}

SurfelScene::SurfelScene(QObject* parent) : QObject(parent) {}

void SurfelScene::setData(SurfelData data, const QString& fileName) {
  data.validate();
  m_data = std::move(data);
  updateBounds();
  setFileName(fileName);
  setModified(false);
  emit geometryChanged();
}

void SurfelScene::setColors(std::vector<Rgb> colors) {
  if (colors.size() != m_data.size())
    throw std::invalid_argument("colour count differs from the surfel count");
  m_data.colors = std::move(colors);
  m_data.hasColors = true;
  setModified(true);
  emit colorsChanged();
}

void SurfelScene::setTextureCoordinates(std::vector<QVector2D> uvs) {
  if (!uvs.empty() && uvs.size() != m_data.size())
    throw std::invalid_argument("texture coordinate count differs from the surfel count");
  m_data.uvs = std::move(uvs);
  setModified(true);
  emit texturingChanged();
}

void SurfelScene::setTextureImages(const std::array<QString, 8>& images) {
  if (images == m_data.textureImages) return;
  m_data.textureImages = images;
  emit texturingChanged();
}

void SurfelScene::setSource(std::shared_ptr<const sfl::Scene> source) {
  m_data.source = std::move(source);
  setModified(true);
  emit texturingChanged(); // the texture IDs are the source's
}

void SurfelScene::setFileName(const QString& fileName) {
  if (fileName == m_fileName) return;
  m_fileName = fileName;
  emit fileNameChanged(fileName);
}

void SurfelScene::setModified(bool modified) {
  if (modified == m_modified) return;
  m_modified = modified;
  emit modifiedChanged(modified);
}

void SurfelScene::clear() { setData(SurfelData{}, QString()); }

void SurfelScene::updateBounds() {
  if (m_data.size() == 0) {
    m_min = m_max = QVector3D();
    return;
  }
  constexpr float inf = std::numeric_limits<float>::infinity();
  QVector3D lo(inf, inf, inf), hi(-inf, -inf, -inf);
  for (std::size_t i = 0; i < m_data.size(); ++i) {
    const QVector3D p = m_data.position(i);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  m_min = lo;
  m_max = hi;
}

} // namespace surfeltex
