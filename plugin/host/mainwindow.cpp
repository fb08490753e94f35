#include "mainwindow.h"

#include "surfelio.h"
#include "viewerwidget.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QColorDialog>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QImageWriter>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPainter>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>
#include <QTextBrowser>
#include <QToolBar>
#include <QVBoxLayout>

#include <exception>
#include <functional>

namespace surfeltex {

namespace {
constexpr int kMaxRecentFiles = 8;
constexpr int kMessageMilliseconds = 8000;
const char* const kRecentKey = "recentFiles";
const char* const kLightingKey = "view/lighting";
const char* const kRadiusScaleKey = "view/splatScale";
const char* const kBackgroundKey = "view/background";
const char* const kBlendingKey = "view/blending";
const char* const kTexturedKey = "view/textured";
const char* const kFrameRateKey = "view/frameRate";
constexpr float kRadiusStep = 1.25f;

/// A small orbit-arrows icon for Navigate mode.
QIcon navigateIcon() {
  QPixmap pixmap(32, 32);
  pixmap.fill(Qt::transparent);
  QPainter painter(&pixmap);
  painter.setRenderHint(QPainter::Antialiasing);
  const QColor ink(45, 105, 190); // reads on light and dark tool bars alike
  painter.setPen(QPen(ink, 2.5));
  painter.drawArc(QRectF(5, 9, 22, 14), 30 * 16, 300 * 16);
  painter.setBrush(ink);
  painter.drawEllipse(QPointF(16, 16), 3.5, 3.5);
  painter.drawPolygon(QPolygonF({QPointF(25, 9), QPointF(29, 15), QPointF(22, 15)}));
  return QIcon(pixmap);
}

/// "Ctrl+S" etc. of an action, all its shortcuts.
QString shortcutText(const QAction* action) {
  QStringList keys;
  for (const QKeySequence& key : action->shortcuts()) keys << key.toString(QKeySequence::NativeText);
  return keys.join(QStringLiteral(", "));
}

} // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  m_view = new ViewerWidget(&m_scene, this);
  setCentralWidget(m_view);
  m_modeLabel = new QLabel(this);
  m_modeLabel->setObjectName(QStringLiteral("modeLabel"));
  m_countLabel = new QLabel(this);
  m_pickLabel = new QLabel(this);
  statusBar()->addPermanentWidget(m_modeLabel);
  statusBar()->addPermanentWidget(m_pickLabel);
  statusBar()->addPermanentWidget(m_countLabel);
  createActions();
  loadViewSettings();
  connect(&m_scene, &SurfelScene::geometryChanged, this, &MainWindow::updateStatus);
  connect(&m_scene, &SurfelScene::modifiedChanged, this, &MainWindow::updateTitle);
  connect(&m_scene, &SurfelScene::fileNameChanged, this, &MainWindow::updateTitle);
  connect(m_view, &ViewerWidget::surfelPicked, this, [this](int index) {
    if (index < 0) {
      m_pickLabel->setText(tr("no surfel"));
      return;
    }
    const QVector3D p = m_scene.data().position(std::size_t(index));
    m_pickLabel->setText(tr("surfel %1 at (%2, %3, %4)")
                             .arg(index)
                             .arg(double(p.x()), 0, 'g', 5)
                             .arg(double(p.y()), 0, 'g', 5)
                             .arg(double(p.z()), 0, 'g', 5));
  });
  updateStatus();
  updateTitle();
  updateModeLabel();
  resize(1100, 750);
}

MainWindow::~MainWindow() {
  // Docks belong to the plug-ins' widgets; drop the tool pointers before the view goes.
  m_view->setActiveTool(nullptr);
  m_view->setOverlayPainters({});
  // Plug-in widgets and the view use the scene: delete them while it still exists.
  for (auto& entry : m_tools) delete entry.second;
  m_tools.clear();
  delete m_view;
  m_view = nullptr;
}

