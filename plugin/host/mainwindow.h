#pragma once
/// @file mainwindow.h
/// @brief The host viewer's main window: the 3D view, File menu (open, recent files,
/// save, save as), View menu (fit, standard views), tool plug-ins (tool bar + docks),
/// status bar (surfel count, picked surfel). Implements ViewerHost for the plug-ins.

#include "pluginmanager.h"
#include "surfelscene.h"
#include "toolplugin.h"

#include <QMainWindow>

class QAction;
class QActionGroup;
class QDockWidget;
class QLabel;
class QMenu;

namespace surfeltex {

class ViewerWidget;

class MainWindow : public QMainWindow, public ViewerHost {
  Q_OBJECT
public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Loads the plug-ins of `dirs` and adds their tools (call once).
  void loadPlugins(const QStringList& dirs);
  const PluginManager& plugins() const { return m_plugins; }
  /// The dock of a loaded tool (null if there is none of that name).
  QDockWidget* toolDock(const QString& toolName) const;
  /// Makes a tool the active one (null/unknown name: navigation only).
  bool activateTool(const QString& toolName);

  /// Opens a file; false (and a message box unless `quiet`) on error.
  bool openFile(const QString& path, bool quiet = false);
  /// Saves the scene; false on error.
  bool saveFile(const QString& path, bool quiet = false);
  QStringList recentFiles() const;
  QString lastError() const { return m_lastError; }

  ViewerWidget* view() const { return m_view; }

  // ViewerHost
  SurfelScene* scene() override { return &m_scene; }
  int pickSurfel(const QPointF& viewPos) const override;
  bool projectToView(const QVector3D& world, QPointF* viewPos) const override;
  QWidget* viewWidget() override;
  void updateView() override;
  void showStatusMessage(const QString& message) override;

public slots:
  void open();
  bool save();
  bool saveAs();

protected:
  void closeEvent(QCloseEvent* event) override;

private:
  void createActions();
  void addRecentFile(const QString& path);
  void updateRecentMenu();
  void updateStatus();
  void updateTitle();

  SurfelScene m_scene;
  ViewerWidget* m_view = nullptr;
  PluginManager m_plugins;
  QMenu* m_recentMenu = nullptr;
  QMenu* m_toolsMenu = nullptr;
  QActionGroup* m_toolGroup = nullptr;
  QAction* m_navigateAction = nullptr;
  QLabel* m_countLabel = nullptr;
  QLabel* m_pickLabel = nullptr;
  std::vector<std::pair<ToolPlugin*, QDockWidget*>> m_tools;
  QString m_lastError;
};

} // namespace surfeltex
