// Splat rendering: the level-of-detail order (spatially even prefixes), the frame budget
// that picks a level, and the three splat modes rendered off screen: images upright,
// blending smooths without letting hidden surfaces through, a coarse level leaves no
// holes, splats beyond the point-size limit keep their size, lighting never saturates,
// unlit splats show the stored colours, a frame drawn in steps equals the whole frame, the
// textured mode draws texture detail finer than a splat.
#include "offscreenrenderer.h"
#include "splatlod.h"
#include "surfelio.h"

#include <QGuiApplication>
#include <QtMath>
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

using namespace surfeltex;

namespace {

const QString kStarSfl = QStringLiteral(SURFELTEX_DATA_DIR) + QStringLiteral("/models/star.sfl");
const QColor kBackground(40, 44, 52);

bool covered(const QImage& image, int x, int y) { return QColor(image.pixel(x, y)) != kBackground; }

double coverage(const QImage& image) {
  qint64 count = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) count += covered(image, x, y);
  return double(count) / double(image.width() * image.height());
}

/// Mean squared discrete Laplacian of the grey level over pixels that are inside the model
/// (the pixel and its 4 neighbours covered) in both images: high-frequency energy.
double laplacianEnergy(const QImage& image, const QImage& mask) {
  double sum = 0.0;
  qint64 count = 0;
  auto grey = [&](int x, int y) { return double(qGray(image.pixel(x, y))); };
  auto inside = [&](const QImage& im, int x, int y) {
    return covered(im, x, y) && covered(im, x - 1, y) && covered(im, x + 1, y) &&
           covered(im, x, y - 1) && covered(im, x, y + 1);
  };
  for (int y = 1; y + 1 < image.height(); ++y)
    for (int x = 1; x + 1 < image.width(); ++x) {
      if (!inside(image, x, y) || !inside(mask, x, y)) continue;
      const double l = 4.0 * grey(x, y) - grey(x - 1, y) - grey(x + 1, y) - grey(x, y - 1) -
                       grey(x, y + 1);
      sum += l * l;
      ++count;
    }
  return count > 0 ? sum / double(count) : 0.0;
}

/// Pixels whose colour is within `tolerance` of `colour` in every channel.
int pixelsNear(const QImage& image, const QColor& colour, int tolerance) {
  int count = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const QColor c(image.pixel(x, y));
      count += std::abs(c.red() - colour.red()) <= tolerance && std::abs(c.green() - colour.green()) <= tolerance &&
               std::abs(c.blue() - colour.blue()) <= tolerance;
    }
  return count;
}

Camera fittedCamera(const SurfelData& data, const QSize& size, ViewPreset preset) {
  SurfelScene scene;
  scene.setData(data, QString());
  Camera camera;
  camera.setViewportSize(size);
  camera.setPreset(preset);
  camera.fit(scene.boundsMin(), scene.boundsMax());
  return camera;
}

} // namespace

class SplatTest : public QObject {
  Q_OBJECT
private slots:
  void initTestCase();
  void levelsAreSpatiallyEvenPrefixes();
  void smallModelsHaveOneLevel();
  void frameBudgetPicksTheFinestLevelThatFits();
  void blendingSmoothsAndKeepsTheSilhouette();
  void blendingHidesOccludedSurfaces();
  void coarseLevelLeavesNoHoles();
  void imagesAreUpright();
  void largeSplatsKeepTheirSize();
  void lightingNeverSaturates();
  void unlitSplatsShowTheStoredColours();
  void frameInStepsEqualsTheWholeFrame();
  void texturedSplatsShowTheTexture();

private:
  /// Shows `data`; returns the fitted camera.
  Camera show(const SurfelData& data, const QSize& size, ViewPreset preset);
  /// Shows a sphere of one colour; returns the fitted front camera.
  Camera showUniformSphere(const Rgb& colour, const QSize& size);

  OffscreenRenderer m_renderer;
};

