// GUI tests of the host viewer: loading, camera (zoom to a point, never into the surface),
// picking (the index against the brute-force pick), off-screen rendering, plug-in loading
// (also of a broken plug-in file), snapshots and screenshots upright, saving (Save As
// never proposes the input, Save asks before overwriting it), status texts, view settings,
// and the program's command line.
#include "modal_dialogs.h"
#include "camera.h"
#include "mainwindow.h"
#include "offscreenrenderer.h"
#include "picking.h"
#include "pluginmanager.h"
#include "surfelio.h"
#include "viewerwidget.h"

#include "levelset/base/error.h"

#include <QAction>
#include <QApplication>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTimer>
#include <QtMath>
#include <QtTest>

#include <functional>
#include <random>

using namespace surfeltex;

namespace {

const QString kDataDir = QStringLiteral(SURFELTEX_DATA_DIR);
const QString kStarSfl = kDataDir + QStringLiteral("/models/star.sfl");
const QString kStarXyzn = kDataDir + QStringLiteral("/models/star.xyzn");
const QColor kBackground(40, 44, 52);

/// Fraction of pixels that differ from the background colour.
double coverage(const QImage& image) {
  qint64 covered = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x)
      if (QColor(image.pixel(x, y)) != kBackground) ++covered;
  return double(covered) / double(image.width() * image.height());
}

/// Surfels visible from the front camera whose click picks them (front-facing, unoccluded).
QVector<int> visibleSurfels(const SurfelData& data, const Camera& camera, int want) {
  QVector<int> result;
  for (int i = 0; i < int(data.size()) && result.size() < want; i += 37) {
    if (data.normal(std::size_t(i)).z() < 0.6f) continue;
    const auto p = camera.project(data.position(std::size_t(i)));
    if (p && pickSurfel(data, camera.rayThrough(*p)) == i) result << i;
  }
  return result;
}

/// A sphere, red above the equator (y > 0, up in the front view), blue below.
SurfelData redTopSphere(int count) {
  SurfelData data = makeSphere(count);
  for (std::size_t i = 0; i < data.size(); ++i)
    data.colors[i] = data.position(i).y() > 0.0f ? Rgb{230, 20, 20} : Rgb{20, 20, 230};
  data.hasColors = true;
  return data;
}

/// Checks that `image` (of a front view of redTopSphere, fitted) shows red above, blue below.
bool upright(const QImage& image) {
  const QColor top(image.pixel(image.width() / 2, image.height() * 2 / 5));
  const QColor bottom(image.pixel(image.width() / 2, image.height() * 3 / 5));
  return top.red() > 3 * top.blue() && bottom.blue() > 3 * bottom.red();
}

/// Shows `data` in `window` on screen; false if the window is not exposed.
bool show(MainWindow& window, const SurfelData& data, const QSize& size) {
  window.scene()->setData(data, QString());
  window.resize(size);
  window.show();
  return QTest::qWaitForWindowExposed(&window);
}

bool writeBytes(const QString& path, const QByteArray& bytes) {
  QFile file(path);
  return file.open(QIODevice::WriteOnly) && file.write(bytes) == bytes.size();
}

QByteArray fileBytes(const QString& path) {
  QFile file(path);
  return file.open(QIODevice::ReadOnly) ? file.readAll() : QByteArray();
}

} // namespace

class ViewerTest : public QObject {
  Q_OBJECT
private slots:
  void readsSflAndXyznAlike();
  void rejectsMalformedXyzn();
  void sflRoundTripKeepsColours();
  void cameraProjectsAndUnprojects();
  void cameraZoomsAboutAPointAndStopsAtTheSurface();
  void pickFindsTheSurfelUnderItsCentre();
  void pickMissesBackground();
  void pickerMatchesTheBruteForcePick();
  void offscreenRenderShowsTheModel_data();
  void offscreenRenderShowsTheModel();
  void brokenPluginIsReportedNotFatal();
  void mainWindowOpensAndPicksWithAClick();
  void viewDrawsALevelOfDetailWhileDragging();
  void wheelZoomsToTheCursorAndStaysOutsideTheModel();
  void snapshotIsUprightAndErrorsSayWhere();
  void viewSettingsChangeTheFrame();
  void saveAsNeverProposesTheInputAndSaveAsksBeforeOverwritingIt();
  void statusFollowsTheLastOpen();
  void commandLineScreenshotIsUpright();
  void commandLineScreenshotAndListPlugins();
  void commandLineBenchmarkWindowPrintsItsFigures();
  void commandLineErrors();
};

