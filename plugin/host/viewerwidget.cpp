#include "viewerwidget.h"

#include "picking.h"
#include "toolplugin.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace surfeltex {

ViewerWidget::ViewerWidget(SurfelScene* scene, QWidget* parent)
    : QOpenGLWidget(parent), m_scene(scene) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setMinimumSize(160, 120);
  connect(m_scene, &SurfelScene::geometryChanged, this, &ViewerWidget::onGeometryChanged);
  connect(m_scene, &SurfelScene::colorsChanged, this, &ViewerWidget::onColorsChanged);
  m_camera.setViewportSize(size());
  m_camera.setPreset(ViewPreset::Front);
  m_settle.setSingleShot(true);
  m_settle.setInterval(250);
  // What showing a frame costs after paintGL (Qt composes the window, the window system
  // copies it): the level of detail leaves that much of the frame budget free.
  connect(this, &QOpenGLWidget::frameSwapped, this, [this] {
    if (m_lastMode == SplatMode::Fast && m_sincePaint.isValid())
      m_budget.recordOverhead(double(m_sincePaint.nsecsElapsed()) * 1e-9);
    m_sincePaint.invalidate();
  });
  connect(&m_settle, &QTimer::timeout, this, [this] {
    m_interacting = false;
    update();
  });
  fitToView();
}

void ViewerWidget::markInteracting() {
  m_interacting = true;
  m_settle.start();
}

ViewerWidget::~ViewerWidget() {
  // The context outlives this destructor: stop it from calling back into a half-destroyed
  // object, then free the GL objects now.
  if (context() != nullptr) disconnect(context(), nullptr, this, nullptr);
  cleanup();
}

void ViewerWidget::cleanup() {
  if (!m_renderer.isInitialized() || context() == nullptr) return;
  makeCurrent();
  m_renderer.release();
  doneCurrent();
}

void ViewerWidget::setActiveTool(ToolPlugin* tool) {
  if (tool == m_activeTool) return;
  if (m_activeTool) m_activeTool->deactivate();
  m_activeTool = tool;
  if (m_activeTool) m_activeTool->activate();
  update();
}

void ViewerWidget::setOverlayPainters(std::vector<ToolPlugin*> painters) {
  m_overlayPainters = std::move(painters);
  update();
}

int ViewerWidget::pickAt(const QPointF& pos) const {
  return pickSurfel(m_scene->data(), m_camera.rayThrough(pos));
}

void ViewerWidget::fitToView() {
  m_camera.setViewportSize(size());
  if (!m_scene->isEmpty()) m_camera.fit(m_scene->boundsMin(), m_scene->boundsMax());
  update();
  emit cameraChanged();
}

void ViewerWidget::setViewPreset(ViewPreset preset) {
  m_camera.setPreset(preset);
  fitToView();
}

void ViewerWidget::initializeGL() {
  connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &ViewerWidget::cleanup,
          Qt::UniqueConnection);
  m_glInfo = m_renderer.glInfo();
  if (!m_renderer.initialize(&m_glError)) return;
  m_geometryDirty = true;
}

void ViewerWidget::setBlending(bool on) {
  if (on == m_blending) return;
  m_blending = on;
  update();
}

void ViewerWidget::setFrameBudget(double seconds) {
  m_budget = FrameBudget(seconds);
  m_exactTooSlow = false;
}

void ViewerWidget::resizeGL(int w, int h) {
  m_camera.setViewportSize(QSize(w, h));
  emit cameraChanged();
}

