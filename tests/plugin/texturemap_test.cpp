// GUI tests of the texture-mapping plug-in, loaded with QPluginLoader into the main window:
// the mode switch (Navigate / Place anchors), placing only once the model is
// parameterized, clicks on the model add anchors, dragging a marker over the model moves
// it to another surfel, hidden markers are neither drawn nor picked, clicks / drags on the
// texture view set (u, v), undo/redo, parameterization in a worker (and its
// cancellation), Apply, saving the SFL, which must equal what the mapping library (the
// code `surfeltex map` runs) produces.
#include "mainwindow.h"
#include "offscreenrenderer.h"
#include "picking.h"
#include "surfelio.h"
#include "texturemapdock.h"
#include "texturemapmodel.h"
#include "anchortablemodel.h"
#include "optionspanel.h"
#include "texturepreview.h"
#include "textureview.h"
#include "viewerwidget.h"
#include "modal_dialogs.h"

#include "levelset/spheremap/pipeline.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/textures.h"

#include <sfl/io.h>

#include <OpenImageIO/imageio.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QGroupBox>
#include <QLineEdit>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QStatusBar>
#include <QStandardPaths>
#include <QTableView>
#include <QToolButton>
#include <QTemporaryDir>
#include <QtTest>

using namespace surfeltex;
using namespace surfeltex::texturemap;
namespace su = levelset::surfels;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

namespace {

const QString kDataDir = QStringLiteral(SURFELTEX_DATA_DIR);
const QString kStarSfl = kDataDir + QStringLiteral("/models/star.sfl");
const QString kTexture = kDataDir + QStringLiteral("/textures/uv_grid_numbered.png");

/// Colours of the default resolutions of all sets, in order.
std::vector<Rgb> sceneColours(const sfl::Scene& scene) {
  std::vector<Rgb> out;
  for (const sfl::SurfelSet& set : scene.sets) {
    const auto c = set.default_resolution().diffuse_colors();
    for (const sfl::Rgba8& x : c) out.push_back({x.r, x.g, x.b});
  }
  return out;
}

/// Writes a w x h image of colour f(x, y) (floats, linear for float types) with OIIO.
template <class F>
bool writeImage(const QString& path, int w, int h, OIIO::TypeDesc type, F f) {
  std::vector<float> pixels(std::size_t(w * h * 3));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) pixels[std::size_t((y * w + x) * 3 + k)] = f(x, y)[k];
  auto out = OIIO::ImageOutput::create(path.toStdString());
  return out && out->open(path.toStdString(), OIIO::ImageSpec(w, h, 3, type)) &&
         out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) && out->close();
}

/// A left click with `modifiers` at `pos` of the view, as the view's window delivers it.
void click(QWidget* view, const QPoint& pos, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  QTest::mouseClick(view, Qt::LeftButton, modifiers, pos);
}

/// A left drag on the view from `from` by `by` in six moves.
void drag(QWidget* view, const QPoint& from, const QPoint& by, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  QTest::mousePress(view, Qt::LeftButton, modifiers, from);
  for (int k = 1; k <= 6; ++k) {
    QMouseEvent move(QEvent::MouseMove, QPointF(from + by * k / 6), Qt::NoButton, Qt::LeftButton, modifiers);
    QApplication::sendEvent(view, &move);
  }
  QTest::mouseRelease(view, Qt::LeftButton, modifiers, from + by);
}

} // namespace

class TextureMapTest : public QObject {
  Q_OBJECT
private slots:
  void initTestCase();
  void cleanupTestCase();
  void pluginIsLoadedWithItsDock();
  void placingWaitsForTheParameterization();
  void cancelledParameterizationChangesNothing();
  void parameterizationEnablesPlacing();
  void modesDecideWhatAClickDoes();
  void clicksOnTheModelAddAnchors();
  void draggingAMarkerOnTheModelMovesItsSurfel();
  void hiddenMarkersAreNeitherDrawnNorPicked();
  void clicksOnTheTextureSetUv();
  void dragIsOneUndoStep();
  void undoRedoAnchors();
  void tableEditsAreUndoable();
  void uvEditsKeepFourDecimals();
  void layoutStaysStillThroughEdits();
  void deleteKeyDeletesTheSelectedAnchor();
  void anchorsJsonRoundTrip();
  void texturesLoadThroughOpenImageIO();
  void parameterizeApplyAndSaveMatchTheLibrary();
  void optionsPanelGivesTheBytesOfTheCli();
  void projectFileRestoresTheWholeState();
  void badProjectFilesChangeNothing();
  void openingATexturedModelOffersItsProject();
  void statusTextsFollowTheModel();
  void applyRunsOffTheGuiThread();

private:
  bool parameterize();
  /// Loads a project file as the dock does (in the worker); true if it loaded.
  bool loadProject(const QString& path);
  /// Front-facing surfels whose click picks them, with their pixels (front view).
  std::vector<std::pair<int, QPointF>> visibleSurfels() const;

  MainWindow* m_window = nullptr;
  TextureMapDock* m_dock = nullptr;
  TextureMapModel* m_model = nullptr;
  QVector<int> m_targets;
  QTemporaryDir m_dir;
};

void TextureMapTest::initTestCase() {
  // SURFELTEX_TEST_KEEP=1 keeps the written files (anchors, textured SFL) for inspection.
  if (qEnvironmentVariableIsSet("SURFELTEX_TEST_KEEP")) {
    m_dir.setAutoRemove(false);
    qInfo("output kept in %s", qPrintable(m_dir.path()));
  }
  m_window = new MainWindow;
  m_window->loadPlugins({QStringLiteral(SURFELTEX_PLUGIN_DIR)});
  QVERIFY(m_window->openFile(kStarSfl, true));
  m_window->resize(1200, 800);
  m_window->show();
  QVERIFY(QTest::qWaitForWindowExposed(m_window));
  QApplication::setActiveWindow(m_window);
  QVERIFY(m_window->activateTool(QStringLiteral("Texture Mapping")));
  m_window->view()->setViewPreset(ViewPreset::Front);
  QCoreApplication::processEvents();
}

void TextureMapTest::cleanupTestCase() {
  delete m_window;
  m_window = nullptr;
}

bool TextureMapTest::parameterize() {
  QSignalSpy finished(m_model, &TextureMapModel::parameterizationFinished);
  if (!m_model->startParameterization()) return false;
  if (!finished.wait(120000)) return false;
  return finished.at(0).at(0).toBool();
}

bool TextureMapTest::loadProject(const QString& path) {
  QSignalSpy finished(m_model, &TextureMapModel::projectLoadFinished);
  if (!m_dock->loadProject(path)) return false;
  if (!finished.wait(60000)) return false;
  return finished.at(0).at(0).toBool();
}