void ViewerTest::readsSflAndXyznAlike() {
  const SurfelData sfl = readSurfelFile(kStarSfl);
  const SurfelData xyzn = readSurfelFile(kStarXyzn);
  QCOMPARE(int(sfl.size()), 12290);
  QCOMPARE(sfl.size(), xyzn.size());
  QVERIFY(sfl.source != nullptr);
  QVERIFY(xyzn.source == nullptr);
  for (std::size_t i = 0; i < sfl.size(); i += 101) {
    QVERIFY((sfl.position(i) - xyzn.position(i)).length() < 1e-5f);
    QVERIFY(QVector3D::dotProduct(sfl.normal(i), xyzn.normal(i)) > 0.999f);
    QVERIFY(std::abs(sfl.radius(i) - xyzn.radius(i)) < 1e-5f);
  }
  SurfelScene scene;
  scene.setData(sfl, kStarSfl);
  QCOMPARE(scene.surfelCount(), 12290);
  QVERIFY(std::abs(scene.boundsMin().x() + 0.5f) < 1e-4f);
  QVERIFY(std::abs(scene.boundsMax().z() - 0.5f) < 1e-4f);
}

void ViewerTest::rejectsMalformedXyzn() {
  QTemporaryDir dir;
  const QString path = dir.filePath(QStringLiteral("bad.xyzn"));
  QVERIFY(writeBytes(path, "0 0 0 0 0 1 0.1\n1 2 3 oops\n"));
  try {
    (void)readSurfelFile(path);
    QFAIL("malformed xyzn was accepted");
  } catch (const levelset::Error& e) {
    QVERIFY(QString::fromUtf8(e.what()).contains(QStringLiteral("bad.xyzn: line 2: ")));
  }
  QVERIFY_EXCEPTION_THROWN((void)readSurfelFile(dir.filePath(QStringLiteral("missing.sfl"))), levelset::Error);
}

void ViewerTest::sflRoundTripKeepsColours() {
  QTemporaryDir dir;
  SurfelData data = readSurfelFile(kStarXyzn);
  for (std::size_t i = 0; i < data.size(); ++i)
    data.colors[i] = {std::uint8_t(i % 256), std::uint8_t((i / 7) % 256), 17};
  data.hasColors = true;
  const QString path = dir.filePath(QStringLiteral("colours.sfl"));
  writeSurfelFile(path, data);
  const SurfelData back = readSurfelFile(path);
  QCOMPARE(back.size(), data.size());
  QVERIFY(back.hasColors);
  QVERIFY(back.colors == data.colors);
  for (std::size_t i = 0; i < data.size(); ++i) QCOMPARE(back.position(i), data.position(i));
}

void ViewerTest::cameraProjectsAndUnprojects() {
  Camera camera;
  camera.setViewportSize(QSize(640, 480));
  camera.setPreset(ViewPreset::Front);
  camera.fit(QVector3D(-1, -1, -1), QVector3D(1, 1, 1));
  const auto centre = camera.project(QVector3D(0, 0, 0));
  QVERIFY(centre);
  QVERIFY(std::abs(centre->x() - 320) < 1e-3 && std::abs(centre->y() - 240) < 1e-3);
  // +x is to the right and +y up in the front view
  QVERIFY(camera.project(QVector3D(0.5f, 0, 0))->x() > 320);
  QVERIFY(camera.project(QVector3D(0, 0.5f, 0))->y() < 240);
  // The ray through a point's projection passes through the point.
  const QVector3D p(0.3f, -0.2f, 0.4f);
  const Ray ray = camera.rayThrough(*camera.project(p));
  const QVector3D toP = p - ray.origin;
  const QVector3D closest = ray.origin + QVector3D::dotProduct(toP, ray.direction) * ray.direction;
  QVERIFY((closest - p).length() < 1e-4f);
  // Views: the right view looks from +x, the top view from +y.
  camera.setPreset(ViewPreset::Right);
  QVERIFY(camera.eye().x() > 1.0f);
  camera.setPreset(ViewPreset::Top);
  QVERIFY(camera.eye().y() > 1.0f);
  const float before = camera.distance();
  camera.zoom(0.5f);
  QVERIFY(std::abs(camera.distance() - 0.5f * before) < 1e-4f);
}