void SplatTest::initTestCase() {
  QString error;
  QVERIFY2(m_renderer.initialize(&error), qPrintable(error));
}

void SplatTest::levelsAreSpatiallyEvenPrefixes() {
  // The generated sphere is stored in order of height: a prefix of the file is a cap.
  const SurfelData data = makeSphere(20000);
  const SplatLevels levels = buildSplatLevels(data, 1000);
  const int n = int(data.size());
  QCOMPARE(int(levels.order.size()), n);
  std::vector<std::uint32_t> sorted = levels.order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) QCOMPARE(int(sorted[std::size_t(i)]), i);
  QVERIFY(levels.ends.size() >= 4);
  QCOMPARE(levels.ends.size(), levels.cell.size());
  QCOMPARE(levels.ends.back(), n);
  QVERIFY2(levels.ends[0] >= 500 && levels.ends[0] <= 2000, qPrintable(QString::number(levels.ends[0])));
  for (std::size_t l = 0; l + 2 < levels.ends.size(); ++l) {
    const double growth = double(levels.ends[l + 1]) / double(levels.ends[l]);
    QVERIFY2(growth > 1.4 && growth < 3.0, qPrintable(QString::number(growth)));
    QVERIFY(levels.cell[l + 1] < levels.cell[l]);
  }
  // Every surfel has a sample of each level within one grid cell (diagonal): the prefix
  // covers the whole sphere, not a part of it.
  for (std::size_t l = 0; l + 1 < levels.ends.size(); ++l) {
    const float reach = std::sqrt(3.0f) * levels.cell[l];
    float worst = 0.0f;
    for (int i = 0; i < n; i += 7) {
      float nearest = 1e30f;
      for (int k = 0; k < levels.ends[l]; ++k)
        nearest = std::min(nearest, (data.position(std::size_t(i)) -
                                     data.position(levels.order[std::size_t(k)])).lengthSquared());
      worst = std::max(worst, std::sqrt(nearest));
    }
    QVERIFY2(worst <= reach, qPrintable(QStringLiteral("level %1: %2 > %3").arg(l).arg(worst).arg(reach)));
    // ... and the cells are as fine as the sample count says: about sqrt(area / count).
    const float spacing = std::sqrt(4.0f * 3.14159f / float(levels.ends[l]));
    QVERIFY2(levels.cell[l] > 0.5f * spacing && levels.cell[l] < 2.0f * spacing,
             qPrintable(QStringLiteral("%1 vs %2").arg(levels.cell[l]).arg(spacing)));
  }
}

void SplatTest::smallModelsHaveOneLevel() {
  const SplatLevels levels = buildSplatLevels(makeSphere(1500), 1000);
  QCOMPARE(levels.ends, std::vector<int>{1500});
  for (std::uint32_t i = 0; i < 1500; ++i) QCOMPARE(levels.order[i], i);
  QCOMPARE(buildSplatLevels(SurfelData{}).ends, std::vector<int>{0});
}

void SplatTest::frameBudgetPicksTheFinestLevelThatFits() {
  SplatLevels levels;
  levels.ends = {1000, 2000, 4000, 8000};
  levels.cell = {0.4f, 0.2f, 0.1f, 0.0f};
  FrameBudget budget(0.01);
  QCOMPARE(budget.chooseLevel(levels), 0); // nothing measured: coarsest
  budget.record(1000, 0.005);              // 5 us a splat: 2000 fit
  QCOMPARE(budget.chooseLevel(levels), 1);
  budget.record(2000, 0.04); // slower frames count at once
  QCOMPARE(budget.chooseLevel(levels), 0);
  for (int i = 0; i < 40; ++i) budget.record(1000, 0.001); // faster ones bit by bit
  QVERIFY(std::abs(budget.secondsPerSplat() - 1e-6) < 1e-8);
  QCOMPARE(budget.chooseLevel(levels), 3);
  budget.record(0, 1.0); // ignored
  QCOMPARE(budget.chooseLevel(levels), 3);
  // Showing a frame costs 5 ms besides the splats: 4000 of them fit, not 8000.
  budget.recordOverhead(0.005);
  QCOMPARE(budget.chooseLevel(levels), 2);
  budget.recordOverhead(0.5); // the splats keep a quarter of the budget: 2500 fit
  QCOMPARE(budget.chooseLevel(levels), 1);
}