void MainWindow::createActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* openAction = file->addAction(tr("&Open..."), this, &MainWindow::open);
  openAction->setShortcut(QKeySequence(QStringLiteral("Ctrl+O")));
  m_recentMenu = file->addMenu(tr("Open &Recent"));
  QAction* saveAction = file->addAction(tr("&Save"), this, &MainWindow::save);
  saveAction->setShortcut(QKeySequence(QStringLiteral("Ctrl+S")));
  // Spelled out: the X11 key scheme without a desktop has no Save As key.
  QAction* saveAsAction = file->addAction(tr("Save &As..."), this, &MainWindow::saveAs);
  saveAsAction->setShortcut(QKeySequence(QStringLiteral("Ctrl+Shift+S")));
  saveAsAction->setObjectName(QStringLiteral("saveAsAction"));
  file->addSeparator();
  QAction* snapshot = file->addAction(tr("Save Sna&pshot..."), this, &MainWindow::saveSnapshotDialog);
  snapshot->setShortcut(QKeySequence(QStringLiteral("Ctrl+Shift+P")));
  snapshot->setToolTip(tr("Save the view as an image, at full quality, with the markers"));
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence(QStringLiteral("Ctrl+Q")));
  updateRecentMenu();

  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  QAction* fit = viewMenu->addAction(tr("&Fit to View"), m_view, &ViewerWidget::fitToView);
  fit->setShortcut(Qt::Key_F);
  viewMenu->addSeparator();
  const std::pair<ViewPreset, Qt::Key> presets[] = {
      {ViewPreset::Front, Qt::Key_1}, {ViewPreset::Back, Qt::Key_2}, {ViewPreset::Left, Qt::Key_3},
      {ViewPreset::Right, Qt::Key_4}, {ViewPreset::Top, Qt::Key_5},  {ViewPreset::Bottom, Qt::Key_6}};
  for (const auto& [preset, key] : presets) {
    QString label = viewPresetName(preset);
    label[0] = label[0].toUpper();
    QAction* action = viewMenu->addAction(label, m_view, [this, p = preset] { m_view->setViewPreset(p); });
    action->setShortcut(key);
  }
  viewMenu->addSeparator();
  QSettings settings;
  QAction* blend = viewMenu->addAction(tr("&Blend Splats"));
  blend->setObjectName(QStringLiteral("blendAction"));
  blend->setCheckable(true);
  blend->setChecked(settings.value(QLatin1String(kBlendingKey), true).toBool());
  blend->setShortcut(Qt::Key_B);
  blend->setToolTip(tr("Still views blend overlapping splats smoothly (three passes); off: "
                       "every pixel shows the nearest splat"));
  connect(blend, &QAction::toggled, this, [this](bool on) {
    m_view->setBlending(on);
    QSettings().setValue(QLatin1String(kBlendingKey), on);
  });
  QAction* textured = viewMenu->addAction(tr("&Textured Splats"));
  textured->setObjectName(QStringLiteral("texturedAction"));
  textured->setCheckable(true);
  textured->setChecked(settings.value(QLatin1String(kTexturedKey), false).toBool());
  textured->setShortcut(Qt::Key_T);
  textured->setToolTip(tr("Still views draw the textures at their resolution: every pixel of a splat "
                          "looks its texture up (blended like Blend Splats); needs mapped texture "
                          "coordinates and the images"));
  connect(textured, &QAction::toggled, this, [this](bool on) {
    m_view->setTextured(on);
    QSettings().setValue(QLatin1String(kTexturedKey), on);
  });
  QAction* lighting = viewMenu->addAction(tr("&Lighting"));
  lighting->setObjectName(QStringLiteral("lightingAction"));
  lighting->setCheckable(true);
  lighting->setChecked(settings.value(QLatin1String(kLightingKey), true).toBool());
  lighting->setShortcut(Qt::Key_L);
  lighting->setToolTip(tr("Off: the surfels' colours as stored, unlit"));
  connect(lighting, &QAction::toggled, this, [this](bool on) {
    m_view->setLighting(on);
    QSettings().setValue(QLatin1String(kLightingKey), on);
  });
  auto scaleSplats = [this](float factor) {
    const float scale = factor > 0.0f ? m_view->style().radiusScale * factor : 1.0f;
    m_view->setRadiusScale(scale);
    QSettings().setValue(QLatin1String(kRadiusScaleKey), double(m_view->style().radiusScale));
    statusBar()->showMessage(tr("splat size x%1").arg(double(m_view->style().radiusScale), 0, 'f', 2), 3000);
  };
  QAction* larger = viewMenu->addAction(tr("La&rger Splats"), this, [scaleSplats] { scaleSplats(kRadiusStep); });
  larger->setShortcut(Qt::Key_BracketRight);
  QAction* smaller = viewMenu->addAction(tr("S&maller Splats"), this, [scaleSplats] { scaleSplats(1.0f / kRadiusStep); });
  smaller->setShortcut(Qt::Key_BracketLeft);
  QAction* resetSize = viewMenu->addAction(tr("Reset Splat Si&ze"), this, [scaleSplats] { scaleSplats(0.0f); });
  resetSize->setShortcut(Qt::Key_Backslash);
  QAction* background = viewMenu->addAction(tr("Back&ground Colour..."), this, [this] {
    const QColor colour = QColorDialog::getColor(m_view->style().background, this, tr("Background colour"));
    if (!colour.isValid()) return;
    m_view->setBackground(colour);
    QSettings().setValue(QLatin1String(kBackgroundKey), colour.name());
  });
  background->setObjectName(QStringLiteral("backgroundAction"));
  viewMenu->addSeparator();
  QAction* frameRate = viewMenu->addAction(tr("Show Frame &Rate"));
  frameRate->setObjectName(QStringLiteral("frameRateAction"));
  frameRate->setCheckable(true);
  frameRate->setChecked(settings.value(QLatin1String(kFrameRateKey), false).toBool());
  frameRate->setShortcut(QKeySequence(QStringLiteral("Shift+F")));
  connect(frameRate, &QAction::toggled, this, [this](bool on) {
    m_view->setShowFrameRate(on);
    QSettings().setValue(QLatin1String(kFrameRateKey), on);
  });

  m_toolsMenu = menuBar()->addMenu(tr("&Tools"));
  m_toolGroup = new QActionGroup(this);
  m_toolGroup->setExclusive(true);
  m_navigateAction = new QAction(navigateIcon(), tr("&Navigate"), this);
  m_navigateAction->setObjectName(QStringLiteral("navigateAction"));
  m_navigateAction->setShortcut(Qt::Key_N);
  QToolBar* toolBar = addToolBar(tr("Mode"));
  toolBar->setObjectName(QStringLiteral("toolsToolBar"));
  toolBar->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  addModeAction(m_navigateAction, nullptr, nullptr);
  m_navigateAction->setChecked(true);
  // Esc returns to Navigate while the view has the focus (elsewhere Esc cancels edits).
  auto* escape = new QAction(tr("Navigate"), m_view);
  escape->setShortcut(Qt::Key_Escape);
  escape->setShortcutContext(Qt::WidgetWithChildrenShortcut);
  connect(escape, &QAction::triggered, m_navigateAction, &QAction::trigger);
  m_view->addAction(escape);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* keys = help->addAction(tr("&Keyboard and Mouse..."), this, &MainWindow::showShortcuts);
  keys->setShortcut(QKeySequence(Qt::Key_F1));
  help->addAction(tr("&About"), this, [this] {
    QMessageBox::about(this, tr("About surfeltex-viewer"),
                       tr("<b>surfeltex-viewer</b> %1<br>Surfel models (SFL, xyzn) as splats, "
                          "with tool plug-ins such as texture mapping.<br>%2")
                           .arg(QCoreApplication::applicationVersion(), m_view->glInfo()));
  });
}

