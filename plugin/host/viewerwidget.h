#pragma once
/// @file viewerwidget.h
/// @brief The 3D view: renders a SurfelScene with the SplatRenderer. Orbit (left drag,
/// about the target), pan (right or middle drag, or Shift + left drag), zoom to the cursor
/// (wheel; it stops short of the surface under the cursor), centre on a surfel (double
/// click), pick (left click).
///
/// The GL surface is a QOpenGLWindow in a window container: it draws straight into the
/// window, without the per-frame composition a QOpenGLWidget costs. Every frame is drawn
/// straight into the window while the view moves (no copy), and still frames into an own
/// colour + depth target copied to the window, so the depth of the frame on screen can be
/// read at any time (isSurfelVisible()).
///
/// In a tool's mode (setActiveTool) the tool sees mouse and key events first (see
/// toolplugin.h), Ctrl keeps navigating, and the surfel a click would pick is highlighted.
///
/// Frames: while the user drags or zooms, a model too big for the frame budget is drawn
/// with fast splats at the finest level of detail that fits it. The full-quality (blended
/// or exact) frame follows once the view is still: drawn at once when it is cheap, else in
/// steps of about 20 ms between which the event loop runs, so it never blocks input; a
/// new drag abandons it.

#include "camera.h"
#include "picking.h"
#include "splatrenderer.h"
#include "surfelscene.h"

#include <QElapsedTimer>
#include <QImage>
#include <QOpenGLContext>
#include <QTimer>
#include <QWidget>

#include <deque>
#include <memory>
#include <optional>
#include <vector>

class QOpenGLFunctions_3_3_Core;
class QPainter;

namespace surfeltex {

class ToolPlugin;
class GlSurface;

class ViewerWidget : public QWidget {
  Q_OBJECT
public:
  explicit ViewerWidget(SurfelScene* scene, QWidget* parent = nullptr);
  ~ViewerWidget() override;

  Camera& camera() { return m_camera; }
  const Camera& camera() const { return m_camera; }
  SurfelScene* scene() const { return m_scene; }

  /// The tool whose mode is on (null: Navigate mode).
  void setActiveTool(ToolPlugin* tool);
  ToolPlugin* activeTool() const { return m_activeTool; }
  /// Plug-ins whose paintOverlay() is called after every frame.
  void setOverlayPainters(std::vector<ToolPlugin*> painters);

  /// Surfel under a widget pixel, or -1.
  int pickAt(const QPointF& pos) const;
  /// The last surfel picked with a click (-1 if none).
  int pickedSurfel() const { return m_picked; }
  /// The surfel highlighted under the cursor in a tool's mode (-1 if none).
  int hoveredSurfel() const { return m_hovered; }
  /// Whether surfel `index` is visible in the frame on screen (see ViewerHost).
  bool isSurfelVisible(int index);
  /// An error message if OpenGL 3.3 core could not be initialised.
  QString glError() const { return m_glError; }
  QString glInfo() const { return m_glInfo; }

  QSize sizeHint() const override { return {800, 600}; }