void SplatTest::blendingSmoothsAndKeepsTheSilhouette() {
  // Each surfel a random grey: the exact splats show a patchwork of them, blending
  // averages the overlapping ones.
  SurfelData data = readSurfelFile(kStarSfl);
  std::mt19937 random(7);
  std::uniform_int_distribution<int> grey(60, 255);
  for (Rgb& c : data.colors) {
    const auto g = std::uint8_t(grey(random));
    c = {g, g, g};
  }
  const QSize size(400, 300);
  const Camera camera = show(data, size, ViewPreset::Front);
  const QImage exact = m_renderer.render(camera, size, SplatMode::Exact);
  const QImage blended = m_renderer.render(camera, size, SplatMode::Blended);
  const double exactCoverage = coverage(exact), blendedCoverage = coverage(blended);
  QVERIFY2(exactCoverage > 0.05 && std::abs(blendedCoverage - exactCoverage) < 0.03 * exactCoverage,
           qPrintable(QStringLiteral("%1 vs %2").arg(blendedCoverage).arg(exactCoverage)));
  const double exactEnergy = laplacianEnergy(exact, blended);
  const double blendedEnergy = laplacianEnergy(blended, exact);
  qInfo("high-frequency energy: blended %.1f, exact %.1f", blendedEnergy, exactEnergy);
  QVERIFY2(blendedEnergy < 0.5 * exactEnergy,
           qPrintable(QStringLiteral("%1 vs %2").arg(blendedEnergy).arg(exactEnergy)));
  // The mean brightness stays: blending averages, it does not darken or brighten.
  double exactSum = 0, blendedSum = 0;
  qint64 count = 0;
  for (int y = 0; y < size.height(); ++y)
    for (int x = 0; x < size.width(); ++x)
      if (covered(exact, x, y) && covered(blended, x, y)) {
        exactSum += qGray(exact.pixel(x, y)), blendedSum += qGray(blended.pixel(x, y)), ++count;
      }
  QVERIFY2(std::abs(blendedSum - exactSum) < 0.08 * exactSum,
           qPrintable(QStringLiteral("%1 vs %2").arg(blendedSum / count).arg(exactSum / count)));
}

void SplatTest::blendingHidesOccludedSurfaces() {
  // A red sphere around a green one of 0.6 the size: the green one is hidden everywhere.
  SurfelData outer = makeSphere(20000);
  const SurfelData inner = makeSphere(8000);
  std::fill(outer.colors.begin(), outer.colors.end(), Rgb{230, 20, 20});
  for (std::size_t i = 0; i < inner.size(); ++i) {
    outer.cloud.positions.push_back(0.6 * inner.cloud.positions[i]);
    outer.cloud.normals.push_back(inner.cloud.normals[i]);
    outer.cloud.radii.push_back(0.6 * inner.cloud.radii[i]);
    outer.colors.push_back({20, 230, 20});
  }
  const QSize size(320, 240);
  const Camera camera = show(outer, size, ViewPreset::Front);
  for (SplatMode mode : {SplatMode::Blended, SplatMode::Exact, SplatMode::Fast}) {
    const QImage image = m_renderer.render(camera, size, mode);
    QVERIFY(coverage(image) > 0.1);
    int greenish = 0;
    for (int y = 0; y < size.height(); ++y)
      for (int x = 0; x < size.width(); ++x) {
        const QColor c(image.pixel(x, y));
        if (covered(image, x, y) && c.green() > c.red() / 2) ++greenish;
      }
    QVERIFY2(greenish == 0, qPrintable(QStringLiteral("mode %1: %2 pixels").arg(int(mode)).arg(greenish)));
  }
}

