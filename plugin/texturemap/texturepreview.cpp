#include "texturepreview.h"

#include "levelset/texturemap/textures.h"

#include <QtConcurrent/QtConcurrentMap>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <vector>

namespace surfeltex::texturemap {

namespace tx = levelset::texturemap;

QImage loadTexturePreview(const QString& path, int maxSide, QString* error) {
  try {
    tx::TextureSet textures;
    textures.load(0, path.toStdString());
    const glm::ivec2 full = textures.size(0);
    const double scale = std::min(1.0, double(maxSide) / double(std::max(full.x, full.y)));
    const int width = std::max(1, int(std::lround(full.x * scale)));
    const int height = std::max(1, int(std::lround(full.y * scale)));
    QImage image(width, height, QImage::Format_RGB32);
    const glm::dvec2 footprint(1.0 / width, 1.0 / height);
    std::vector<int> rows(std::size_t(height), 0);
    std::iota(rows.begin(), rows.end(), 0);
    // Lookups are thread-safe: the rows in parallel.
    QtConcurrent::blockingMap(rows, [&](int y) {
      auto* line = reinterpret_cast<QRgb*>(image.scanLine(y));
      for (int x = 0; x < width; ++x) {
        const glm::dvec3 c = textures.sample(0, {(x + 0.5) / width, (y + 0.5) / height}, footprint);
        line[x] = qRgb(int(std::lround(255.0 * c.x)), int(std::lround(255.0 * c.y)), int(std::lround(255.0 * c.z)));
      }
    });
    return image;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return {};
  }
}

} // namespace surfeltex::texturemap