void ViewerTest::cameraZoomsAboutAPointAndStopsAtTheSurface() {
  Camera camera;
  camera.setViewportSize(QSize(640, 480));
  camera.setPreset(ViewPreset::Front);
  camera.fit(QVector3D(-1, -1, -1), QVector3D(1, 1, 1));
  // The near plane lies in front of the whole scene, the far plane behind it.
  QVERIFY(camera.nearPlane() > 0.0f && camera.nearPlane() < camera.distance() - std::sqrt(3.0f));
  QVERIFY(camera.farPlane() > camera.distance() + std::sqrt(3.0f));
  // Zooming about a point keeps it under the same pixel and halves the eye's distance to it.
  const QVector3D p(0.3f, 0.2f, 0.5f);
  const QPointF before = *camera.project(p);
  const float distance = (p - camera.eye()).length();
  camera.zoomAbout(p, 0.5f);
  QVERIFY(QLineF(*camera.project(p), before).length() < 1e-2);
  QVERIFY(std::abs((p - camera.eye()).length() - 0.5f * distance) < 1e-4f);
  // Zooming in on a surface at p stops at the minimum surface distance, in front of it
  // and of the near plane.
  camera.setMinimumSurfaceDistance(0.1f);
  for (int k = 0; k < 60; ++k) camera.zoomAbout(p, 0.5f, (p - camera.eye()).length());
  QVERIFY(std::abs((p - camera.eye()).length() - 0.1f) < 1e-3f);
  QVERIFY(QLineF(*camera.project(p), before).length() < 0.5);
  QVERIFY(camera.nearPlane() > 0.0f && camera.nearPlane() < 0.1f);
  camera.zoomAbout(p, 2.0f, 0.1f); // zooming out is never stopped
  QVERIFY(std::abs((p - camera.eye()).length() - 0.2f) < 1e-3f);
  // Centring on a point pans (the view direction stays) and makes it the target.
  const QVector3D forward = camera.forward();
  const QVector3D q(-0.2f, 0.1f, 0.4f);
  camera.centreOn(q);
  QVERIFY(QLineF(*camera.project(q), QPointF(320, 240)).length() < 1e-2);
  QVERIFY((camera.target() - q).length() < 1e-6f);
  QVERIFY((camera.forward() - forward).length() < 1e-6f);
}

void ViewerTest::pickerMatchesTheBruteForcePick() {
  for (const SurfelData& data : {readSurfelFile(kStarSfl), makeSphere(20000)}) {
    SurfelPicker picker;
    picker.build(data);
    SurfelScene scene;
    scene.setData(data, QString());
    const QVector3D centre = 0.5f * (scene.boundsMin() + scene.boundsMax());
    const float radius = 0.5f * (scene.boundsMax() - scene.boundsMin()).length();
    std::mt19937 random(3);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::uniform_int_distribution<int> surfel(0, int(data.size()) - 1);
    int hits = 0, misses = 0;
    for (int k = 0; k < 400; ++k) {
      const QVector3D origin = centre + 3.0f * radius * QVector3D(unit(random), unit(random), unit(random)).normalized();
      // Half the rays aim at a surfel, half anywhere in the bounding sphere.
      const QVector3D aim = k % 2 ? data.position(std::size_t(surfel(random)))
                                  : centre + radius * QVector3D(unit(random), unit(random), unit(random));
      const Ray ray{origin, (aim - origin).normalized()};
      const PickHit expected = pickSurfelHit(data, ray);
      const PickHit got = picker.pick(ray);
      QCOMPARE(got.surfel, expected.surfel);
      if (expected.surfel >= 0) QCOMPARE(got.distance, expected.distance);
      (expected.surfel >= 0 ? hits : misses) += 1;
    }
    QVERIFY2(hits > 150 && misses > 20, qPrintable(QStringLiteral("%1 hits, %2 misses").arg(hits).arg(misses)));
  }
}

void ViewerTest::pickFindsTheSurfelUnderItsCentre() {
  const SurfelData data = readSurfelFile(kStarSfl);
  Camera camera;
  camera.setViewportSize(QSize(800, 600));
  camera.setPreset(ViewPreset::Front);
  SurfelScene scene;
  scene.setData(data, kStarSfl);
  camera.fit(scene.boundsMin(), scene.boundsMax());
  // The tip of the front spike (largest z) faces the camera and is visible.
  std::size_t tip = 0;
  for (std::size_t i = 0; i < data.size(); ++i)
    if (data.position(i).z() > data.position(tip).z()) tip = i;
  QCOMPARE(pickSurfel(data, camera.rayThrough(*camera.project(data.position(tip)))), int(tip));
  QVERIFY(visibleSurfels(data, camera, 10).size() >= 10);
}