void SplatTest::coarseLevelLeavesNoHoles() {
  const SurfelData data = makeSphere(100000);
  m_renderer.setScene(data);
  QVERIFY(m_renderer.levels().ends.size() >= 3);
  QVERIFY(m_renderer.levels().ends[0] < 20000);
  const QSize size(400, 300);
  const Camera camera = fittedCamera(data, size, ViewPreset::Front);
  const QImage full = m_renderer.render(camera, size, SplatMode::Exact);
  for (SplatMode mode : {SplatMode::Fast, SplatMode::Exact, SplatMode::Blended}) {
    const QImage coarse = m_renderer.render(camera, size, mode, 0);
    // Inside the silhouette of the full model (3 pixels in from its edge) every pixel is
    // covered at the coarsest level too.
    int holes = 0;
    for (int y = 3; y + 3 < size.height(); ++y)
      for (int x = 3; x + 3 < size.width(); ++x) {
        bool inside = true;
        for (int d = -3; d <= 3 && inside; ++d)
          inside = covered(full, x + d, y) && covered(full, x, y + d);
        if (inside && !covered(coarse, x, y)) ++holes;
      }
    QVERIFY2(holes == 0, qPrintable(QStringLiteral("mode %1: %2 holes").arg(int(mode)).arg(holes)));
    // The bigger splats widen the silhouette only a little (the coarsest level most).
    QVERIFY2(coverage(coarse) < 1.2 * coverage(full),
             qPrintable(QStringLiteral("%1 vs %2").arg(coverage(coarse)).arg(coverage(full))));
  }
}

void SplatTest::imagesAreUpright() {
  // Red above the equator (y > 0, up in the front view), blue below.
  SurfelData data = makeSphere(20000);
  for (std::size_t i = 0; i < data.size(); ++i)
    data.colors[i] = data.position(i).y() > 0.0f ? Rgb{230, 20, 20} : Rgb{20, 20, 230};
  const QSize size(320, 240);
  const Camera camera = show(data, size, ViewPreset::Front);
  const QPointF top = *camera.project(QVector3D(0.0f, 0.6f, 0.8f));
  const QPointF bottom = *camera.project(QVector3D(0.0f, -0.6f, 0.8f));
  QVERIFY(top.y() < bottom.y()); // pixel rows run down
  for (SplatMode mode : {SplatMode::Blended, SplatMode::Exact, SplatMode::Fast}) {
    const QImage image = m_renderer.render(camera, size, mode);
    const QColor up(image.pixel(top.toPoint())), down(image.pixel(bottom.toPoint()));
    QVERIFY2(up.red() > 3 * up.blue(), qPrintable(QStringLiteral("mode %1 top %2").arg(int(mode)).arg(up.name())));
    QVERIFY2(down.blue() > 3 * down.red(),
             qPrintable(QStringLiteral("mode %1 bottom %2").arg(int(mode)).arg(down.name())));
  }
}

void SplatTest::largeSplatsKeepTheirSize() {
  // One disc facing the camera, projected about 310 pixels wide: beyond llvmpipe's
  // point-size limit of 255, which clamps a point sprite into a smaller square.
  SurfelData data;
  data.cloud.positions = {levelset::Vec3(0, 0, 0)};
  data.cloud.normals = {levelset::Vec3(0, 0, 1)};
  data.cloud.radii = {1.0};
  data.colors = {Rgb{200, 200, 200}};
  m_renderer.setScene(data);
  const QSize size(800, 600);
  Camera camera;
  camera.setViewportSize(size);
  camera.setPreset(ViewPreset::Front);
  camera.fit(QVector3D(-1, -1, -1), QVector3D(1, 1, 1));
  const double pixelScale = 0.5 * size.height() / std::tan(qDegreesToRadians(camera.fieldOfViewY()) * 0.5);
  for (const float scale : {1.0f, 0.5f}) {
    SplatStyle style;
    style.radiusScale = scale;
    const double radius = scale * pixelScale / camera.distance(); // the disc's radius on screen
    if (scale == 1.0f) QVERIFY2(2.0 * radius > 255.0, qPrintable(QString::number(radius)));
    for (SplatMode mode : {SplatMode::Exact, SplatMode::Blended, SplatMode::Fast}) {
      const double area = coverage(m_renderer.render(camera, size, mode, -1, style)) * size.width() * size.height();
      const double expected = mode == SplatMode::Fast ? 4.0 * radius * radius : M_PI * radius * radius;
      QVERIFY2(std::abs(area - expected) < 0.03 * expected,
               qPrintable(QStringLiteral("scale %1 mode %2: %3 pixels, %4 expected")
                              .arg(scale).arg(int(mode)).arg(area).arg(expected)));
    }
  }
}