void TextureMapTest::pluginIsLoadedWithItsDock() {
  const auto& records = m_window->plugins().records();
  QCOMPARE(int(records.size()), 1);
  QVERIFY2(records[0].loaded, qPrintable(records[0].error));
  QCOMPARE(records[0].name, QStringLiteral("Texture Mapping"));
  QDockWidget* dock = m_window->toolDock(QStringLiteral("Texture Mapping"));
  QVERIFY(dock != nullptr);
  QVERIFY(dock->isVisible());
  m_dock = qobject_cast<TextureMapDock*>(dock->widget());
  QVERIFY(m_dock != nullptr);
  m_model = m_dock->model();
  QVERIFY(m_model->hasModel());
  QCOMPARE(m_model->surfelCount(), 12290);
  QVERIFY(!m_model->hasParameterization());
}

std::vector<std::pair<int, QPointF>> TextureMapTest::visibleSurfels() const {
  ViewerWidget* view = m_window->view();
  const SurfelData& data = m_window->scene()->data();
  std::vector<std::pair<int, QPointF>> visible;
  for (int i = 0; i < int(data.size()); i += 7) {
    if (data.normal(std::size_t(i)).z() < 0.5f) continue;
    const auto p = view->camera().project(data.position(std::size_t(i)));
    if (p && view->pickAt(QPointF(p->toPoint())) == i) visible.emplace_back(i, QPointF(p->toPoint()));
  }
  return visible;
}

void TextureMapTest::placingWaitsForTheParameterization() {
  QVERIFY(m_model && !m_model->hasParameterization());
  const auto visible = visibleSurfels();
  QVERIFY(visible.size() > 20);
  click(m_window->view(), visible[0].second.toPoint());
  QCOMPARE(m_model->anchorCount(), 0); // it would get (0.5, 0.5): no parameterization yet
  QVERIFY2(m_window->statusBar()->currentMessage().contains(QStringLiteral("Parameterize")),
           qPrintable(m_window->statusBar()->currentMessage()));
  QVERIFY(!m_dock->findChild<QPushButton*>(QStringLiteral("applyButton"))->isEnabled());
}

void TextureMapTest::parameterizationEnablesPlacing() {
  QVERIFY(m_model && m_model->anchorCount() == 0);
  QVERIFY(parameterize());
  QVERIFY(m_model->hasParameterization());
  QVERIFY(!m_model->parameterizationReused());
  QVERIFY(m_dock->findChild<QPushButton*>(QStringLiteral("applyButton"))->isEnabled());
}

void TextureMapTest::modesDecideWhatAClickDoes() {
  QVERIFY(m_model && m_model->hasParameterization());
  ViewerWidget* view = m_window->view();
  const auto visible = visibleSurfels();
  const auto [surfel, pos] = visible[visible.size() / 2];
  const QList<QAction*> modes = m_window->modeActions();
  QCOMPARE(modes.size(), 2);
  QCOMPARE(modes[1]->text(), QStringLiteral("Place anchors"));
  QVERIFY(modes[1]->isChecked());
  // N: Navigate. A click picks the surfel for the status bar, it adds no anchor.
  QTest::keyClick(m_window, Qt::Key_N);
  QVERIFY(modes[0]->isChecked() && view->activeTool() == nullptr);
  QVERIFY(m_window->findChild<QLabel*>(QStringLiteral("modeLabel"))->text().startsWith(QStringLiteral("Navigate")));
  click(view, pos.toPoint());
  QCOMPARE(m_model->anchorCount(), 0);
  QCOMPARE(view->pickedSurfel(), surfel);
  QCOMPARE(view->hoveredSurfel(), -1);
  // P: Place anchors. Ctrl + click still navigates; a drag orbits and places nothing.
  QTest::keyClick(m_window, Qt::Key_P);
  QVERIFY(modes[1]->isChecked() && view->activeTool() != nullptr);
  QVERIFY(m_window->findChild<QLabel*>(QStringLiteral("modeLabel"))->text().startsWith(QStringLiteral("Place anchors")));
  click(view, pos.toPoint(), Qt::ControlModifier);
  QCOMPARE(m_model->anchorCount(), 0);
  const QQuaternion before = view->camera().rotation();
  drag(view, pos.toPoint(), QPoint(40, 0));
  QCOMPARE(m_model->anchorCount(), 0);
  QVERIFY(!qFuzzyCompare(before, view->camera().rotation()));
  view->setViewPreset(ViewPreset::Front);
  // Hovering shows the surfel a click would pick.
  QMouseEvent hover(QEvent::MouseMove, pos, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(view, &hover);
  QCOMPARE(view->hoveredSurfel(), surfel);
  // Esc in the view returns to Navigate.
  view->setFocus();
  QTest::keyClick(view, Qt::Key_Escape);
  QVERIFY(modes[0]->isChecked());
  modes[1]->trigger();
  QVERIFY(view->activeTool() != nullptr);
}

void TextureMapTest::clicksOnTheModelAddAnchors() {
  QVERIFY(m_model && m_model->hasParameterization());
  ViewerWidget* view = m_window->view();
  const SurfelData& data = m_window->scene()->data();
  // Three front-facing surfels far apart on screen: leftmost, rightmost, lowest visible.
  const auto visible = visibleSurfels();
  QVERIFY(visible.size() > 20);
  auto by = [&](auto better) {
    return std::min_element(visible.begin(), visible.end(), better)->first;
  };
  m_targets = {by([](auto& a, auto& b) { return a.second.x() < b.second.x(); }),
               by([](auto& a, auto& b) { return a.second.x() > b.second.x(); }),
               by([](auto& a, auto& b) { return a.second.y() > b.second.y(); })};
  for (int k = 0; k < 3; ++k) {
    QPointF p;
    QVERIFY(m_window->projectToView(data.position(std::size_t(m_targets[k])), &p));
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, p.toPoint());
    QCOMPARE(m_model->anchorCount(), k + 1);
    QCOMPARE(m_model->anchors()[std::size_t(k)].surfel, m_targets[k]);
    QCOMPARE(m_model->currentAnchor(), k);
    // Its first (u, v) comes from the parameterization, not the image centre.
    const levelset::Vec2 uv = m_model->parameterization()->default_uv(std::size_t(m_targets[k]));
    QCOMPARE(m_model->anchors()[std::size_t(k)].uv, QPointF(uv.x, uv.y));
  }
  QCOMPARE(m_dock->anchorTable()->model()->rowCount(), 3);
  // A click on the background adds nothing (the view navigates instead).
  QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, QPoint(3, 3));
  QCOMPARE(m_model->anchorCount(), 3);
  // A click on an existing anchor selects it instead of adding one.
  QPointF first;
  QVERIFY(m_window->projectToView(data.position(std::size_t(m_targets[0])), &first));
  QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, first.toPoint());
  QCOMPARE(m_model->anchorCount(), 3);
  QCOMPARE(m_model->currentAnchor(), 0);
}

