#pragma once
/// @file toolplugin.h
/// @brief The plug-in interface of surfeltex-viewer (Pointshop3D-style tool plug-ins).
///
/// A tool plug-in is a shared library (CMake `add_library(... MODULE)`) whose root object
/// implements `surfeltex::ToolPlugin` and declares it with
///   Q_PLUGIN_METADATA(IID SurfeltexToolPlugin_iid FILE "plugin.json")
///   Q_INTERFACES(surfeltex::ToolPlugin)
/// The viewer loads every library in its plug-in folders with QPluginLoader at start-up.
/// A tool has a name, an icon and a configuration (dock) widget; while it is the active
/// tool it receives the view's mouse and key events first and may paint an overlay.
/// It reads and changes the loaded surfel scene through the `ViewerHost` it is given.

#include <QIcon>
#include <QPointF>
#include <QString>
#include <QVector3D>
#include <QtPlugin>

class QKeyEvent;
class QMouseEvent;
class QPainter;
class QWidget;

namespace surfeltex {

class SurfelScene;

/// What the host viewer offers a plug-in. Owned by the host; valid for the plug-in's life.
class ViewerHost {
public:
  virtual ~ViewerHost() = default;
  /// The loaded scene (never null; empty when no file is open). Change it through its
  /// setters so the view and status bar follow.
  virtual SurfelScene* scene() = 0;
  /// Index of the surfel under `viewPos` (view widget pixels), or -1.
  virtual int pickSurfel(const QPointF& viewPos) const = 0;
  /// Position of a world point in view widget pixels (y down); false if behind the eye.
  virtual bool projectToView(const QVector3D& world, QPointF* viewPos) const = 0;
  /// The 3D view widget (for coordinates and as a parent for dialogs).
  virtual QWidget* viewWidget() = 0;
  /// Asks for a repaint of the view (e.g. after an overlay changed).
  virtual void updateView() = 0;
  /// Shows a message in the status bar.
  virtual void showStatusMessage(const QString& message) = 0;
};

/// A tool plug-in. Event handlers return true when they consumed the event (the view then
/// does not use it for navigation).
class ToolPlugin {
public:
  virtual ~ToolPlugin() = default;
  /// Display name (menu, tool bar, --list-plugins).
  virtual QString name() const = 0;
  virtual QIcon icon() const = 0;
  /// Called once after loading, before any other call except name()/icon().
  virtual void attach(ViewerHost* host) = 0;
  /// Creates the configuration widget; the host puts it into a dock and owns it.
  virtual QWidget* createDockWidget(QWidget* parent) = 0;
  /// The tool became the active tool / stopped being it.
  virtual void activate() {}
  virtual void deactivate() {}
  virtual bool mousePressEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool mouseMoveEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool mouseReleaseEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool keyPressEvent(QKeyEvent* /*event*/) { return false; }
  /// Paints on top of the rendered surfels (view widget pixels), also when inactive.
  virtual void paintOverlay(QPainter& /*painter*/) {}
};

} // namespace surfeltex

#define SurfeltexToolPlugin_iid "org.surfeltex.ToolPlugin/1.0"
Q_DECLARE_INTERFACE(surfeltex::ToolPlugin, SurfeltexToolPlugin_iid)