void ViewerWidget::paintGL() {
  if (m_geometryDirty) {
    m_renderer.upload(m_scene->data());
    m_geometryDirty = m_colorsDirty = false;
  } else if (m_colorsDirty) {
    m_renderer.uploadColors(m_scene->data());
    m_colorsDirty = false;
  }
  const qreal ratio = devicePixelRatioF();
  const QSize pixels(int(width() * ratio), int(height() * ratio));
  SplatMode mode = m_blending ? SplatMode::Blended : SplatMode::Exact;
  int level = -1;
  if (m_interacting) {
    mode = SplatMode::Exact;
    if (m_exactTooSlow) {
      mode = SplatMode::Fast;
      level = m_budget.chooseLevel(m_renderer.levels());
    }
  }
  QElapsedTimer timer;
  timer.start();
  m_lastSplats = m_renderer.render(m_camera, pixels, mode, level);
  m_lastMode = mode;
  // Frame times steer the level of detail; glFinish makes them the real cost.
  context()->functions()->glFinish();
  const double seconds = double(timer.nsecsElapsed()) * 1e-9;
  if (mode == SplatMode::Fast) m_budget.record(m_lastSplats, seconds);
  if (mode != SplatMode::Fast && level < 0) {
    // A blended frame is about three exact ones (two splat passes and a cheap one).
    const double exactSeconds = mode == SplatMode::Blended ? seconds / 2.0 : seconds;
    m_exactTooSlow = exactSeconds > m_budget.budget();
    // A full frame that takes long blocks the next drag: wait longer before drawing it.
    m_settle.setInterval(std::clamp(int(2000.0 * seconds), 250, 1500));
  }
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  if (!m_glError.isEmpty()) {
    painter.setPen(Qt::white);
    painter.drawText(rect(), Qt::AlignCenter, m_glError);
  }
  for (ToolPlugin* tool : m_overlayPainters) tool->paintOverlay(painter);
  painter.end();
  m_sincePaint.start();
}

void ViewerWidget::onGeometryChanged() {
  m_geometryDirty = true;
  m_picked = -1;
  fitToView();
}

void ViewerWidget::onColorsChanged() {
  m_colorsDirty = true;
  update();
}

void ViewerWidget::mousePressEvent(QMouseEvent* event) {
  if (m_activeTool && m_activeTool->mousePressEvent(event)) {
    m_toolHasMouse = true;
    update();
    return;
  }
  m_toolHasMouse = false;
  m_pressPos = m_lastPos = event->pos();
  m_dragging = false;
}

void ViewerWidget::mouseMoveEvent(QMouseEvent* event) {
  if (m_activeTool && (m_toolHasMouse || event->buttons() == Qt::NoButton) &&
      m_activeTool->mouseMoveEvent(event)) {
    update();
    return;
  }
  if (event->buttons() == Qt::NoButton || m_toolHasMouse) return;
  const QPoint delta = event->pos() - m_lastPos;
  if ((event->pos() - m_pressPos).manhattanLength() > 3) m_dragging = true;
  m_lastPos = event->pos();
  if (!m_dragging) return;
  const bool panning = (event->buttons() & (Qt::RightButton | Qt::MiddleButton)) ||
                       (event->modifiers() & Qt::ShiftModifier);
  if (panning)
    m_camera.pan(float(delta.x()), float(delta.y()));
  else if (event->buttons() & Qt::LeftButton)
    m_camera.orbit(float(delta.x()), float(delta.y()));
  markInteracting();
  update();
  emit cameraChanged();
}

void ViewerWidget::mouseReleaseEvent(QMouseEvent* event) {
  if (m_toolHasMouse) {
    m_toolHasMouse = false;
    if (m_activeTool) m_activeTool->mouseReleaseEvent(event);
    update();
    return;
  }
  if (m_activeTool && m_activeTool->mouseReleaseEvent(event)) {
    update();
    return;
  }
  if (event->button() == Qt::LeftButton && !m_dragging) {
    m_picked = pickAt(event->pos());
    emit surfelPicked(m_picked);
  }
  m_dragging = false;
}

void ViewerWidget::wheelEvent(QWheelEvent* event) {
  const float steps = float(event->angleDelta().y()) / 120.0f;
  m_camera.zoom(std::pow(0.85f, steps));
  markInteracting();
  update();
  emit cameraChanged();
}

void ViewerWidget::keyPressEvent(QKeyEvent* event) {
  if (m_activeTool && m_activeTool->keyPressEvent(event)) {
    update();
    return;
  }
  QOpenGLWidget::keyPressEvent(event);
}

} // namespace surfeltex