void TextureMapTest::draggingAMarkerOnTheModelMovesItsSurfel() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  ViewerWidget* view = m_window->view();
  const SurfelData& data = m_window->scene()->data();
  const int steps = m_model->undoStack()->count();
  QPointF from;
  QVERIFY(m_window->projectToView(data.position(std::size_t(m_targets[1])), &from));
  // Drag anchor 1's marker 30 pixels left, onto another visible surfel.
  const QPoint to = from.toPoint() + QPoint(-30, 0);
  const int target = view->pickAt(to);
  QVERIFY(target >= 0 && target != m_targets[1]);
  drag(view, from.toPoint(), to - from.toPoint());
  QCOMPARE(m_model->anchorCount(), 3);
  QCOMPARE(m_model->currentAnchor(), 1);
  QCOMPARE(m_model->anchors()[1].surfel, target);
  QCOMPARE(m_model->undoStack()->count(), steps + 1); // the whole drag is one step
  m_model->undoStack()->undo();
  QCOMPARE(m_model->anchors()[1].surfel, m_targets[1]);
  QCOMPARE(m_model->undoStack()->count(), steps + 1); // the undone step goes with the next edit
}

void TextureMapTest::hiddenMarkersAreNeitherDrawnNorPicked() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  ViewerWidget* view = m_window->view();
  const SurfelData& data = m_window->scene()->data();
  // An anchor near the view's centre, on the spike that points at the viewer: from
  // behind, the whole star hides it.
  const QPointF centre(view->width() / 2.0, view->height() / 2.0);
  const auto visible = visibleSurfels();
  const int front = std::min_element(visible.begin(), visible.end(), [&](const auto& a, const auto& b) {
                      return QLineF(a.second, centre).length() < QLineF(b.second, centre).length();
                    })->first;
  click(view, view->camera().project(data.position(std::size_t(front)))->toPoint());
  QCOMPARE(m_model->anchorCount(), 4);
  QCOMPARE(m_model->anchors()[3].surfel, front);
  QVERIFY(m_window->isSurfelVisible(front));
  view->setViewPreset(ViewPreset::Back);
  QVERIFY(!m_window->isSurfelVisible(front));
  QPointF p;
  QVERIFY(m_window->projectToView(data.position(std::size_t(front)), &p));
  const QImage frame = view->grabFrame();
  const QPoint pixel = (p * frame.devicePixelRatio()).toPoint();
  for (const QPoint& d : {QPoint(0, 0), QPoint(2, 0), QPoint(-2, 0), QPoint(0, 2), QPoint(0, -2)}) {
    const QColor c(frame.pixel(pixel + d));
    QVERIFY2(c != QColor(60, 200, 255) && c != QColor(255, 60, 60), qPrintable(c.name())); // no marker
  }
  // A click where the hidden marker projects adds an anchor on the visible surface.
  const int visibleThere = view->pickAt(p.toPoint());
  QVERIFY(visibleThere >= 0 && visibleThere != front);
  click(view, p.toPoint());
  QCOMPARE(m_model->anchorCount(), 5);
  QCOMPARE(m_model->anchors()[4].surfel, visibleThere);
  QVERIFY(m_window->isSurfelVisible(visibleThere));
  m_model->undoStack()->undo();
  m_model->undoStack()->undo();
  QCOMPARE(m_model->anchorCount(), 3);
  view->setViewPreset(ViewPreset::Front);
}

void TextureMapTest::clicksOnTheTextureSetUv() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QString error;
  QVERIFY2(m_model->loadTexture(0, kTexture, &error), qPrintable(error));
  TextureView* tv = m_dock->textureView();
  QCoreApplication::processEvents();
  const QPointF targets[3] = {{0.2, 0.25}, {0.8, 0.25}, {0.5, 0.8}};
  const double tolerance = 1.5 / tv->imageRect().width(); // a pixel and a half
  for (int k = 0; k < 3; ++k) {
    m_model->setCurrentAnchor(k);
    QTest::mouseClick(tv, Qt::LeftButton, Qt::NoModifier, tv->uvToWidget(targets[k]).toPoint());
    const QPointF uv = m_model->anchors()[std::size_t(k)].uv;
    QVERIFY2(std::abs(uv.x() - targets[k].x()) < tolerance && std::abs(uv.y() - targets[k].y()) < 2 * tolerance,
             qPrintable(QStringLiteral("%1 %2").arg(uv.x()).arg(uv.y())));
  }
  QCOMPARE(m_model->undoStack()->count(), 6); // 3 adds + 3 uv edits
}

void TextureMapTest::dragIsOneUndoStep() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  TextureView* tv = m_dock->textureView();
  m_model->setCurrentAnchor(2);
  const QPointF start = m_model->anchors()[2].uv;
  const int steps = m_model->undoStack()->count();
  const QPoint from = tv->uvToWidget(start).toPoint();
  QTest::mousePress(tv, Qt::LeftButton, Qt::NoModifier, from);
  for (int k = 1; k <= 6; ++k) {
    QMouseEvent move(QEvent::MouseMove, QPointF(from + QPoint(4 * k, -3 * k)), Qt::NoButton,
                     Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(tv, &move);
  }
  QTest::mouseRelease(tv, Qt::LeftButton, Qt::NoModifier, from + QPoint(24, -18));
  const QPointF moved = m_model->anchors()[2].uv;
  QVERIFY(moved.x() > start.x() && moved.y() < start.y());
  QCOMPARE(m_model->undoStack()->count(), steps + 1);
  m_model->undoStack()->undo();
  QVERIFY(std::abs(m_model->anchors()[2].uv.x() - start.x()) < 1e-12);
  m_model->undoStack()->redo();
  QCOMPARE(m_model->anchors()[2].uv, moved);
  // Put it back where it was for the mapping test.
  m_model->setAnchorUv(2, QPointF(0.5, 0.8));
}