void ViewerTest::pickMissesBackground() {
  const SurfelData data = readSurfelFile(kStarSfl);
  Camera camera;
  camera.setViewportSize(QSize(800, 600));
  camera.setPreset(ViewPreset::Front);
  camera.fit(QVector3D(-0.5f, -0.5f, -0.5f), QVector3D(0.5f, 0.5f, 0.5f));
  QCOMPARE(pickSurfel(data, camera.rayThrough(QPointF(5, 5))), -1);
}

void ViewerTest::offscreenRenderShowsTheModel_data() {
  QTest::addColumn<QString>("view");
  for (const char* view : {"front", "back", "left", "right", "top", "bottom"}) QTest::newRow(view) << view;
}

void ViewerTest::offscreenRenderShowsTheModel() {
  QFETCH(QString, view);
  SurfelScene scene;
  scene.setData(readSurfelFile(kStarSfl), kStarSfl);
  OffscreenRenderer renderer;
  QString error;
  QVERIFY2(renderer.initialize(&error), qPrintable(error));
  renderer.setScene(scene.data());
  Camera camera;
  camera.setViewportSize(QSize(400, 300));
  camera.setView(levelset::parse_view(view.toStdString()));
  camera.fit(scene.boundsMin(), scene.boundsMax());
  const QImage image = renderer.render(camera, QSize(400, 300));
  QCOMPARE(image.size(), QSize(400, 300));
  const double covered = coverage(image);
  QVERIFY2(covered > 0.05 && covered < 0.8, qPrintable(QString::number(covered)));
  // Centred: the model's pixels balance around the image centre.
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x)
      if (QColor(image.pixel(x, y)) != kBackground) sx += x, sy += y, n += 1;
  QVERIFY(std::abs(sx / n - 200) < 20 && std::abs(sy / n - 150) < 20);
  // Recolouring changes the picture.
  SurfelData red = scene.data();
  for (Rgb& c : red.colors) c = {230, 20, 20};
  renderer.updateColors(red);
  const QImage recoloured = renderer.render(camera, QSize(400, 300));
  const QColor centre(recoloured.pixel(200, 150));
  QVERIFY2(centre.red() > 2 * centre.green(), qPrintable(centre.name()));
}

void ViewerTest::brokenPluginIsReportedNotFatal() {
  QTemporaryDir dir;
  QFile broken(dir.filePath(QStringLiteral("libbroken_tool.so")));
  QVERIFY(broken.open(QIODevice::WriteOnly));
  broken.write("this is not a shared library\n");
  broken.close();
  PluginManager manager;
  QStringList dirs{dir.path()};
  dirs << QStringLiteral(SURFELTEX_PLUGIN_DIR);
  manager.loadFrom(dirs);
  const PluginRecord* brokenRecord = nullptr;
  for (const PluginRecord& r : manager.records())
    if (r.filePath.endsWith(QLatin1String("libbroken_tool.so"))) brokenRecord = &r;
  QVERIFY(brokenRecord != nullptr);
  QVERIFY(!brokenRecord->loaded);
  QVERIFY(!brokenRecord->error.isEmpty());
  QVERIFY(manager.report().join('\n').contains(QStringLiteral("failed")));
  QCOMPARE(int(manager.tools().size()), 1);
  // The main window survives it too.
  MainWindow window;
  window.loadPlugins(dirs);
  QVERIFY(window.openFile(kStarSfl, true));
}