void MainWindow::addModeAction(QAction* action, ToolPlugin* tool, QDockWidget* dock) {
  action->setCheckable(true);
  action->setToolTip(action->shortcut().isEmpty()
                         ? action->text().remove(QLatin1Char('&'))
                         : tr("%1 (%2)").arg(action->text().remove(QLatin1Char('&')),
                                             action->shortcut().toString(QKeySequence::NativeText)));
  m_toolGroup->addAction(action);
  m_toolsMenu->addAction(action);
  if (QToolBar* toolBar = findChild<QToolBar*>(QStringLiteral("toolsToolBar"))) toolBar->addAction(action);
  connect(action, &QAction::triggered, this, [this, tool, dock] {
    m_view->setActiveTool(tool);
    if (dock) dock->show();
    updateModeLabel();
  });
}

void MainWindow::loadPlugins(const QStringList& dirs) {
  m_plugins.loadFrom(dirs);
  std::vector<ToolPlugin*> painters;
  for (ToolPlugin* tool : m_plugins.tools()) {
    tool->attach(this);
    auto* dock = new QDockWidget(tool->name(), this);
    dock->setObjectName(tool->name());
    dock->setWidget(tool->createDockWidget(dock));
    addDockWidget(Qt::RightDockWidgetArea, dock);
    dock->hide();
    auto* action = new QAction(tool->icon(), tool->modeName(), this);
    action->setObjectName(tool->name());
    action->setShortcut(tool->shortcut());
    addModeAction(action, tool, dock);
    m_tools.emplace_back(tool, dock);
    painters.push_back(tool);
  }
  m_view->setOverlayPainters(painters);
  for (const PluginRecord& record : m_plugins.records())
    if (!record.loaded)
      statusBar()->showMessage(tr("plug-in %1 not loaded: %2").arg(record.filePath, record.error),
                               2 * kMessageMilliseconds);
}