Camera SplatTest::show(const SurfelData& data, const QSize& size, ViewPreset preset) {
  m_renderer.setScene(data);
  return fittedCamera(data, size, preset);
}

Camera SplatTest::showUniformSphere(const Rgb& colour, const QSize& size) {
  SurfelData data = makeSphere(20000);
  std::fill(data.colors.begin(), data.colors.end(), colour);
  return show(data, size, ViewPreset::Front);
}

void SplatTest::lightingNeverSaturates() {
  // A white sphere under the head light: bright, but no pixel clips to white.
  const QSize size(320, 240);
  const Camera camera = showUniformSphere({255, 255, 255}, size);
  for (SplatMode mode : {SplatMode::Blended, SplatMode::Exact, SplatMode::Fast}) {
    const QImage image = m_renderer.render(camera, size, mode);
    int clipped = 0, brightest = 0;
    for (int y = 0; y < size.height(); ++y)
      for (int x = 0; x < size.width(); ++x) {
        const QColor c(image.pixel(x, y));
        clipped += c.red() == 255 || c.green() == 255 || c.blue() == 255;
        brightest = std::max(brightest, c.red());
      }
    QVERIFY2(clipped == 0, qPrintable(QStringLiteral("mode %1: %2 clipped").arg(int(mode)).arg(clipped)));
    QVERIFY2(brightest > 220, qPrintable(QString::number(brightest)));
  }
}

void SplatTest::unlitSplatsShowTheStoredColours() {
  const QSize size(320, 240);
  const Camera camera = showUniformSphere({200, 120, 40}, size);
  SplatStyle unlit;
  unlit.lighting = false;
  for (SplatMode mode : {SplatMode::Blended, SplatMode::Exact, SplatMode::Fast}) {
    const QImage image = m_renderer.render(camera, size, mode, -1, unlit);
    const int covered = int(std::lround(coverage(image) * size.width() * size.height()));
    QVERIFY(covered > 1000);
    QCOMPARE(pixelsNear(image, QColor(200, 120, 40), 1), covered);
    // Lit, most of it is darker than the stored colour.
    const QImage lit = m_renderer.render(camera, size, mode);
    QVERIFY(pixelsNear(lit, QColor(200, 120, 40), 1) < covered / 2);
  }
}

void SplatTest::frameInStepsEqualsTheWholeFrame() {
  SurfelData data = readSurfelFile(kStarSfl);
  std::mt19937 random(11);
  std::uniform_int_distribution<int> channel(40, 255);
  for (Rgb& c : data.colors) c = {std::uint8_t(channel(random)), std::uint8_t(channel(random)), 90};
  const QSize size(320, 240);
  const Camera camera = show(data, size, ViewPreset::Left);
  for (SplatMode mode : {SplatMode::Blended, SplatMode::Exact, SplatMode::Fast}) {
    const QImage whole = m_renderer.render(camera, size, mode);
    QVERIFY(coverage(whole) > 0.05);
    QVERIFY2(m_renderer.render(camera, size, mode, -1, {}, 997) == whole, qPrintable(QString::number(int(mode))));
  }
}