void ViewerTest::mainWindowOpensAndPicksWithAClick() {
  MainWindow window;
  QVERIFY(window.openFile(kStarSfl, true));
  window.resize(900, 700);
  window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&window));
  ViewerWidget* view = window.view();
  QVERIFY2(view->glError().isEmpty(), qPrintable(view->glError()));
  QCOMPARE(window.scene()->surfelCount(), 12290);
  QVERIFY(window.recentFiles().value(0).endsWith(QLatin1String("star.sfl")));
  view->setViewPreset(ViewPreset::Front);
  const QVector<int> targets = visibleSurfels(window.scene()->data(), view->camera(), 3);
  QVERIFY(targets.size() == 3);
  QSignalSpy picked(view, &ViewerWidget::surfelPicked);
  for (int target : targets) {
    QPointF p;
    QVERIFY(window.projectToView(window.scene()->data().position(std::size_t(target)), &p));
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, p.toPoint());
    QCOMPARE(view->pickedSurfel(), window.pickSurfel(QPointF(p.toPoint())));
  }
  QCOMPARE(picked.count(), 3);
  // Orbit with a drag changes the camera; fit brings the target back to the centre.
  const QQuaternion before = view->camera().rotation();
  QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, QPoint(20, 20));
  for (int k = 1; k <= 5; ++k) {
    QMouseEvent move(QEvent::MouseMove, QPointF(20 + 10 * k, 20), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(view, &move);
  }
  QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, QPoint(70, 20));
  QVERIFY(!qFuzzyCompare(before, view->camera().rotation()));
  // Save as xyzn and open it again.
  QTemporaryDir dir;
  const QString out = dir.filePath(QStringLiteral("star_copy.xyzn"));
  QVERIFY2(window.saveFile(out, true), qPrintable(window.lastError()));
  QVERIFY(window.openFile(out, true));
  QCOMPARE(window.scene()->surfelCount(), 12290);
}

void ViewerTest::viewDrawsALevelOfDetailWhileDragging() {
  MainWindow window;
  QVERIFY(show(window, makeSphere(50000), QSize(640, 480)));
  ViewerWidget* view = window.view();
  QVERIFY2(view->glError().isEmpty(), qPrintable(view->glError()));
  view->setFrameBudget(1e-9); // no full frame fits: dragging must draw the coarsest level
  QTRY_VERIFY(view->lastSplatCount() == 50000);
  QCOMPARE(view->lastMode(), SplatMode::Blended);
  QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, QPoint(100, 100));
  for (int k = 1; k <= 4; ++k) {
    QMouseEvent move(QEvent::MouseMove, QPointF(100 + 8 * k, 100), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(view, &move);
    QTest::qWait(20);
  }
  QTRY_VERIFY(view->lastMode() == SplatMode::Fast);
  QVERIFY2(view->lastSplatCount() > 1000 && view->lastSplatCount() < 20000,
           qPrintable(QString::number(view->lastSplatCount())));
  QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, QPoint(132, 100));
  // A moment after the view stops, the whole model is drawn again.
  QTRY_VERIFY(view->lastMode() == SplatMode::Blended);
  QCOMPARE(view->lastSplatCount(), 50000);
  view->setBlending(false);
  QTRY_VERIFY(view->lastMode() == SplatMode::Exact);
  QCOMPARE(view->lastSplatCount(), 50000);
}

