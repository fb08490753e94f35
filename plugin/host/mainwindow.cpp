#include "mainwindow.h"

#include "surfelio.h"
#include "viewerwidget.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>

#include <exception>

namespace surfeltex {

namespace {
constexpr int kMaxRecentFiles = 8;
const char* const kRecentKey = "recentFiles";
} // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  m_view = new ViewerWidget(&m_scene, this);
  setCentralWidget(m_view);
  m_countLabel = new QLabel(this);
  m_pickLabel = new QLabel(this);
  statusBar()->addPermanentWidget(m_pickLabel);
  statusBar()->addPermanentWidget(m_countLabel);
  createActions();
  connect(&m_scene, &SurfelScene::geometryChanged, this, &MainWindow::updateStatus);
  connect(&m_scene, &SurfelScene::modifiedChanged, this, &MainWindow::updateTitle);
  connect(&m_scene, &SurfelScene::fileNameChanged, this, &MainWindow::updateTitle);
  connect(m_view, &ViewerWidget::surfelPicked, this, [this](int index) {
    if (index < 0) {
      m_pickLabel->setText(tr("no surfel"));
      return;
    }
    const QVector3D p = m_scene.data().positions[std::size_t(index)];
    m_pickLabel->setText(tr("surfel %1 at (%2, %3, %4)")
                             .arg(index)
                             .arg(double(p.x()), 0, 'g', 5)
                             .arg(double(p.y()), 0, 'g', 5)
                             .arg(double(p.z()), 0, 'g', 5));
  });
  updateStatus();
  updateTitle();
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
  openAction->setShortcut(QKeySequence::Open);
  m_recentMenu = file->addMenu(tr("Open &Recent"));
  QAction* saveAction = file->addAction(tr("&Save"), this, &MainWindow::save);
  saveAction->setShortcut(QKeySequence::Save);
  QAction* saveAsAction = file->addAction(tr("Save &As..."), this, &MainWindow::saveAs);
  saveAsAction->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);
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
  QAction* blend = viewMenu->addAction(tr("&Blend Splats"));
  blend->setCheckable(true);
  blend->setChecked(m_view->blending());
  blend->setShortcut(Qt::Key_B);
  blend->setToolTip(tr("Still views blend overlapping splats smoothly (three passes); off: "
                       "every pixel shows the nearest splat"));
  connect(blend, &QAction::toggled, m_view, &ViewerWidget::setBlending);

  m_toolsMenu = menuBar()->addMenu(tr("&Tools"));
  m_toolGroup = new QActionGroup(this);
  m_toolGroup->setExclusive(true);
  m_navigateAction = m_toolsMenu->addAction(tr("&Navigate"));
  m_navigateAction->setCheckable(true);
  m_navigateAction->setChecked(true);
  m_toolGroup->addAction(m_navigateAction);
  connect(m_navigateAction, &QAction::triggered, this, [this] { m_view->setActiveTool(nullptr); });
  QToolBar* toolBar = addToolBar(tr("Tools"));
  toolBar->setObjectName(QStringLiteral("toolsToolBar"));
  toolBar->addAction(m_navigateAction);
}

void MainWindow::loadPlugins(const QStringList& dirs) {
  m_plugins.loadFrom(dirs);
  std::vector<ToolPlugin*> painters;
  QToolBar* toolBar = findChild<QToolBar*>(QStringLiteral("toolsToolBar"));
  for (ToolPlugin* tool : m_plugins.tools()) {
    tool->attach(this);
    auto* dock = new QDockWidget(tool->name(), this);
    dock->setObjectName(tool->name());
    dock->setWidget(tool->createDockWidget(dock));
    addDockWidget(Qt::RightDockWidgetArea, dock);
    dock->hide();
    QAction* action = m_toolsMenu->addAction(tool->icon(), tool->name());
    action->setCheckable(true);
    m_toolGroup->addAction(action);
    if (toolBar) toolBar->addAction(action);
    connect(action, &QAction::triggered, this, [this, tool, dock] {
      m_view->setActiveTool(tool);
      dock->show();
    });
    m_tools.emplace_back(tool, dock);
    painters.push_back(tool);
  }
  m_view->setOverlayPainters(painters);
  for (const PluginRecord& record : m_plugins.records())
    if (!record.loaded)
      statusBar()->showMessage(tr("plug-in %1 not loaded: %2").arg(record.filePath, record.error),
                               10000);
}

QDockWidget* MainWindow::toolDock(const QString& toolName) const {
  for (const auto& [tool, dock] : m_tools)
    if (tool->name() == toolName) return dock;
  return nullptr;
}

bool MainWindow::activateTool(const QString& toolName) {
  const QList<QAction*> actions = m_toolGroup->actions();
  for (QAction* action : actions) {
    if (action->text() == toolName) {
      action->trigger();
      return true;
    }
  }
  m_navigateAction->trigger();
  return false;
}

bool MainWindow::openFile(const QString& path, bool quiet) {
  try {
    SurfelData data = readSurfelFile(path);
    m_scene.setData(std::move(data), QFileInfo(path).absoluteFilePath());
  } catch (const std::exception& e) {
    m_lastError = QString::fromUtf8(e.what());
    if (!quiet) QMessageBox::warning(this, tr("Open failed"), m_lastError);
    return false;
  }
  addRecentFile(QFileInfo(path).absoluteFilePath());
  statusBar()->showMessage(tr("opened %1").arg(path), 5000);
  return true;
}

bool MainWindow::saveFile(const QString& path, bool quiet) {
  try {
    writeSurfelFile(path, m_scene.data());
  } catch (const std::exception& e) {
    m_lastError = QString::fromUtf8(e.what());
    if (!quiet) QMessageBox::warning(this, tr("Save failed"), m_lastError);
    return false;
  }
  m_scene.setFileName(QFileInfo(path).absoluteFilePath());
  m_scene.setModified(false);
  addRecentFile(QFileInfo(path).absoluteFilePath());
  statusBar()->showMessage(tr("saved %1").arg(path), 5000);
  return true;
}

void MainWindow::open() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open surfel model"), QString(),
      tr("Surfel models (*.sfl *.xyzn);;SFL (*.sfl);;xyzn text (*.xyzn *.txt);;All files (*)"));
  if (!path.isEmpty()) openFile(path);
}

bool MainWindow::save() {
  if (m_scene.fileName().isEmpty()) return saveAs();
  return saveFile(m_scene.fileName());
}

bool MainWindow::saveAs() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save surfel model"), m_scene.fileName(),
                                                    tr("SFL (*.sfl);;xyzn text (*.xyzn)"));
  return !path.isEmpty() && saveFile(path);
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

QWidget* MainWindow::viewWidget() { return m_view; }
void MainWindow::updateView() { m_view->update(); }
void MainWindow::showStatusMessage(const QString& message) { statusBar()->showMessage(message, 5000); }

} // namespace surfeltex
