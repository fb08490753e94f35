// Splat rendering: the level-of-detail order (spatially even prefixes), the frame budget
// that picks a level, and the three splat modes rendered off screen: blending smooths
// without letting hidden surfaces through, a coarse level leaves no holes.
#include "offscreenrenderer.h"
#include "splatlod.h"
#include "surfelio.h"

#include <QGuiApplication>
#include <QtTest>

#include <algorithm>
#include <cmath>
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

private:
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
        nearest = std::min(nearest, (data.positions[std::size_t(i)] -
                                     data.positions[levels.order[std::size_t(k)]]).lengthSquared());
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
  m_renderer.setScene(data);
  const QSize size(400, 300);
  const Camera camera = fittedCamera(data, size, ViewPreset::Front);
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
    outer.positions.push_back(0.6f * inner.positions[i]);
    outer.normals.push_back(inner.normals[i]);
    outer.radii.push_back(0.6f * inner.radii[i]);
    outer.colors.push_back({20, 230, 20});
  }
  m_renderer.setScene(outer);
  const QSize size(320, 240);
  const Camera camera = fittedCamera(outer, size, ViewPreset::Front);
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

int main(int argc, char** argv) {
  setDefaultSurfaceFormat();
  QGuiApplication app(argc, argv);
  SplatTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "splat_test.moc"