void ViewerTest::wheelZoomsToTheCursorAndStaysOutsideTheModel() {
  MainWindow window;
  QVERIFY(show(window, makeSphere(20000), QSize(800, 600)));
  ViewerWidget* view = window.view();
  view->setViewPreset(ViewPreset::Front);
  // A point of the unit sphere off the view's centre, under the cursor.
  const QVector3D aim = QVector3D(0.45f, 0.3f, 1.0f).normalized();
  const QPoint cursor = view->camera().project(aim)->toPoint();
  const Ray ray = view->camera().rayThrough(cursor);
  const QVector3D surfacePoint = ray.origin + pickSurfelHit(window.scene()->data(), ray).distance * ray.direction;
  const float minimum = view->camera().minimumSurfaceDistance();
  QVERIFY(minimum > 0.0f && minimum < 0.2f); // a few splat radii
  for (int k = 0; k < 80; ++k) {
    QWheelEvent wheel(QPointF(cursor), QPointF(view->mapToGlobal(cursor)), QPoint(), QPoint(0, 120),
                      Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(view, &wheel);
    // Never inside the sphere: the minimum holds along the cursor's ray, which meets the
    // sphere at an angle, so the eye's nearest distance to it is a little less.
    QVERIFY2(view->camera().eye().length() >= 1.0f + 0.5f * minimum,
             qPrintable(QString::number(view->camera().eye().length())));
  }
  // It got there: the point it zoomed to is under the cursor, at the minimum distance.
  const float eyeToSurface = (surfacePoint - view->camera().eye()).length();
  QVERIFY2(eyeToSurface < 1.5f * minimum, qPrintable(QStringLiteral("%1 vs %2").arg(eyeToSurface).arg(minimum)));
  QVERIFY(QLineF(*view->camera().project(surfacePoint), QPointF(cursor)).length() < 2.0);
  // And the view shows the surface, not an empty inside.
  const QImage frame = view->grabFrame();
  QVERIFY(!frame.isNull());
  int background = 0;
  for (int y = 0; y < frame.height(); y += 4)
    for (int x = 0; x < frame.width(); x += 4) background += QColor(frame.pixel(x, y)) == kBackground;
  QVERIFY2(background < frame.width() * frame.height() / 16 / 10, qPrintable(QString::number(background)));
}

void ViewerTest::snapshotIsUprightAndErrorsSayWhere() {
  MainWindow window;
  QVERIFY(show(window, redTopSphere(20000), QSize(640, 520)));
  QTemporaryDir dir;
  const QString png = dir.filePath(QStringLiteral("snapshot.png"));
  QVERIFY2(window.saveSnapshot(png, true), qPrintable(window.lastError()));
  const QImage image(png);
  QCOMPARE(image.size(), window.view()->size() * window.view()->devicePixelRatioF());
  QVERIFY(upright(image));
  QVERIFY(window.statusBar()->currentMessage().contains(QStringLiteral("snapshot.png")));
  const QString bad = dir.filePath(QStringLiteral("no/such/folder/snapshot.png"));
  QVERIFY(!window.saveSnapshot(bad, true));
  QVERIFY2(window.lastError().contains(bad), qPrintable(window.lastError()));
}

void ViewerTest::viewSettingsChangeTheFrame() {
  SurfelData data = makeSphere(20000);
  std::fill(data.colors.begin(), data.colors.end(), Rgb{200, 120, 40});
  MainWindow window;
  QVERIFY(show(window, data, QSize(640, 520)));
  ViewerWidget* view = window.view();
  view->setBackground(QColor(10, 90, 30));
  QImage frame = view->grabFrame();
  QCOMPARE(QColor(frame.pixel(2, 2)), QColor(10, 90, 30));
  auto* lighting = window.findChild<QAction*>(QStringLiteral("lightingAction"));
  QVERIFY(lighting && lighting->isChecked());
  const QPoint centre(frame.width() / 2, frame.height() / 2);
  QVERIFY(QColor(frame.pixel(centre)) != QColor(200, 120, 40));
  lighting->trigger();
  QCOMPARE(QColor(view->grabFrame().pixel(centre)), QColor(200, 120, 40)); // unlit: as stored
  lighting->trigger();
  // The frame-rate overlay counts the frames the view shows.
  auto* frameRate = window.findChild<QAction*>(QStringLiteral("frameRateAction"));
  QVERIFY(frameRate);
  frameRate->setChecked(true);
  QVERIFY(view->showsFrameRate());
  QTRY_VERIFY_WITH_TIMEOUT((view->requestFrame(), view->frameRate() > 0.0), 20000);
  frameRate->setChecked(false);
}

void ViewerTest::saveAsNeverProposesTheInputAndSaveAsksBeforeOverwritingIt() {
  QTemporaryDir dir;
  const QString input = dir.filePath(QStringLiteral("star.sfl"));
  QVERIFY(QFile::copy(kStarSfl, input));
  const QByteArray original = fileBytes(input);
  MainWindow window;
  window.resize(800, 600);
  window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&window));
  QApplication::setActiveWindow(&window);
  QVERIFY(window.openFile(input, true));
  QCOMPARE(window.inputPath(), QFileInfo(input).absoluteFilePath());
  const QString proposed = window.proposedSaveAsPath();
  QVERIFY(proposed != window.inputPath());
  QCOMPARE(QFileInfo(proposed).absolutePath(), QFileInfo(input).absolutePath());
  QVERIFY(!QFileInfo::exists(proposed));
  // Ctrl+Shift+S opens the Save As dialog with that name; saving there confirms it.
  QString offered;
  whenModal([&](QWidget* modal) {
    auto* dialog = qobject_cast<QFileDialog*>(modal);
    QVERIFY(dialog);
    offered = dialog->selectedFiles().value(0);
    static_cast<QDialog*>(dialog)->accept(); // QFileDialog::accept is protected
  });
  QTest::keyClick(&window, Qt::Key_S, Qt::ControlModifier | Qt::ShiftModifier);
  QTRY_VERIFY(!offered.isEmpty());
  QCOMPARE(QFileInfo(offered).absoluteFilePath(), proposed);
  QTRY_VERIFY(QFileInfo::exists(proposed));
  QVERIFY2(window.statusBar()->currentMessage().startsWith(QStringLiteral("saved ")),
           qPrintable(window.statusBar()->currentMessage()));
  // Now a name is taken: the next proposal is another new one.
  QVERIFY(window.proposedSaveAsPath() != proposed && window.proposedSaveAsPath() != window.inputPath());
  // Ctrl+S onto the saved copy asks nothing; onto the input it asks, and Cancel keeps it.
  QVERIFY(window.save());
  QVERIFY(window.openFile(input, true));
  whenModal([](QWidget* modal) {
    auto* box = qobject_cast<QMessageBox*>(modal);
    QVERIFY(box && box->objectName() == QStringLiteral("overwriteInputBox"));
    box->button(QMessageBox::Cancel)->click();
  });
  QTest::keyClick(&window, Qt::Key_S, Qt::ControlModifier);
  QCOMPARE(fileBytes(input), original);
  // Overwrite, when chosen, writes it (and is not asked again for that file).
  whenModal([](QWidget* modal) {
    auto* box = qobject_cast<QMessageBox*>(modal);
    QVERIFY(box);
    for (QAbstractButton* button : box->buttons())
      if (box->buttonRole(button) == QMessageBox::DestructiveRole) button->click();
  });
  const QDateTime before = QFileInfo(input).lastModified();
  QTest::qWait(20);
  QVERIFY(window.save());
  QVERIFY(QFileInfo(input).lastModified() >= before);
  QVERIFY(window.save());
  QCOMPARE(readSurfelFile(input).size(), std::size_t(12290));
}