void SplatTest::texturedSplatsShowTheTexture() {
  // 5 x 5 big grey splats on the plane z = 0 with (u, v) = ((x + 1) / 2, (1 - y) / 2): the
  // numbered grid (16 x 8 cells, black lines) spans the lattice, about three cells a splat.
  SurfelData data;
  for (int j = -2; j <= 2; ++j)
    for (int i = -2; i <= 2; ++i) {
      const double x = 0.4 * i, y = 0.4 * j;
      data.cloud.positions.emplace_back(x, y, 0.0);
      data.cloud.normals.emplace_back(0.0, 0.0, 1.0);
      data.cloud.radii.push_back(0.3);
      data.colors.push_back({128, 128, 128});
      data.uvs.emplace_back(float((x + 1.0) / 2.0), float((1.0 - y) / 2.0));
    }
  const QString grid = QStringLiteral(SURFELTEX_DATA_DIR) + QStringLiteral("/textures/uv_grid_numbered.png");
  data.textureImages[0] = grid;
  const QSize size(400, 400);
  const Camera camera = show(data, size, ViewPreset::Front);
  QVERIFY(m_renderer.hasTexturing());
  SplatStyle unlit;
  unlit.lighting = false;
  const QImage textured = m_renderer.render(camera, size, SplatMode::Textured, -1, unlit);
  const QImage blended = m_renderer.render(camera, size, SplatMode::Blended, -1, unlit);
  // What the pixel should show: the texture where its ray meets the plane, the image scaled
  // to about its size on screen (the MIP level a pixel reads).
  const std::optional<QPointF> left = camera.project(QVector3D(-1, 0, 0)), right = camera.project(QVector3D(1, 0, 0));
  QVERIFY(left && right);
  const double screenWidth = right->x() - left->x(); // pixels across u = 0..1
  const QImage texture = QImage(grid).scaled(int(screenWidth), int(screenWidth / 2), Qt::IgnoreAspectRatio,
                                             Qt::SmoothTransformation);
  double texturedError = 0.0, blendedError = 0.0;
  int count = 0;
  for (int y = 0; y < size.height(); ++y)
    for (int x = 0; x < size.width(); ++x) {
      const Ray ray = camera.rayThrough(QPointF(x + 0.5, y + 0.5));
      const QVector3D hit = ray.origin - ray.direction * (ray.origin.z() / ray.direction.z());
      if (std::abs(hit.x()) > 0.8f || std::abs(hit.y()) > 0.8f) continue; // inside the lattice
      const int tx = std::clamp(int((hit.x() + 1.0f) / 2.0f * float(texture.width())), 0, texture.width() - 1);
      const int ty = std::clamp(int((1.0f - hit.y()) / 2.0f * float(texture.height())), 0, texture.height() - 1);
      const int expected = qGray(texture.pixel(tx, ty));
      texturedError += std::abs(qGray(textured.pixel(x, y)) - expected);
      blendedError += std::abs(qGray(blended.pixel(x, y)) - expected);
      ++count;
    }
  QVERIFY(count > 10000);
  texturedError /= count;
  blendedError /= count;
  qInfo("mean |grey difference| to the texture: textured %.1f, blended %.1f", texturedError, blendedError);
  QVERIFY2(texturedError < 0.4 * blendedError,
           qPrintable(QStringLiteral("textured %1, blended %2").arg(texturedError).arg(blendedError)));
  // The grid lines inside the splats: far more high-frequency detail than one colour a splat.
  QVERIFY(laplacianEnergy(textured, textured) > 20.0 * laplacianEnergy(blended, blended) + 1.0);
  // Without an image the mode draws as Blended.
  data.textureImages[0].clear();
  m_renderer.setScene(data);
  QVERIFY(!m_renderer.hasTexturing());
  QCOMPARE(m_renderer.render(camera, size, SplatMode::Textured, -1, unlit), blended);
}

int main(int argc, char** argv) {
  setDefaultSurfaceFormat();
  QGuiApplication app(argc, argv);
  SplatTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "splat_test.moc"
