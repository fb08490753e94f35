#pragma once
/// @file mainwindow.h
/// @brief The host viewer's main window: the 3D view; File menu (open, recent files, save,
/// save as, save snapshot); View menu (fit, standard views, splat look, background, frame
/// rate); Tools menu and tool bar (the mode switch: Navigate or a tool's mode, with the
/// tools' docks); Help (keyboard and mouse); status bar (mode, surfel count, picked
/// surfel). Implements ViewerHost for the plug-ins.
///
/// Files: an opened model is an input. Save (Ctrl+S) onto it asks first; Save As proposes
/// a new name beside it, never its own path; every failure says what and where.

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
  /// Switches to a tool's mode by its name (null/unknown name: Navigate).
  bool activateTool(const QString& toolName);
  /// The mode switch's actions: Navigate first, then one per tool.
  QList<QAction*> modeActions() const;

  /// Opens a file; false (and a message box unless `quiet`) on error.
  bool openFile(const QString& path, bool quiet = false);
  /// Saves the scene to `path` (no questions); false on error.
  bool saveFile(const QString& path, bool quiet = false);
  /// Writes the view as on screen (full quality, with overlays) to an image file.
  bool saveSnapshot(const QString& path, bool quiet = false);
  QStringList recentFiles() const;
  QString lastError() const { return m_lastError; }
  /// The model file that was opened (the input), if the scene still comes from it.
  QString inputPath() const { return m_inputPath; }
  /// What Save As proposes: a new name beside the input (or the current file), never
  /// an existing file or the input itself.
  QString proposedSaveAsPath() const;

  ViewerWidget* view() const { return m_view; }

  // ViewerHost
  SurfelScene* scene() override { return &m_scene; }
  int pickSurfel(const QPointF& viewPos) const override;
  bool projectToView(const QVector3D& world, QPointF* viewPos) const override;
  bool isSurfelVisible(int surfel) const override;
  QWidget* viewWidget() override;
  void updateView() override;
  void showStatusMessage(const QString& message) override;

public slots:
  void open();
  /// Saves to the current file; onto the input only after a confirmation.
  bool save();
  bool saveAs();
  void saveSnapshotDialog();
  void showShortcuts();

protected:
  void closeEvent(QCloseEvent* event) override;

private:
  void createActions();
  void addModeAction(QAction* action, ToolPlugin* tool, QDockWidget* dock);
  void addRecentFile(const QString& path);
  void updateRecentMenu();
  void updateStatus();
  void updateTitle();
  void updateModeLabel();
  void failed(const QString& title, const QString& message, bool quiet);
  void loadViewSettings();

  SurfelScene m_scene;
  ViewerWidget* m_view = nullptr;
  PluginManager m_plugins;
  QMenu* m_recentMenu = nullptr;
  QMenu* m_toolsMenu = nullptr;
  QActionGroup* m_toolGroup = nullptr;
  QAction* m_navigateAction = nullptr;
  QLabel* m_modeLabel = nullptr;
  QLabel* m_countLabel = nullptr;
  QLabel* m_pickLabel = nullptr;
  std::vector<std::pair<ToolPlugin*, QDockWidget*>> m_tools;
  QString m_lastError;
  QString m_inputPath;
  bool m_inputOverwriteConfirmed = false;
};

} // namespace surfeltex