void TextureMapTest::undoRedoAnchors() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  const std::vector<AnchorItem> before = m_model->anchors();
  auto* deleteButton = m_dock->findChild<QPushButton*>(QStringLiteral("deleteAnchorButton"));
  QVERIFY(deleteButton);
  m_model->setCurrentAnchor(1);
  QTest::mouseClick(deleteButton, Qt::LeftButton);
  QCOMPARE(m_model->anchorCount(), 2);
  QCOMPARE(m_model->anchors()[1].surfel, before[2].surfel);
  auto* undoButton = m_dock->findChild<QToolButton*>(QStringLiteral("undoButton"));
  auto* redoButton = m_dock->findChild<QToolButton*>(QStringLiteral("redoButton"));
  QVERIFY(undoButton && redoButton);
  QTest::mouseClick(undoButton, Qt::LeftButton);
  QVERIFY(m_model->anchors() == before);
  QTest::mouseClick(redoButton, Qt::LeftButton);
  QCOMPARE(m_model->anchorCount(), 2);
  m_model->undoStack()->undo();
  QVERIFY(m_model->anchors() == before);
  // Undo everything, then redo everything: back to the same anchors.
  const int count = m_model->undoStack()->index();
  for (int k = 0; k < count; ++k) m_model->undoStack()->undo();
  QCOMPARE(m_model->anchorCount(), 0);
  for (int k = 0; k < count; ++k) m_model->undoStack()->redo();
  QVERIFY(m_model->anchors() == before);
}

void TextureMapTest::tableEditsAreUndoable() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QAbstractItemModel* table = m_dock->anchorTable()->model();
  const double oldU = m_model->anchors()[0].uv.x();
  QVERIFY(table->setData(table->index(0, 3), 0.125, Qt::EditRole));
  QCOMPARE(m_model->anchors()[0].uv.x(), 0.125);
  QVERIFY(!table->setData(table->index(0, 3), 1.5, Qt::EditRole)); // outside [0, 1]
  QVERIFY(!table->setData(table->index(0, 2), 9, Qt::EditRole));   // texture ID > 7
  m_model->undoStack()->undo();
  QCOMPARE(m_model->anchors()[0].uv.x(), oldU);
}

void TextureMapTest::uvEditsKeepFourDecimals() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QTableView* table = m_dock->anchorTable();
  const std::vector<AnchorItem> before = m_model->anchors();
  const int steps = m_model->undoStack()->index();
  auto openEditor = [table](int column) -> QDoubleSpinBox* {
    QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete); // the last editor
    const QModelIndex cell = table->model()->index(0, column);
    table->setCurrentIndex(cell);
    table->edit(cell);
    return table->findChild<QDoubleSpinBox*>();
  };
  // Enter without typing: the anchor keeps its full-precision value, no undo step.
  QDoubleSpinBox* editor = openEditor(AnchorTableModel::U);
  QVERIFY(editor && editor->decimals() >= 4);
  QTest::keyClick(editor, Qt::Key_Return);
  QCoreApplication::processEvents(); // the delegate commits queued
  QVERIFY(m_model->anchors() == before);
  QCOMPARE(m_model->undoStack()->index(), steps);
  // Typing 0.1889 stores 0.1889, one undo step.
  for (const int column : {int(AnchorTableModel::U), int(AnchorTableModel::V)}) {
    editor = openEditor(column);
    QVERIFY(editor);
    editor->clear();
    QTest::keyClicks(editor, editor->locale().toString(0.1889, 'f', 4));
    QTest::keyClick(editor, Qt::Key_Return);
    QCoreApplication::processEvents();
    const QPointF uv = m_model->anchors()[0].uv;
    QCOMPARE(column == AnchorTableModel::U ? uv.x() : uv.y(), 0.1889);
  }
  QCOMPARE(m_model->undoStack()->index(), steps + 2);
  m_model->undoStack()->undo();
  m_model->undoStack()->undo();
  QVERIFY(m_model->anchors() == before);
}

void TextureMapTest::layoutStaysStillThroughEdits() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  ViewerWidget* view = m_window->view();
  QDockWidget* dock = m_window->toolDock(QStringLiteral("Texture Mapping"));
  auto settle = [] {
    QCoreApplication::sendPostedEvents(); // layout requests
    QCoreApplication::processEvents();
  };
  settle();
  const QSize viewSize = view->size();
  const int dockWidth = dock->width();
  auto unchanged = [&] {
    settle();
    return view->size() == viewSize && dock->width() == dockWidth;
  };
  // Twenty edits; the first has a long undo text (loading anchors from a long file name).
  const std::vector<AnchorItem> before = m_model->anchors();
  const QString path =
      m_dir.filePath(QStringLiteral("anchors_of_the_star_model_with_three_points_on_its_spikes.json"));
  QString error;
  QVERIFY2(m_model->saveAnchors(path, &error), qPrintable(error));
  QVERIFY2(m_model->loadAnchors(path, &error), qPrintable(error));
  QVERIFY(unchanged());
  QAbstractItemModel* table = m_dock->anchorTable()->model();
  for (int k = 0; k < 19; ++k) {
    QVERIFY(table->setData(table->index(k % 3, AnchorTableModel::U), 0.1 + 0.01 * k, Qt::EditRole));
    QVERIFY2(unchanged(), qPrintable(QStringLiteral("edit %1: view %2x%3").arg(k).arg(view->width()).arg(view->height())));
  }
  auto* undo = m_dock->findChild<QToolButton*>(QStringLiteral("undoButton"));
  QCOMPARE(undo->text(), QStringLiteral("Undo"));
  QVERIFY2(undo->toolTip().contains(QStringLiteral("Move anchor")), qPrintable(undo->toolTip()));
  for (int k = 0; k < 20; ++k) {
    m_model->undoStack()->undo();
    QVERIFY(unchanged());
  }
  QVERIFY(m_model->anchors() == before);
  for (int k = 0; k < 20; ++k) {
    m_model->undoStack()->redo();
    QVERIFY(unchanged());
  }
  // A long status text wraps within the dock instead of widening it.
  auto* status = m_dock->findChild<QLabel*>(QStringLiteral("statusLabel"));
  status->setText(QStringLiteral("/a/very/long/path/without/any/space/in/it/").repeated(6));
  QVERIFY(unchanged());
  status->clear();
  for (int k = 0; k < 20; ++k) m_model->undoStack()->undo();
  QVERIFY(m_model->anchors() == before);
}

void TextureMapTest::deleteKeyDeletesTheSelectedAnchor() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  const std::vector<AnchorItem> before = m_model->anchors();
  for (QWidget* focus : {static_cast<QWidget*>(m_dock->anchorTable()), static_cast<QWidget*>(m_window->view())}) {
    m_model->setCurrentAnchor(1);
    focus->setFocus();
    QTest::keyClick(focus, Qt::Key_Delete);
    QCOMPARE(m_model->anchorCount(), 2);
    QCOMPARE(m_model->anchors()[1].surfel, before[2].surfel);
    m_model->undoStack()->undo();
    QVERIFY(m_model->anchors() == before);
  }
}

