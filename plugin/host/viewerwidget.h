#pragma once
/// @file viewerwidget.h
/// @brief The 3D view: renders a SurfelScene with the SplatRenderer, orbit (left drag),
/// pan (right or middle drag, or Shift + left drag), zoom (wheel), pick (left click).
/// The active tool plug-in sees mouse and key events first; every plug-in may paint an
/// overlay. A still view is drawn in full (blended splats, or exact ones); while the user
/// drags or zooms, a model too big for the frame budget is drawn with fast splats at the
/// finest level of detail that fits it, and in full again once the view has been still for
/// a quarter second (longer when a full frame is slow: twice its time, at most 1.5 s).

#include "camera.h"
#include "splatrenderer.h"
#include "surfelscene.h"

#include <QElapsedTimer>
#include <QOpenGLWidget>
#include <QPointer>
#include <QTimer>

#include <vector>

namespace surfeltex {

class ToolPlugin;

class ViewerWidget : public QOpenGLWidget {
  Q_OBJECT
public:
  explicit ViewerWidget(SurfelScene* scene, QWidget* parent = nullptr);
  ~ViewerWidget() override;

  Camera& camera() { return m_camera; }
  const Camera& camera() const { return m_camera; }
  SurfelScene* scene() const { return m_scene; }

  /// The tool that gets events first (null: navigation only).
  void setActiveTool(ToolPlugin* tool);
  ToolPlugin* activeTool() const { return m_activeTool; }
  /// Plug-ins whose paintOverlay() is called after every frame.
  void setOverlayPainters(std::vector<ToolPlugin*> painters);

  /// Surfel under a widget pixel, or -1.
  int pickAt(const QPointF& pos) const;
  /// The last surfel picked with a click (-1 if none).
  int pickedSurfel() const { return m_picked; }
  /// An error message if OpenGL 3.3 core could not be initialised.
  QString glError() const { return m_glError; }
  QString glInfo() const { return m_glInfo; }

  QSize sizeHint() const override { return {800, 600}; }

  /// Still views blend the splats (SplatMode::Blended; default) or draw them exactly.
  bool blending() const { return m_blending; }
  /// What the last frame drew (tests, status).
  SplatMode lastMode() const { return m_lastMode; }
  int lastSplatCount() const { return m_lastSplats; }
  /// Frame time the view aims at while it moves (seconds; default kFrameBudget).
  static constexpr double kFrameBudget = 1.0 / 15.0;
  void setFrameBudget(double seconds);
  double frameBudget() const { return m_budget.budget(); }

public slots:
  void fitToView();
  void setViewPreset(ViewPreset preset);
  void setBlending(bool on);

signals:
  /// A left click (press and release without dragging) picked a surfel (or -1).
  void surfelPicked(int index);
  void cameraChanged();

protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;

private:
  void onGeometryChanged();
  void onColorsChanged();
  void cleanup();
  void markInteracting();

  SurfelScene* m_scene;
  Camera m_camera;
  SplatRenderer m_renderer;
  ToolPlugin* m_activeTool = nullptr;
  std::vector<ToolPlugin*> m_overlayPainters;
  bool m_geometryDirty = true;
  bool m_colorsDirty = false;
  QPoint m_pressPos, m_lastPos;
  bool m_dragging = false;
  bool m_toolHasMouse = false;
  int m_picked = -1;
  bool m_interacting = false;
  bool m_blending = true;
  bool m_exactTooSlow = false; ///< a full exact frame does not fit the frame budget
  FrameBudget m_budget{kFrameBudget};
  SplatMode m_lastMode = SplatMode::Exact;
  int m_lastSplats = 0;
  QElapsedTimer m_sincePaint; ///< from the end of paintGL to frameSwapped: the overhead
  QTimer m_settle;
  QString m_glError, m_glInfo;
};

} // namespace surfeltex