void ViewerTest::statusFollowsTheLastOpen() {
  MainWindow window;
  QTemporaryDir dir;
  const QString bad = dir.filePath(QStringLiteral("bad.sfl"));
  QVERIFY(writeBytes(bad, "not an SFL file at all"));
  QVERIFY(!window.openFile(bad, true));
  QVERIFY2(window.lastError().contains(bad), qPrintable(window.lastError()));
  QVERIFY(window.statusBar()->currentMessage().contains(bad));
  QVERIFY(window.openFile(kStarSfl, true));
  QVERIFY(window.lastError().isEmpty());
  QVERIFY2(window.statusBar()->currentMessage().startsWith(QStringLiteral("opened ")),
           qPrintable(window.statusBar()->currentMessage()));
}

void ViewerTest::commandLineScreenshotIsUpright() {
  QTemporaryDir dir;
  const QString model = dir.filePath(QStringLiteral("red_top.xyzn"));
  writeSurfelFile(model, redTopSphere(8000));
  const QString png = dir.filePath(QStringLiteral("shot.png"));
  for (const char* splats : {"blended", "exact", "fast"}) {
    QProcess process;
    process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                  {model, QStringLiteral("--screenshot"), png, QStringLiteral("--size"),
                   QStringLiteral("320x240"), QStringLiteral("--splats"), QLatin1String(splats)});
    QVERIFY(process.waitForFinished(60000));
    QCOMPARE(process.exitCode(), 0);
    QVERIFY2(upright(QImage(png)), splats);
  }
}

void ViewerTest::commandLineScreenshotAndListPlugins() {
  QTemporaryDir dir;
  const QString png = dir.filePath(QStringLiteral("shot.png"));
  QProcess process;
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {kStarSfl, QStringLiteral("--screenshot"), png, QStringLiteral("--size"),
                 QStringLiteral("320x240"), QStringLiteral("--view"), QStringLiteral("top")});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 0);
  const QImage image(png);
  QCOMPARE(image.size(), QSize(320, 240));
  const double covered = coverage(image);
  QVERIFY2(covered > 0.05 && covered < 0.8, qPrintable(QString::number(covered)));
  // A generated model, fast splats at the coarsest level of detail: still the whole sphere.
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {QStringLiteral("--sphere"), QStringLiteral("40000"), QStringLiteral("--screenshot"),
                 png, QStringLiteral("--size"), QStringLiteral("320x240"), QStringLiteral("--splats"),
                 QStringLiteral("fast"), QStringLiteral("--level"), QStringLiteral("0")});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 0);
  const double sphereCovered = coverage(QImage(png));
  // fitted sphere: a disc of about 0.4 of the image height in radius
  QVERIFY2(sphereCovered > 0.1 && sphereCovered < 0.5, qPrintable(QString::number(sphereCovered)));

  QFile broken(dir.filePath(QStringLiteral("libbroken_tool.so")));
  QVERIFY(broken.open(QIODevice::WriteOnly));
  broken.write("garbage");
  broken.close();
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {QStringLiteral("--list-plugins"), QStringLiteral("--plugin-dir"), dir.path()});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 0);
  const QString out = QString::fromUtf8(process.readAllStandardOutput());
  QVERIFY2(out.contains(QStringLiteral("failed  libbroken_tool.so")), qPrintable(out));
  QVERIFY2(out.contains(QStringLiteral("loaded  Texture Mapping")), qPrintable(out));
}