void TextureMapTest::anchorsJsonRoundTrip() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  const QString path = m_dir.filePath(QStringLiteral("anchors.json"));
  QString error;
  QVERIFY2(m_model->saveAnchors(path, &error), qPrintable(error));
  const std::vector<AnchorItem> before = m_model->anchors();
  // The library reads the same file.
  const tx::AnchorSet set = tx::read_anchors(path.toStdString());
  QCOMPARE(int(set.anchors.size()), 3);
  QCOMPARE(int(*set.anchors[1].surfel), before[1].surfel);
  QCOMPARE(set.anchors[1].uv.x, before[1].uv.x());
  m_model->replaceAnchors({}, QStringLiteral("clear"));
  QCOMPARE(m_model->anchorCount(), 0);
  QVERIFY2(m_model->loadAnchors(path, &error), qPrintable(error));
  QVERIFY(m_model->anchors() == before);
  // A bad file is an error, and leaves the anchors alone.
  QFile bad(m_dir.filePath(QStringLiteral("bad.json")));
  QVERIFY(bad.open(QIODevice::WriteOnly));
  bad.write("{ \"anchors\": [ { \"surfel\": 99999999 } ] }");
  bad.close();
  QVERIFY(!m_model->loadAnchors(bad.fileName(), &error));
  QVERIFY(!error.isEmpty());
  QVERIFY(m_model->anchors() == before);
}

void TextureMapTest::texturesLoadThroughOpenImageIO() {
  QVERIFY(m_model);
  constexpr int kSlot = 5; // no anchor uses it
  using Colour = std::array<float, 3>;
  auto halves = [](int x, int) { return x < 32 ? Colour{1.0f, 0.0f, 0.0f} : Colour{0.0f, 0.0f, 1.0f}; };
  const std::pair<const char*, OIIO::TypeDesc> formats[] = {
      {"halves16.tif", OIIO::TypeDesc::UINT16}, {"halves.exr", OIIO::TypeDesc::HALF}, {"halves.webp", OIIO::TypeDesc::UINT8}};
  QString error;
  for (const auto& [name, type] : formats) {
    const QString path = m_dir.filePath(QLatin1String(name));
    QVERIFY2(writeImage(path, 64, 32, type, halves), name);
    QVERIFY2(m_model->loadTexture(kSlot, path, &error), qPrintable(error));
    const QImage image = m_model->textureImage(kSlot);
    QCOMPARE(image.size(), QSize(64, 32));
    const QColor left(image.pixel(8, 16)), right(image.pixel(56, 16));
    QVERIFY2(left.red() > 235 && left.blue() < 20, qPrintable(QStringLiteral("%1: %2").arg(name, left.name())));
    QVERIFY2(right.blue() > 235 && right.red() < 20, qPrintable(QStringLiteral("%1: %2").arg(name, right.name())));
    QCOMPARE(m_model->texturePath(kSlot), QFileInfo(path).absoluteFilePath());
  }
  // A float image holds linear values: shown sRGB-encoded, as the mapping samples it.
  const QString grey = m_dir.filePath(QStringLiteral("grey.exr"));
  QVERIFY(writeImage(grey, 16, 16, OIIO::TypeDesc::FLOAT, [](int, int) { return Colour{0.2f, 0.2f, 0.2f}; }));
  QVERIFY2(m_model->loadTexture(kSlot, grey, &error), qPrintable(error));
  QVERIFY2(std::abs(qRed(m_model->textureImage(kSlot).pixel(8, 8)) - 124) <= 1,
           qPrintable(QString::number(qRed(m_model->textureImage(kSlot).pixel(8, 8)))));
  // A truncated JPEG is refused with a message naming it; the slot keeps its image.
  const QImage kept = m_model->textureImage(kSlot);
  const QString jpeg = m_dir.filePath(QStringLiteral("truncated.jpg"));
  QVERIFY(writeImage(jpeg, 256, 256, OIIO::TypeDesc::UINT8,
                     [](int x, int y) { return Colour{x / 255.0f, y / 255.0f, 0.5f}; }));
  QFile file(jpeg);
  QVERIFY(file.resize(file.size() / 2));
  error.clear();
  QVERIFY(!m_model->loadTexture(kSlot, jpeg, &error));
  QVERIFY2(error.contains(jpeg), qPrintable(error));
  QCOMPARE(m_model->textureImage(kSlot), kept);
  QCOMPARE(m_model->texturePath(kSlot), QFileInfo(grey).absoluteFilePath());
}

void TextureMapTest::cancelledParameterizationChangesNothing() {
  QVERIFY(m_model);
  const sfl::Scene before = *m_model->scene();
  const std::vector<AnchorItem> anchors = m_model->anchors();
  QSignalSpy finished(m_model, &TextureMapModel::parameterizationFinished);
  auto* cancel = m_dock->findChild<QPushButton*>(QStringLiteral("cancelButton"));
  auto* start = m_dock->findChild<QPushButton*>(QStringLiteral("parameterizeButton"));
  QVERIFY(cancel && start);
  QTest::mouseClick(start, Qt::LeftButton);
  QVERIFY(m_model->isParameterizing());
  QVERIFY(cancel->isEnabled());
  QTest::mouseClick(cancel, Qt::LeftButton);
  QVERIFY(finished.wait(120000));
  QCOMPARE(finished.at(0).at(0).toBool(), false);
  QVERIFY(!m_model->hasParameterization());
  QVERIFY(*m_model->scene() == before);
  QVERIFY(m_model->anchors() == anchors);
  QVERIFY(start->isEnabled());
}