QDockWidget* MainWindow::toolDock(const QString& toolName) const {
  for (const auto& [tool, dock] : m_tools)
    if (tool->name() == toolName) return dock;
  return nullptr;
}

bool MainWindow::activateTool(const QString& toolName) {
  const QList<QAction*> actions = m_toolGroup->actions();
  for (QAction* action : actions) {
    if (action != m_navigateAction && action->objectName() == toolName) {
      action->trigger();
      return true;
    }
  }
  m_navigateAction->trigger();
  return false;
}

QList<QAction*> MainWindow::modeActions() const { return m_toolGroup->actions(); }

void MainWindow::updateModeLabel() {
  ToolPlugin* tool = m_view->activeTool();
  m_modeLabel->setText(
      tool ? tr("%1: click places, drag orbits, Ctrl navigates, Esc: Navigate").arg(tool->modeName())
           : tr("Navigate: drag orbits, wheel zooms to the cursor, double-click centres"));
}

void MainWindow::failed(const QString& title, const QString& message, bool quiet) {
  m_lastError = message;
  statusBar()->showMessage(message, 2 * kMessageMilliseconds);
  if (!quiet) QMessageBox::warning(this, title, message);
}

bool MainWindow::openFile(const QString& path, bool quiet) {
  const QString absolute = QFileInfo(path).absoluteFilePath();
  try {
    SurfelData data = readSurfelFile(path);
    m_scene.setData(std::move(data), absolute);
  } catch (const std::exception& e) {
    failed(tr("Open failed"), QString::fromUtf8(e.what()), quiet);
    return false;
  }
  m_lastError.clear();
  m_inputPath = absolute;
  m_inputOverwriteConfirmed = false;
  addRecentFile(absolute);
  statusBar()->showMessage(tr("opened %1 (%n surfel(s))", nullptr, m_scene.surfelCount()).arg(absolute),
                           kMessageMilliseconds);
  return true;
}

bool MainWindow::saveFile(const QString& path, bool quiet) {
  const QString absolute = QFileInfo(path).absoluteFilePath();
  try {
    writeSurfelFile(path, m_scene.data());
  } catch (const std::exception& e) {
    failed(tr("Save failed"), QString::fromUtf8(e.what()), quiet);
    return false;
  }
  m_lastError.clear();
  if (absolute == m_inputPath) m_inputOverwriteConfirmed = true;
  m_scene.setFileName(absolute);
  m_scene.setModified(false);
  addRecentFile(absolute);
  statusBar()->showMessage(tr("saved %1 (%n surfel(s))", nullptr, m_scene.surfelCount()).arg(absolute),
                           kMessageMilliseconds);
  return true;
}

bool MainWindow::saveSnapshot(const QString& path, bool quiet) {
  const QImage image = m_view->grabFrame();
  if (image.isNull()) {
    failed(tr("Snapshot failed"), tr("%1: no frame to save (OpenGL not available)").arg(path), quiet);
    return false;
  }
  QImageWriter writer(path);
  if (!writer.write(image)) {
    failed(tr("Snapshot failed"), tr("%1: cannot write the image: %2").arg(path, writer.errorString()), quiet);
    return false;
  }
  statusBar()->showMessage(tr("snapshot saved to %1 (%2x%3)")
                               .arg(QFileInfo(path).absoluteFilePath())
                               .arg(image.width())
                               .arg(image.height()),
                           kMessageMilliseconds);
  return true;
}

