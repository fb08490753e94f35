#pragma once
/// @file toolplugin.h
/// @brief The plug-in interface of surfeltex-viewer (Pointshop3D-style tool plug-ins).
///
/// A tool plug-in is a shared library (CMake `add_library(... MODULE)`) whose root object
/// implements `surfeltex::ToolPlugin` and declares it with
///   Q_PLUGIN_METADATA(IID SurfeltexToolPlugin_iid FILE "plugin.json")
///   Q_INTERFACES(surfeltex::ToolPlugin)
/// The viewer loads every library in its plug-in folders with QPluginLoader at start-up.
/// A tool has a name, an icon and a configuration (dock) widget.
///
/// Modes: the view is either in Navigate mode (every mouse action moves the camera or
/// picks a surfel for the status bar) or in one tool's mode (Tools menu, tool bar, the
/// tool's shortcut; Esc returns to Navigate). In a tool's mode the tool gets, in this order:
///  - mousePressEvent: true takes the mouse until the release (e.g. to drag a marker);
///    false leaves the drag to the view, which orbits / pans;
///  - mouseClickEvent: a left press and release without dragging that the view did not
///    give the tool through mousePressEvent; true when the tool used it;
///  - mouseMoveEvent without buttons (hover) and keyPressEvent.
/// With Ctrl held the view navigates in any mode: Ctrl + drag orbits, Ctrl + click picks.
/// The view highlights the surfel a click would pick while a tool's mode is on.
/// It reads and changes the loaded surfel scene through the `ViewerHost` it is given.

#include <QIcon>
#include <QKeySequence>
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
  /// Whether a surfel's centre is visible in the view: inside it and not behind the
  /// surface the view shows (by the depth buffer of the frame on screen, with a tolerance
  /// of a few splat radii). Markers of hidden surfels should be neither drawn nor picked.
  virtual bool isSurfelVisible(int surfel) const = 0;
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
  /// Display name (Tools menu, dock title, --list-plugins).
  virtual QString name() const = 0;
  virtual QIcon icon() const = 0;
  /// What the tool's mode does, for the mode switch (e.g. "Place anchors").
  virtual QString modeName() const { return name(); }
  /// The key that switches to the tool's mode (none by default).
  virtual QKeySequence shortcut() const { return {}; }
  /// Called once after loading, before any other call except name()/icon().
  virtual void attach(ViewerHost* host) = 0;
  /// Creates the configuration widget; the host puts it into a dock and owns it.
  virtual QWidget* createDockWidget(QWidget* parent) = 0;
  /// The tool's mode was switched on / off.
  virtual void activate() {}
  virtual void deactivate() {}
  virtual bool mousePressEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool mouseMoveEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool mouseReleaseEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool mouseClickEvent(QMouseEvent* /*event*/) { return false; }
  virtual bool keyPressEvent(QKeyEvent* /*event*/) { return false; }
  /// Paints on top of the rendered surfels (view widget pixels), also when inactive.
  virtual void paintOverlay(QPainter& /*painter*/) {}
};

} // namespace surfeltex

#define SurfeltexToolPlugin_iid "org.surfeltex.ToolPlugin/2.0"
Q_DECLARE_INTERFACE(surfeltex::ToolPlugin, SurfeltexToolPlugin_iid)