void TextureMapTest::parameterizeApplyAndSaveMatchTheLibrary() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QVERIFY(m_model->hasParameterization()); // computed, not reused (parameterizationEnablesPlacing)
  QCOMPARE(int(m_model->triangulation(0).size()), 1); // three anchors: one triangle
  const std::vector<Rgb> before = m_window->scene()->data().colors;
  QVERIFY(m_window->scene()->data().source != nullptr);

  auto* apply = m_dock->findChild<QPushButton*>(QStringLiteral("applyButton"));
  QTest::mouseClick(apply, Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(m_model->isApplied(), 60000); // in the worker
  const std::vector<Rgb> after = m_window->scene()->data().colors;
  QCOMPARE(after.size(), before.size());
  int changed = 0;
  for (std::size_t i = 0; i < after.size(); ++i) changed += after[i] != before[i];
  QVERIFY2(changed > 100, qPrintable(QString::number(changed)));
  QVERIFY(after == m_model->colors());

  // Save, and compare with the library run on the same input, anchors JSON and texture.
  const QString anchorsPath = m_dir.filePath(QStringLiteral("mapping_anchors.json"));
  QString error;
  QVERIFY(m_model->saveAnchors(anchorsPath, &error));
  const QString out = m_dir.filePath(QStringLiteral("textured.sfl"));
  QVERIFY2(m_model->saveSfl(out, &error), qPrintable(error));
  const sfl::Scene saved = sfl::read_file(out.toStdString());

#ifdef SURFELTEX_CLI_EXE
  // The CLI itself: surfeltex map IN --texture 0=IMG --anchors A.json -o OUT
  const QString cliOut = m_dir.filePath(QStringLiteral("cli.sfl"));
  QProcess cli;
  cli.start(QStringLiteral(SURFELTEX_CLI_EXE),
            {QStringLiteral("map"), kStarSfl, QStringLiteral("--texture"), QStringLiteral("0=") + kTexture,
             QStringLiteral("--anchors"), anchorsPath, QStringLiteral("-o"), cliOut, QStringLiteral("--quiet")});
  QVERIFY(cli.waitForFinished(120000));
  QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
  QVERIFY(sceneColours(saved) == sceneColours(sfl::read_file(cliOut.toStdString())));
#endif
  // The library calls `surfeltex map` makes on the same input.
  sfl::Scene reference = sfl::read_file(kStarSfl.toStdString());
  const su::SurfelCloud cloud = su::cloud_from_scene(reference);
  const sm::Parameterization param = sm::parameterize_model(cloud).param;
  su::store_directions(reference, param.directions);
  tx::TextureSet textures;
  textures.load(0, kTexture.toStdString());
  tx::store_result(reference, tx::map_textures(cloud, param, tx::read_anchors(anchorsPath.toStdString()), textures));
  QVERIFY(sceneColours(saved) == sceneColours(reference));
  QVERIFY(saved.sets[0].default_resolution().texture_uvs().size() == 12290);
  QVERIFY(su::has_directions(saved));

  // Host "Save" writes the same colours; a re-parameterization reuses the stored one.
  const QString hostOut = m_dir.filePath(QStringLiteral("host_saved.sfl"));
  QVERIFY2(m_window->saveFile(hostOut, true), qPrintable(m_window->lastError()));
  QVERIFY(sceneColours(sfl::read_file(hostOut.toStdString())) == sceneColours(reference));
  QVERIFY(parameterize());
  QVERIFY(m_model->parameterizationReused());

  // The screenshot after texturing differs from the one before.
  OffscreenRenderer renderer;
  QVERIFY(renderer.initialize(&error));
  SurfelData plain = readSurfelFile(kStarSfl);
  renderer.setScene(plain);
  Camera camera = m_window->view()->camera();
  const QImage imageBefore = renderer.render(camera, QSize(320, 240));
  renderer.updateColors(m_window->scene()->data());
  const QImage imageAfter = renderer.render(camera, QSize(320, 240));
  QVERIFY(imageBefore != imageAfter);
}

// The panel offers the options of `surfeltex run`: pole, projection and filter set there give
// the SFL file, byte for byte, that the CLI writes with the same options.
void TextureMapTest::optionsPanelGivesTheBytesOfTheCli() {
#ifndef SURFELTEX_CLI_EXE
  QSKIP("the surfeltex CLI is not built");
#else
  QVERIFY(m_model);
  const QString anchorsPath = m_dir.filePath(QStringLiteral("mapping_anchors.json"));
  QVERIFY(QFileInfo::exists(anchorsPath));
  QVERIFY(m_window->openFile(kStarSfl, true)); // a fresh model: no stored parameterization
  QVERIFY(!m_model->hasParameterization());
  QString error;
  QVERIFY2(m_model->loadAnchors(anchorsPath, &error), qPrintable(error));
  QVERIFY2(m_model->loadTexture(0, kTexture, &error), qPrintable(error));

  auto* group = m_dock->findChild<QGroupBox*>(QStringLiteral("optionsGroup"));
  QVERIFY(group);
  group->setChecked(true);
  auto* projection = m_dock->findChild<QComboBox*>(QStringLiteral("projectionCombo"));
  auto* filter = m_dock->findChild<QComboBox*>(QStringLiteral("filterCombo"));
  auto* pole = m_dock->findChild<QLineEdit*>(QStringLiteral("poleEdit"));
  QVERIFY(projection && filter && pole);
  QVERIFY(projection->isVisible());
  // Every projection and filter of the CLI is on offer.
  QCOMPARE(projection->count(), 6);
  QVERIFY(projection->findText(QStringLiteral("hierarchical")) >= 0);
  QCOMPARE(filter->count(), 2);
  projection->setCurrentIndex(projection->findText(QStringLiteral("raycast")));
  filter->setCurrentIndex(filter->findText(QStringLiteral("bilinear")));
  pole->selectAll();
  QTest::keyClicks(pole, QStringLiteral("0,1,0"));
  QCOMPARE(m_model->pipelineOptions().sphere.projection, sm::SphereProjection::RayCast);
  QCOMPARE(m_model->pipelineOptions().sphere.pole, levelset::Vec3(0, 1, 0));
  QCOMPARE(m_model->textureOptions().filter, tx::TextureFilter::Bilinear);

  QVERIFY(parameterize());
  QCOMPARE(m_model->parameterization()->projection, sm::SphereProjection::RayCast);
  QTest::mouseClick(m_dock->findChild<QPushButton*>(QStringLiteral("applyButton")), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(m_model->isApplied(), 60000);
  const QString guiOut = m_dir.filePath(QStringLiteral("panel.sfl"));
  QVERIFY2(m_model->saveSfl(guiOut, &error), qPrintable(error));

  const QString cliOut = m_dir.filePath(QStringLiteral("panel_cli.sfl"));
  QProcess cli;
  cli.start(QStringLiteral(SURFELTEX_CLI_EXE),
            {QStringLiteral("run"), kStarSfl, QStringLiteral("--texture"), QStringLiteral("0=") + kTexture,
             QStringLiteral("--anchors"), anchorsPath, QStringLiteral("--projection"), QStringLiteral("raycast"),
             QStringLiteral("--pole"), QStringLiteral("0,1,0"), QStringLiteral("--filter"), QStringLiteral("bilinear"),
             QStringLiteral("-o"), cliOut, QStringLiteral("--quiet")});
  QVERIFY(cli.waitForFinished(120000));
  QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
  QFile gui(guiOut), reference(cliOut);
  QVERIFY(gui.open(QIODevice::ReadOnly) && reference.open(QIODevice::ReadOnly));
  const QByteArray guiBytes = gui.readAll(), cliBytes = reference.readAll();
  QVERIFY(!guiBytes.isEmpty());
  QVERIFY2(guiBytes == cliBytes, "the panel's SFL differs from surfeltex run's");
#endif
}

// The project file keeps the anchors, the texture of each ID and the options; loading it
// into a fresh model restores all three, and the panel shows the options.
void TextureMapTest::projectFileRestoresTheWholeState() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QCOMPARE(m_model->pipelineOptions().sphere.projection, sm::SphereProjection::RayCast); // set by the panel test
  QDir(m_dir.path()).mkpath(QStringLiteral("project"));
  const QString project = m_dir.filePath(QStringLiteral("project/star.json"));
  QString error;
  QVERIFY2(m_model->saveAnchors(project, &error), qPrintable(error));
  const std::vector<AnchorItem> anchors = m_model->anchors();
  // The file names the texture relative to its folder, and the options by the CLI's names.
  const tx::AnchorSet raw = tx::parse_anchors(
      [&] {
        QFile f(project);
        return f.open(QIODevice::ReadOnly) ? f.readAll().toStdString() : std::string();
      }(),
      "project");
  QCOMPARE(QString::fromStdString(raw.textures.at(0)), QDir(m_dir.filePath(QStringLiteral("project"))).relativeFilePath(kTexture));
  QVERIFY(raw.options && raw.options->pipeline.sphere.projection == sm::SphereProjection::RayCast);

  // A fresh model with other options and another texture in slot 0.
  QVERIFY(m_window->openFile(kStarSfl, true));
  QCOMPARE(m_model->anchorCount(), 0);
  auto* projection = m_dock->findChild<QComboBox*>(QStringLiteral("projectionCombo"));
  auto* filter = m_dock->findChild<QComboBox*>(QStringLiteral("filterCombo"));
  auto* pole = m_dock->findChild<QLineEdit*>(QStringLiteral("poleEdit"));
  projection->setCurrentIndex(projection->findText(QStringLiteral("radial")));
  filter->setCurrentIndex(filter->findText(QStringLiteral("mipmap")));
  pole->setText(QStringLiteral("0,0,1"));
  const QString earth = kDataDir + QStringLiteral("/textures/earth.jpg");
  QVERIFY2(m_model->loadTexture(0, earth, &error), qPrintable(error));

  QVERIFY(loadProject(project));
  QVERIFY(m_model->anchors() == anchors);
  QCOMPARE(m_model->texturePath(0), QFileInfo(kTexture).absoluteFilePath());
  QCOMPARE(m_model->textureImage(0), loadTexturePreview(kTexture, kTexturePreviewSide, nullptr));
  QCOMPARE(m_model->pipelineOptions().sphere.projection, sm::SphereProjection::RayCast);
  QCOMPARE(m_model->pipelineOptions().sphere.pole, levelset::Vec3(0, 1, 0));
  QCOMPARE(m_model->textureOptions().filter, tx::TextureFilter::Bilinear);
  // The panel shows them, and its widgets still write into the model.
  QCOMPARE(projection->currentText(), QStringLiteral("raycast"));
  QCOMPARE(filter->currentText(), QStringLiteral("bilinear"));
  double shown[3];
  QVERIFY(OptionsPanel::parseVector(pole->text(), shown));
  QCOMPARE(levelset::Vec3(shown[0], shown[1], shown[2]), levelset::Vec3(0, 1, 0));
  filter->setCurrentIndex(filter->findText(QStringLiteral("mipmap")));
  QCOMPARE(m_model->textureOptions().filter, tx::TextureFilter::Mipmap);
  filter->setCurrentIndex(filter->findText(QStringLiteral("bilinear")));
  // The anchors are one undo step.
  m_model->undoStack()->undo();
  QCOMPARE(m_model->anchorCount(), 0);
  m_model->undoStack()->redo();
  QVERIFY(m_model->anchors() == anchors);
}