void MainWindow::open() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open surfel model"), QString(),
      tr("Surfel models (*.sfl *.xyzn);;SFL (*.sfl);;xyzn text (*.xyzn *.txt);;All files (*)"));
  if (!path.isEmpty()) openFile(path);
}

bool MainWindow::save() {
  const QString target = m_scene.fileName();
  if (target.isEmpty()) return saveAs();
  if (target == m_inputPath && !m_inputOverwriteConfirmed) {
    QMessageBox box(QMessageBox::Question, tr("Overwrite the input model?"),
                    tr("%1 is the model you opened. Saving replaces it.").arg(target),
                    QMessageBox::Cancel, this);
    box.setObjectName(QStringLiteral("overwriteInputBox"));
    QPushButton* overwrite = box.addButton(tr("Overwrite"), QMessageBox::DestructiveRole);
    QPushButton* saveAsButton = box.addButton(tr("Save As..."), QMessageBox::AcceptRole);
    box.setDefaultButton(saveAsButton);
    box.exec();
    if (box.clickedButton() == saveAsButton) return saveAs();
    if (box.clickedButton() != overwrite) return false;
  }
  return saveFile(target);
}

QString MainWindow::proposedSaveAsPath() const {
  const QString current = !m_scene.fileName().isEmpty() ? m_scene.fileName() : m_inputPath;
  const QFileInfo info(current.isEmpty() ? QDir::home().filePath(QStringLiteral("untitled.sfl")) : current);
  const QString suffix = info.suffix().isEmpty() ? QStringLiteral("sfl") : info.suffix();
  const QString stem = info.completeBaseName().isEmpty() ? QStringLiteral("untitled") : info.completeBaseName();
  for (int k = 1;; ++k) {
    const QString name = k == 1 ? QStringLiteral("%1-edited.%2").arg(stem, suffix)
                                : QStringLiteral("%1-edited-%2.%3").arg(stem).arg(k).arg(suffix);
    const QString candidate = QDir(info.absolutePath()).filePath(name);
    if (candidate != m_inputPath && !QFileInfo::exists(candidate)) return candidate;
  }
}

bool MainWindow::saveAs() {
  QFileDialog dialog(this, tr("Save surfel model"));
  dialog.setObjectName(QStringLiteral("saveAsDialog"));
  dialog.setAcceptMode(QFileDialog::AcceptSave);
  dialog.setNameFilters({tr("SFL (*.sfl)"), tr("xyzn text (*.xyzn)")});
  dialog.setDefaultSuffix(QStringLiteral("sfl"));
  const QString proposed = proposedSaveAsPath();
  dialog.setDirectory(QFileInfo(proposed).absolutePath());
  dialog.selectFile(QFileInfo(proposed).fileName());
  if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty()) return false;
  // The dialog has asked before replacing an existing file (the input too).
  return saveFile(dialog.selectedFiles().first());
}

void MainWindow::saveSnapshotDialog() {
  const QString current = !m_scene.fileName().isEmpty() ? m_scene.fileName() : QDir::home().filePath(QStringLiteral("view.sfl"));
  const QFileInfo info(current);
  const QString proposed = QDir(info.absolutePath()).filePath(info.completeBaseName() + QStringLiteral("-snapshot.png"));
  const QString path = QFileDialog::getSaveFileName(this, tr("Save snapshot"), proposed,
                                                    tr("Images (*.png *.jpg *.bmp *.tif);;All files (*)"));
  if (!path.isEmpty()) saveSnapshot(path);
}