  /// Still views blend the splats (SplatMode::Blended; default) or draw them exactly.
  bool blending() const { return m_blending; }
  /// Still views draw the textures at their resolution (SplatMode::Textured) when the scene
  /// has texture coordinates and images; off by default.
  bool textured() const { return m_textured; }
  const SplatStyle& style() const { return m_style; }
  /// Frame rate and splat count drawn in the view's corner.
  bool showsFrameRate() const { return m_showFrameRate; }
  /// Frames per second over the last frames (0 before two frames).
  double frameRate() const;
  /// What the frame on screen drew (tests, status).
  SplatMode lastMode() const { return m_lastMode; }
  int lastSplatCount() const { return m_lastSplats; }
  /// True when the frame on screen is the full-quality one of the current view.
  bool fullFrameShown() const;
  /// Frame time the view aims at while it moves (seconds; default kFrameBudget).
  static constexpr double kFrameBudget = 1.0 / 40.0;
  void setFrameBudget(double seconds);
  double frameBudget() const { return m_budget.budget(); }
  /// Asks for a repaint (overlays changed, ...).
  void requestFrame();
  /// The full-quality frame of the current view with the overlays, as on screen
  /// (File > Save Snapshot). Null if OpenGL is not available.
  QImage grabFrame();

public slots:
  void fitToView();
  void setViewPreset(ViewPreset preset);
  void setView(const levelset::View& view);
  void setBlending(bool on);
  void setTextured(bool on);
  void setLighting(bool on);
  void setRadiusScale(float scale);
  void setBackground(const QColor& colour);
  void setShowFrameRate(bool on);

signals:
  /// A left click (press and release without dragging) in Navigate mode, or with Ctrl,
  /// picked a surfel (or -1).
  void surfelPicked(int index);
  void cameraChanged();
  /// A frame reached the screen.
  void frameShown();

protected:
  // Events sent to the widget itself (tests) take the same way as the GL window's.
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void leaveEvent(QEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

private:
  friend class GlSurface;
  struct Target;
  enum class Drag { None, Tool, Orbit, Pan };

  // GL surface callbacks
  void initializeGL();
  void resizeGL(int w, int h);
  void paintGL();
  void onFrameSwapped();
  void releaseGL();

  void onGeometryChanged();
  void onColorsChanged();
  void onTexturingChanged();
  /// The mode of a full-quality frame: textured, blended or exact.
  SplatMode fullMode() const;
  void invalidateFrame();
  void markInteracting();
  void updateHover(const QPointF& pos);
  void paintOverlays(QPainter& painter);
  QSize pixelSize() const;
  bool fullFrameIsSlow() const;
  void renderQuickFrame(GLuint target);
  void renderFullFrame();
  void startFullFrameSteps();
  void stepFullFrame();
  void abortFullFrame();
  void onSettled();
  float readDepth(const QPoint& devicePixel);

  SurfelScene* m_scene;
  Camera m_camera;
  SplatRenderer m_renderer;
  SurfelPicker m_picker;
  std::unique_ptr<QOpenGLFunctions_3_3_Core> m_gl;
  GlSurface* m_surface = nullptr;
  QWidget* m_container = nullptr;
  ToolPlugin* m_activeTool = nullptr;
  std::vector<ToolPlugin*> m_overlayPainters;
  QPainter* m_overlayPainter = nullptr; ///< while overlays paint (depth reads need native painting)
  GLuint m_depthSource = 0;           ///< while overlays paint: the frame buffer they paint over
  Camera m_depthCamera;               ///< ... and the camera of its frame

  // What the next frame must show; a frame on screen is current while its key matches.
  quint64 m_frameKey = 1;
  bool m_geometryDirty = true;
  bool m_colorsDirty = false;
  bool m_texturingDirty = false;
  bool m_glReady = false;
  std::unique_ptr<Target> m_display;  ///< the frame on screen
  std::unique_ptr<Target> m_pending;  ///< the full frame being drawn in steps
  quint64 m_displayKey = 0;
  Camera m_displayCamera;
  bool m_displayFull = false;
  std::optional<SplatFrame> m_job;    ///< the full frame in progress
  quint64 m_jobKey = 0;
  double m_jobSeconds = 0.0;
  int m_chunk = 20000;                ///< splats per step of the full frame
  QTimer m_stepTimer;

  // Interaction
  QPointF m_pressPos, m_lastPos;
  Qt::MouseButton m_pressButton = Qt::NoButton;
  Drag m_drag = Drag::None;
  bool m_moved = false;
  int m_picked = -1;
  int m_hovered = -1;
  bool m_interacting = false;
  QTimer m_settle;

  // Settings and measurements
  bool m_blending = true;
  bool m_textured = false;
  SplatStyle m_style;
  bool m_showFrameRate = false;
  bool m_exactTooSlow = false;       ///< a full exact frame does not fit the frame budget
  double m_fullSeconds = -1.0;       ///< what the last full frame took (< 0: unknown)
  double m_quickSeconds = 0.0;       ///< what the last moving frame took (0: a full one came since)
  FrameBudget m_budget{kFrameBudget};
  SplatMode m_lastMode = SplatMode::Exact;
  int m_lastSplats = 0;
  float m_lastMinRadius = 0.0f;      ///< smallest splat radius of the frame on screen
  QElapsedTimer m_sincePaint;        ///< from the end of paintGL to frameSwapped: the overhead
  QElapsedTimer m_clock;
  std::deque<qint64> m_swapTimes;    ///< nanoseconds of the last swaps (m_clock)
  QString m_glError, m_glInfo;
};

} // namespace surfeltex