// A project file with bad JSON, an anchor on no surfel or an unreadable image is refused
// with a message naming the file (and where in it); anchors, textures and options stay.
void TextureMapTest::badProjectFilesChangeNothing() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  const std::vector<AnchorItem> anchors = m_model->anchors();
  const QString texture = m_model->texturePath(0);
  const QImage image = m_model->textureImage(0);
  const sm::SphereProjection projection = m_model->pipelineOptions().sphere.projection;
  auto write = [this](const QString& name, const QByteArray& text) {
    QFile f(m_dir.filePath(name));
    if (!f.open(QIODevice::WriteOnly)) return QString();
    f.write(text);
    return f.fileName();
  };
  auto* status = m_dock->findChild<QLabel*>(QStringLiteral("statusLabel"));
  const struct {
    const char* name;
    QByteArray text;
    QString expected;
  } cases[] = {
      {"truncated.json", "{ \"anchors\": [ { \"surfel\": 1, ", QStringLiteral("invalid JSON")},
      {"no_surfel.json", "{ \"anchors\": [ { \"surfel\": 99999999, \"uv\": [0, 0] } ] }", QStringLiteral("anchor 0")},
      {"bad_option.json", "{ \"anchors\": [], \"options\": { \"projection\": \"sideways\" } }",
       QStringLiteral("\"options\".\"projection\"")},
      {"missing_image.json",
       "{ \"anchors\": [], \"textures\": { \"0\": \"no_such_image.png\" }, \"options\": { \"projection\": \"tutte\" } }",
       QStringLiteral("no_such_image.png")},
  };
  for (const auto& c : cases) {
    const QString path = write(QLatin1String(c.name), c.text);
    QVERIFY(!path.isEmpty());
    QVERIFY(!loadProject(path));
    QVERIFY2(status->text().contains(path) && status->text().contains(c.expected), qPrintable(status->text()));
    QVERIFY(m_model->anchors() == anchors);
    QCOMPARE(m_model->texturePath(0), texture);
    QCOMPARE(m_model->textureImage(0), image);
    QCOMPARE(m_model->pipelineOptions().sphere.projection, projection);
  }
  // The truncated file's message says where: JSON's line and column.
  QVERIFY(!loadProject(m_dir.filePath(QStringLiteral("truncated.json"))));
  QVERIFY2(status->text().contains(QStringLiteral("line 1")), qPrintable(status->text()));
  // A bad image through the dialog's path (the worker): a message naming it, the slot kept.
  QSignalSpy loaded(m_model, &TextureMapModel::textureLoadFinished);
  const QString broken = write(QStringLiteral("broken.png"), "not a PNG at all");
  QVERIFY(m_model->startLoadTexture(0, broken));
  QVERIFY(loaded.wait(30000));
  QCOMPARE(loaded.at(0).at(1).toBool(), false);
  QVERIFY2(status->text().contains(broken), qPrintable(status->text()));
  QCOMPARE(m_model->texturePath(0), texture);
  QCOMPARE(m_model->textureImage(0), image);
  // A good load after the errors: its message replaces theirs.
  QVERIFY(m_model->startLoadTexture(0, texture));
  QVERIFY(loaded.wait(30000));
  QCOMPARE(loaded.at(1).at(1).toBool(), true);
  QVERIFY2(!status->text().contains(broken) && status->text().contains(QFileInfo(texture).fileName()),
           qPrintable(status->text()));
}