void MainWindow::showShortcuts() {
  QString html = tr("<h3>Mouse</h3><table cellpadding='3'>"
                    "<tr><td>left drag</td><td>orbit about the target</td></tr>"
                    "<tr><td>right / middle drag, Shift + left drag</td><td>pan</td></tr>"
                    "<tr><td>wheel</td><td>zoom to the cursor (stops in front of the surface)</td></tr>"
                    "<tr><td>double click (Navigate)</td><td>centre on that point; orbits pivot there</td></tr>"
                    "<tr><td>click (Navigate)</td><td>pick a surfel (status bar)</td></tr>"
                    "<tr><td>click (a tool's mode)</td><td>the tool acts (e.g. places an anchor); "
                    "the ring shows the surfel it acts on</td></tr>"
                    "<tr><td>Ctrl + mouse</td><td>navigate in any mode</td></tr>"
                    "</table><h3>Keys</h3><table cellpadding='3'>");
  std::function<void(const QMenu*)> list = [&](const QMenu* menu) {
    for (const QAction* action : menu->actions()) {
      if (action->menu()) list(action->menu());
      else if (!action->shortcuts().isEmpty())
        html += QStringLiteral("<tr><td>%1</td><td>%2</td></tr>")
                    .arg(shortcutText(action).toHtmlEscaped(), action->text().remove(QLatin1Char('&')).toHtmlEscaped());
    }
  };
  for (const QAction* action : menuBar()->actions())
    if (action->menu()) list(action->menu());
  html += tr("<tr><td>Esc</td><td>Navigate (in the view)</td></tr></table>");
  QDialog dialog(this);
  dialog.setWindowTitle(tr("Keyboard and mouse"));
  auto* layout = new QVBoxLayout(&dialog);
  auto* text = new QTextBrowser(&dialog);
  text->setHtml(html);
  layout->addWidget(text);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, &dialog);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  layout->addWidget(buttons);
  dialog.resize(520, 560);
  dialog.exec();
}

QStringList MainWindow::recentFiles() const {
  return QSettings().value(QLatin1String(kRecentKey)).toStringList();
}

void MainWindow::addRecentFile(const QString& path) {
  QSettings settings;
  QStringList files = settings.value(QLatin1String(kRecentKey)).toStringList();
  files.removeAll(path);
  files.prepend(path);
  while (files.size() > kMaxRecentFiles) files.removeLast();
  settings.setValue(QLatin1String(kRecentKey), files);
  updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
  m_recentMenu->clear();
  const QStringList files = recentFiles();
  for (const QString& path : files)
    m_recentMenu->addAction(QFileInfo(path).fileName(), this, [this, path] { openFile(path); })
        ->setToolTip(path);
  m_recentMenu->setEnabled(!files.isEmpty());
}

void MainWindow::loadViewSettings() {
  QSettings settings;
  m_view->setBlending(settings.value(QLatin1String(kBlendingKey), true).toBool());
  m_view->setTextured(settings.value(QLatin1String(kTexturedKey), false).toBool());
  m_view->setLighting(settings.value(QLatin1String(kLightingKey), true).toBool());
  m_view->setRadiusScale(float(settings.value(QLatin1String(kRadiusScaleKey), 1.0).toDouble()));
  const QColor background(settings.value(QLatin1String(kBackgroundKey)).toString());
  if (background.isValid()) m_view->setBackground(background);
  m_view->setShowFrameRate(settings.value(QLatin1String(kFrameRateKey), false).toBool());
}

void MainWindow::updateStatus() {
  m_countLabel->setText(tr("%n surfel(s)", nullptr, m_scene.surfelCount()));
  m_pickLabel->clear();
}

void MainWindow::updateTitle() {
  const QString name =
      m_scene.fileName().isEmpty() ? tr("untitled") : QFileInfo(m_scene.fileName()).fileName();
  setWindowTitle(QStringLiteral("%1%2 - surfeltex-viewer")
                     .arg(name, m_scene.isModified() ? QStringLiteral("*") : QString()));
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (m_scene.isModified() && isVisible() && !qApp->property("surfeltexNoPrompt").toBool()) {
    const auto answer = QMessageBox::question(
        this, tr("Unsaved changes"), tr("The model has unsaved changes. Save them?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (answer == QMessageBox::Cancel || (answer == QMessageBox::Save && !save())) {
      event->ignore();
      return;
    }
  }
  event->accept();
}

int MainWindow::pickSurfel(const QPointF& viewPos) const { return m_view->pickAt(viewPos); }

bool MainWindow::projectToView(const QVector3D& world, QPointF* viewPos) const {
  const auto p = m_view->camera().project(world);
  if (!p) return false;
  if (viewPos) *viewPos = *p;
  return true;
}

bool MainWindow::isSurfelVisible(int surfel) const { return m_view->isSurfelVisible(surfel); }
QWidget* MainWindow::viewWidget() { return m_view; }
void MainWindow::updateView() { m_view->requestFrame(); }
void MainWindow::showStatusMessage(const QString& message) {
  statusBar()->showMessage(message, kMessageMilliseconds);
}

} // namespace surfeltex