void ViewerTest::commandLineBenchmarkWindowPrintsItsFigures() {
  // What scripts/viewer-benchmark.sh reads: one key=value line (figures not judged here).
  QProcess process;
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {QStringLiteral("--sphere"), QStringLiteral("10000"), QStringLiteral("--size"),
                 QStringLiteral("480x360"), QStringLiteral("--benchmark-window"), QStringLiteral("--drag-seconds"),
                 QStringLiteral("1")});
  QVERIFY(process.waitForFinished(120000));
  QCOMPARE(process.exitCode(), 0);
  const QString out = QString::fromUtf8(process.readAllStandardOutput());
  const QRegularExpressionMatch line =
      QRegularExpression(QStringLiteral("^benchmark-window fps=([0-9.]+) splats=([0-9]+) full_ms=([0-9]+) "
                                        "stall_ms=([0-9]+) load_before=\\S* load_after=\\S*$"),
                         QRegularExpression::MultilineOption)
          .match(out);
  QVERIFY2(line.hasMatch(), qPrintable(out));
  QVERIFY(line.captured(1).toDouble() > 0.0);
  QCOMPARE(line.captured(2).toInt(), 10000); // one level of detail: drawn whole while dragging
}

void ViewerTest::commandLineErrors() {
  const QString never = QDir(QDir::tempPath()).filePath(QStringLiteral("surfeltex_viewer_never_written.png"));
  QFile::remove(never);
  QProcess process;
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {QStringLiteral("/nonexistent/model.sfl"), QStringLiteral("--screenshot"),
                 never});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 1);
  QVERIFY(QString::fromUtf8(process.readAllStandardError()).contains(QStringLiteral("surfeltex-viewer: error:")));
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {kStarSfl, QStringLiteral("--screenshot"), never,
                 QStringLiteral("--size"), QStringLiteral("huge")});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 2);
  process.start(QStringLiteral(SURFELTEX_VIEWER_EXE),
                {kStarSfl, QStringLiteral("--screenshot"), never,
                 QStringLiteral("--view"), QStringLiteral("sideways")});
  QVERIFY(process.waitForFinished(60000));
  QCOMPARE(process.exitCode(), 2);
  const QStringList usageErrors[] = {
      {kStarSfl, QStringLiteral("--screenshot"), never,
       QStringLiteral("--splats"), QStringLiteral("pretty")},
      {kStarSfl, QStringLiteral("--sphere"), QStringLiteral("100"), QStringLiteral("--screenshot"),
       never},
      {QStringLiteral("--sphere"), QStringLiteral("0"), QStringLiteral("--screenshot"),
       never},
      {kStarSfl, QStringLiteral("--screenshot"), never,
       QStringLiteral("--level"), QStringLiteral("-3")}};
  for (const QStringList& arguments : usageErrors) {
    process.start(QStringLiteral(SURFELTEX_VIEWER_EXE), arguments);
    QVERIFY(process.waitForFinished(60000));
    QVERIFY2(process.exitCode() == 2, qPrintable(arguments.join(' ')));
  }
  QVERIFY(!QFile::exists(never));
}

int main(int argc, char** argv) {
  setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  QStandardPaths::setTestModeEnabled(true);
  QCoreApplication::setOrganizationName(QStringLiteral("surfeltex-tests"));
  QCoreApplication::setApplicationName(QStringLiteral("viewer_test"));
  app.setProperty("surfeltexNoPrompt", true);
  ViewerTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "viewer_test.moc"