// Save SFL writes the project beside the model; File > Open of that textured model asks
// whether to load it, and Yes restores anchors, textures and options.
void TextureMapTest::openingATexturedModelOffersItsProject() {
  QVERIFY(m_model && m_model->anchorCount() == 3);
  QVERIFY(parameterize());
  QVERIFY(m_model->apply(nullptr));
  const std::vector<AnchorItem> anchors = m_model->anchors();
  const QString out = m_dir.filePath(QStringLiteral("offered.textured.sfl"));
  QString error;
  QVERIFY2(m_model->saveSfl(out, &error), qPrintable(error));
  const QString project = m_dir.filePath(QStringLiteral("offered.textured.anchors.json"));
  QCOMPARE(TextureMapModel::projectPathFor(out), project);
  QVERIFY(QFileInfo::exists(project));

  // No: the model opens without anchors.
  QString asked;
  whenModal([&asked](QWidget* modal) {
    auto* box = qobject_cast<QMessageBox*>(modal);
    asked = box ? box->text() : QStringLiteral("not a message box");
    if (box) box->button(QMessageBox::No)->click();
  });
  QVERIFY(m_window->openFile(out, true));
  QVERIFY2(asked.contains(project), qPrintable(asked));
  QCOMPARE(m_model->anchorCount(), 0);
  // Yes: everything comes back.
  m_model->loadTexture(0, kDataDir + QStringLiteral("/textures/earth.jpg"), &error);
  whenModal([](QWidget* modal) {
    if (auto* box = qobject_cast<QMessageBox*>(modal)) box->button(QMessageBox::Yes)->click();
  });
  QVERIFY(m_window->openFile(out, true));
  QTRY_VERIFY_WITH_TIMEOUT(!m_model->isBusy() && m_model->anchors() == anchors, 60000);
  QCOMPARE(m_model->texturePath(0), QFileInfo(kTexture).absoluteFilePath());
  // An untextured model is not asked about.
  QVERIFY(m_window->openFile(kStarSfl, true));
  QCOMPARE(m_model->anchorCount(), 0);
}

// What the status texts say is about the model shown: an error goes with a good load, a
// finished parameterization's text with the next model.
void TextureMapTest::statusTextsFollowTheModel() {
  QVERIFY(m_model);
  auto* status = m_dock->findChild<QLabel*>(QStringLiteral("statusLabel"));
  QVERIFY(parameterize());
  QVERIFY2(status->text().contains(QStringLiteral("parameterized")) || status->text().contains(QStringLiteral("reused")),
           qPrintable(status->text()));
  const QString missing = m_dir.filePath(QStringLiteral("no_such_model.sfl"));
  QVERIFY(!m_window->openFile(missing, true));
  QVERIFY(m_window->statusBar()->currentMessage().contains(missing));
  QVERIFY(m_window->openFile(kStarSfl, true));
  QVERIFY(m_window->lastError().isEmpty());
  QVERIFY2(!m_window->statusBar()->currentMessage().contains(missing), qPrintable(m_window->statusBar()->currentMessage()));
  QVERIFY2(m_window->statusBar()->currentMessage().startsWith(QStringLiteral("opened")),
           qPrintable(m_window->statusBar()->currentMessage()));
  QVERIFY2(status->text().isEmpty(), qPrintable(status->text()));
  auto* progress = m_dock->findChild<QProgressBar*>(QStringLiteral("progressBar"));
  QCOMPARE(progress->value(), 0);
}

// Apply maps in the worker: while it runs on a big model the event loop answers (a 10 ms
// timer never waits 100 ms), the progress bar moves, and Cancel leaves the model as it was.
void TextureMapTest::applyRunsOffTheGuiThread() {
  QVERIFY(m_model);
  m_window->scene()->setData(makeSphere(200000), QString());
  QCOMPARE(m_model->surfelCount(), 200000);
  m_model->pipelineOptions() = sm::PipelineOptions{};
  m_model->pipelineOptions().first = sm::FirstEvolution::None;
  QVERIFY(parameterize());
  QString error;
  QVERIFY2(m_model->loadTexture(0, kTexture, &error), qPrintable(error));
  auto* apply = m_dock->findChild<QPushButton*>(QStringLiteral("applyButton"));
  auto* cancel = m_dock->findChild<QPushButton*>(QStringLiteral("cancelButton"));

  // Cancel first: the scene stays.
  const sfl::Scene before = *m_model->scene();
  QSignalSpy finished(m_model, &TextureMapModel::applyFinished);
  QTest::mouseClick(apply, Qt::LeftButton);
  QVERIFY(m_model->isBusy());
  QVERIFY(cancel->isEnabled() && !apply->isEnabled());
  QTest::mouseClick(cancel, Qt::LeftButton);
  QVERIFY(finished.wait(60000));
  QCOMPARE(finished.at(0).at(0).toBool(), false);
  QVERIFY(!m_model->isApplied());
  QVERIFY(*m_model->scene() == before);

  // Then to the end, timing the event loop.
  QElapsedTimer clock;
  qint64 last = 0, largestGap = 0;
  int ticks = 0;
  QTimer timer;
  timer.setInterval(10);
  connect(&timer, &QTimer::timeout, this, [&] {
    const qint64 now = clock.elapsed();
    largestGap = std::max(largestGap, now - last);
    last = now;
    ++ticks;
  });
  auto* progress = m_dock->findChild<QProgressBar*>(QStringLiteral("progressBar"));
  int largestProgress = 0;
  connect(m_model, &TextureMapModel::progressChanged, &timer,
          [&](int percent, const QString&) { largestProgress = std::max(largestProgress, percent); });
  clock.start();
  timer.start();
  QTest::mouseClick(apply, Qt::LeftButton);
  QVERIFY(finished.wait(120000));
  timer.stop();
  QCOMPARE(finished.at(1).at(0).toBool(), true);
  QVERIFY(m_model->isApplied());
  QVERIFY2(ticks >= 5, qPrintable(QStringLiteral("%1 ticks in %2 ms").arg(ticks).arg(clock.elapsed())));
  qInfo("Apply of %d surfels: %lld ms, the event loop's largest wait %lld ms", m_model->surfelCount(), clock.elapsed(),
        largestGap);
  QVERIFY2(largestGap < 100, qPrintable(QStringLiteral("the event loop waited %1 ms").arg(largestGap)));
  QCOMPARE(largestProgress, 100);
  QCOMPARE(progress->value(), 100);
}

int main(int argc, char** argv) {
  setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  QStandardPaths::setTestModeEnabled(true);
  QCoreApplication::setOrganizationName(QStringLiteral("surfeltex-tests"));
  QCoreApplication::setApplicationName(QStringLiteral("texturemap_test"));
  app.setProperty("surfeltexNoPrompt", true);
  TextureMapTest test;
  return QTest::qExec(&test, argc, argv);
}

#include "texturemap_test.moc"
