#include "viewerwidget.h"

#include "toolplugin.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLWindow>
#include <QPainter>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QtMath>

#include <algorithm>
#include <cmath>

namespace surfeltex {

namespace {

/// How long the view must be still before the full-quality frame starts (ms).
constexpr int kSettleMilliseconds = 120;
/// A full frame cheaper than this is drawn at once; else in steps.
constexpr double kDirectFullFrameSeconds = 0.05;
/// Without a measurement: models above this many surfels are drawn in steps.
constexpr int kDirectFullFrameSurfels = 100000;
/// What one step of a full frame aims at.
constexpr double kStepSeconds = 0.02;
/// A surfel is visible when the surface drawn at its pixel is at most this many of its
/// radii in front of it.
constexpr float kVisibilityRadii = 4.0f;
/// Zooming stops this many typical splat radii in front of the surface.
constexpr float kMinimumSurfaceRadii = 6.0f;

float medianRadius(const SurfelData& data) {
  if (data.size() == 0) return 0.0f;
  std::vector<double> radii = data.cloud.radii;
  std::nth_element(radii.begin(), radii.begin() + std::ptrdiff_t(radii.size() / 2), radii.end());
  return float(radii[radii.size() / 2]);
}

} // namespace

/// The GL window inside the view: hands painting and input to its ViewerWidget. It never
/// takes the keyboard focus, so shortcuts and keys reach the widget tree as usual.
class GlSurface : public QOpenGLWindow {
public:
  explicit GlSurface(ViewerWidget* view) : QOpenGLWindow(NoPartialUpdate), m_view(view) {
    setFlag(Qt::WindowDoesNotAcceptFocus);
    connect(this, &QOpenGLWindow::frameSwapped, view, &ViewerWidget::onFrameSwapped);
  }

protected:
  void initializeGL() override { m_view->initializeGL(); }
  void resizeGL(int w, int h) override { m_view->resizeGL(w, h); }
  void paintGL() override { m_view->paintGL(); }
  void mousePressEvent(QMouseEvent* event) override {
    m_view->setFocus(Qt::MouseFocusReason);
    m_view->mousePressEvent(event);
  }
  void mouseMoveEvent(QMouseEvent* event) override { m_view->mouseMoveEvent(event); }
  void mouseReleaseEvent(QMouseEvent* event) override { m_view->mouseReleaseEvent(event); }
  void mouseDoubleClickEvent(QMouseEvent* event) override { m_view->mouseDoubleClickEvent(event); }
  void wheelEvent(QWheelEvent* event) override { m_view->wheelEvent(event); }
  bool event(QEvent* event) override {
    if (event->type() == QEvent::Leave) m_view->leaveEvent(event);
    return QOpenGLWindow::event(event);
  }

private:
  ViewerWidget* m_view;
};

/// A frame buffer with colour and depth textures.
struct ViewerWidget::Target {
  GLuint fbo = 0, colour = 0, depth = 0;
  QSize size;

  void ensure(QOpenGLFunctions_3_3_Core& gl, const QSize& wanted) {
    if (fbo != 0 && size == wanted) return;
    release(gl);
    size = wanted;
    gl.glGenTextures(1, &colour);
    gl.glBindTexture(GL_TEXTURE_2D, colour);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, size.width(), size.height(), 0, GL_RGBA,
                    GL_UNSIGNED_BYTE, nullptr);
    gl.glGenTextures(1, &depth);
    gl.glBindTexture(GL_TEXTURE_2D, depth);
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, size.width(), size.height(), 0,
                    GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    for (GLuint texture : {colour, depth}) {
      gl.glBindTexture(GL_TEXTURE_2D, texture);
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    gl.glBindTexture(GL_TEXTURE_2D, 0);
    gl.glGenFramebuffers(1, &fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour, 0);
    gl.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
  }
  void release(QOpenGLFunctions_3_3_Core& gl) {
    if (fbo != 0) gl.glDeleteFramebuffers(1, &fbo);
    if (colour != 0) gl.glDeleteTextures(1, &colour);
    if (depth != 0) gl.glDeleteTextures(1, &depth);
    fbo = colour = depth = 0;
    size = QSize();
  }
};

ViewerWidget::ViewerWidget(SurfelScene* scene, QWidget* parent)
    : QWidget(parent), m_scene(scene), m_gl(std::make_unique<QOpenGLFunctions_3_3_Core>()),
      m_display(std::make_unique<Target>()), m_pending(std::make_unique<Target>()) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setMinimumSize(160, 120);
  m_surface = new GlSurface(this);
  m_surface->setCursor(Qt::ArrowCursor);
  m_container = QWidget::createWindowContainer(m_surface, this);
  m_container->setFocusPolicy(Qt::NoFocus);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(m_container);
  connect(m_scene, &SurfelScene::geometryChanged, this, &ViewerWidget::onGeometryChanged);
  connect(m_scene, &SurfelScene::colorsChanged, this, &ViewerWidget::onColorsChanged);
  connect(m_scene, &SurfelScene::texturingChanged, this, &ViewerWidget::onTexturingChanged);
  m_camera.setViewportSize(size());
  m_camera.setPreset(ViewPreset::Front);
  m_settle.setSingleShot(true);
  m_settle.setInterval(kSettleMilliseconds);
  connect(&m_settle, &QTimer::timeout, this, &ViewerWidget::onSettled);
  m_stepTimer.setInterval(0);
  connect(&m_stepTimer, &QTimer::timeout, this, &ViewerWidget::stepFullFrame);
  m_clock.start();
  fitToView();
}

ViewerWidget::~ViewerWidget() {
  // The context outlives this object (the GL window goes with the container, after this
  // destructor): stop it from calling back, then free the GL objects now.
  if (QOpenGLContext* context = m_surface->context()) disconnect(context, nullptr, this, nullptr);
  releaseGL();
}

void ViewerWidget::releaseGL() {
  abortFullFrame();
  if (!m_glReady || m_surface->context() == nullptr) return;
  m_surface->makeCurrent();
  m_display->release(*m_gl);
  m_pending->release(*m_gl);
  m_renderer.release();
  m_surface->doneCurrent();
  m_glReady = false;
}

// --- state ---------------------------------------------------------------------------

void ViewerWidget::requestFrame() {
  if (m_surface) m_surface->update();
}

void ViewerWidget::invalidateFrame() {
  ++m_frameKey;
  requestFrame();
}

void ViewerWidget::markInteracting() {
  m_interacting = true;
  m_settle.start();
}

void ViewerWidget::setActiveTool(ToolPlugin* tool) {
  if (tool == m_activeTool) return;
  if (m_activeTool) m_activeTool->deactivate();
  m_activeTool = tool;
  if (m_activeTool) m_activeTool->activate();
  m_hovered = -1;
  m_surface->setCursor(m_activeTool ? Qt::CrossCursor : Qt::ArrowCursor);
  requestFrame();
}

void ViewerWidget::setOverlayPainters(std::vector<ToolPlugin*> painters) {
  m_overlayPainters = std::move(painters);
  requestFrame();
}

int ViewerWidget::pickAt(const QPointF& pos) const {
  return m_picker.pick(m_camera.rayThrough(pos)).surfel;
}

void ViewerWidget::fitToView() {
  m_hovered = -1;
  m_camera.setViewportSize(size());
  if (!m_scene->isEmpty()) m_camera.fit(m_scene->boundsMin(), m_scene->boundsMax());
  invalidateFrame();
  emit cameraChanged();
}

void ViewerWidget::setViewPreset(ViewPreset preset) {
  m_camera.setPreset(preset);
  fitToView();
}

void ViewerWidget::setView(const levelset::View& view) {
  m_camera.setView(view);
  fitToView();
}

void ViewerWidget::setBlending(bool on) {
  if (on == m_blending) return;
  m_blending = on;
  m_fullSeconds = -1.0;
  invalidateFrame();
}

void ViewerWidget::setTextured(bool on) {
  if (on == m_textured) return;
  m_textured = on;
  m_fullSeconds = -1.0;
  invalidateFrame();
}

SplatMode ViewerWidget::fullMode() const {
  if (m_textured && m_renderer.hasTexturing()) return SplatMode::Textured;
  return m_blending ? SplatMode::Blended : SplatMode::Exact;
}

void ViewerWidget::setLighting(bool on) {
  if (on == m_style.lighting) return;
  m_style.lighting = on;
  invalidateFrame();
}

void ViewerWidget::setRadiusScale(float scale) {
  scale = std::clamp(scale, 0.25f, 4.0f);
  if (scale == m_style.radiusScale) return;
  m_style.radiusScale = scale;
  invalidateFrame();
}

void ViewerWidget::setBackground(const QColor& colour) {
  if (!colour.isValid() || colour == m_style.background) return;
  m_style.background = colour;
  invalidateFrame();
}

void ViewerWidget::setShowFrameRate(bool on) {
  m_showFrameRate = on;
  requestFrame();
}

void ViewerWidget::setFrameBudget(double seconds) {
  m_budget = FrameBudget(seconds);
  m_exactTooSlow = false;
  m_fullSeconds = -1.0;
}

double ViewerWidget::frameRate() const {
  if (m_swapTimes.size() < 2) return 0.0;
  const double span = double(m_swapTimes.back() - m_swapTimes.front()) * 1e-9;
  return span > 0.0 ? double(m_swapTimes.size() - 1) / span : 0.0;
}

bool ViewerWidget::fullFrameShown() const {
  return m_glReady && m_displayFull && m_displayKey == m_frameKey;
}

void ViewerWidget::onGeometryChanged() {
  abortFullFrame();
  m_geometryDirty = true;
  m_picked = m_hovered = -1;
  m_fullSeconds = -1.0;
  m_exactTooSlow = false;
  m_picker.build(m_scene->data());
  m_camera.setMinimumSurfaceDistance(kMinimumSurfaceRadii * medianRadius(m_scene->data()));
  fitToView();
}

void ViewerWidget::onColorsChanged() {
  m_colorsDirty = true;
  invalidateFrame();
}

void ViewerWidget::onTexturingChanged() {
  m_texturingDirty = true;
  invalidateFrame();
}

// --- OpenGL --------------------------------------------------------------------------

QSize ViewerWidget::pixelSize() const {
  const qreal ratio = m_surface->devicePixelRatio();
  return {std::max(1, int(m_surface->width() * ratio)), std::max(1, int(m_surface->height() * ratio))};
}

void ViewerWidget::initializeGL() {
  connect(m_surface->context(), &QOpenGLContext::aboutToBeDestroyed, this, &ViewerWidget::releaseGL,
          Qt::UniqueConnection);
  m_glInfo = m_renderer.glInfo();
  if (!m_gl->initializeOpenGLFunctions()) {
    m_glError = QStringLiteral("cannot resolve the OpenGL 3.3 core functions");
    return;
  }
  if (!m_renderer.initialize(&m_glError)) return;
  m_glReady = true;
  m_geometryDirty = true;
}

void ViewerWidget::resizeGL(int, int) {
  m_camera.setViewportSize(size());
  invalidateFrame();
  emit cameraChanged();
}

bool ViewerWidget::fullFrameIsSlow() const {
  // A moving frame that took half the allowance says the full one of this view is slow
  // (close up, the splats' fill costs more than their number).
  if (m_quickSeconds > 0.5 * kDirectFullFrameSeconds) return true;
  if (m_fullSeconds >= 0.0) return m_fullSeconds > kDirectFullFrameSeconds;
  return m_scene->surfelCount() > kDirectFullFrameSurfels;
}

void ViewerWidget::renderQuickFrame(GLuint target) {
  SplatMode mode = SplatMode::Exact;
  int level = -1;
  if (m_exactTooSlow) {
    mode = SplatMode::Fast;
    level = m_budget.chooseLevel(m_renderer.levels());
  }
  const QSize pixels = pixelSize();
  const bool toDisplay = target == m_display->fbo;
  m_gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
  QElapsedTimer timer;
  timer.start();
  m_lastSplats = m_renderer.render(m_camera, pixels, mode, level, m_style);
  // Frame times steer the level of detail; glFinish makes them the real cost.
  m_gl->glFinish();
  const double seconds = double(timer.nsecsElapsed()) * 1e-9;
  m_quickSeconds = seconds;
  if (mode == SplatMode::Fast) m_budget.record(m_lastSplats, seconds);
  else m_exactTooSlow = seconds > m_budget.budget();
  m_lastMode = mode;
  m_lastMinRadius = m_renderer.minimumRadius(level, mode);
  m_depthSource = target;
  m_depthCamera = m_camera;
  if (!toDisplay) return;
  m_displayKey = m_frameKey;
  m_displayCamera = m_camera;
  m_displayFull = fullMode() == SplatMode::Exact && mode == SplatMode::Exact;
}

void ViewerWidget::renderFullFrame() {
  const QSize pixels = pixelSize();
  const SplatMode mode = fullMode();
  m_gl->glBindFramebuffer(GL_FRAMEBUFFER, m_display->fbo);
  QElapsedTimer timer;
  timer.start();
  m_lastSplats = m_renderer.render(m_camera, pixels, mode, -1, m_style);
  m_gl->glFinish();
  m_fullSeconds = double(timer.nsecsElapsed()) * 1e-9;
  m_quickSeconds = 0.0;
  // A blended frame is about two exact ones (two splat passes and a cheap one).
  m_exactTooSlow = (mode != SplatMode::Exact ? m_fullSeconds / 2.0 : m_fullSeconds) > m_budget.budget();
  m_lastMode = mode;
  m_lastMinRadius = 0.0f;
  m_displayKey = m_frameKey;
  m_displayCamera = m_camera;
  m_displayFull = true;
  m_depthSource = m_display->fbo;
  m_depthCamera = m_camera;
}

void ViewerWidget::startFullFrameSteps() {
  if (m_job) return;
  SplatFrame frame;
  frame.camera = m_camera;
  frame.size = pixelSize();
  frame.mode = fullMode();
  frame.style = m_style;
  m_pending->ensure(*m_gl, frame.size);
  frame.target = m_pending->fbo;
  m_renderer.begin(frame);
  m_job = frame;
  m_jobKey = m_frameKey;
  m_jobSeconds = 0.0;
  m_stepTimer.start();
}

void ViewerWidget::stepFullFrame() {
  if (!m_job || !m_glReady || m_jobKey != m_frameKey) return abortFullFrame();
  m_surface->makeCurrent();
  QElapsedTimer timer;
  timer.start();
  const int pass = m_job->pass;
  const bool done = m_renderer.step(*m_job, m_chunk);
  m_gl->glFinish();
  const double seconds = double(timer.nsecsElapsed()) * 1e-9;
  m_jobSeconds += seconds;
  // Steps of about kStepSeconds: the event loop runs between them.
  if (pass == m_job->pass && seconds > 0.0)
    m_chunk = std::clamp(int(double(m_chunk) * std::clamp(kStepSeconds / seconds, 0.5, 2.0)), 2000, 1 << 22);
  if (done) {
    std::swap(m_display, m_pending);
    m_lastSplats = m_job->splats;
    m_lastMode = m_job->mode;
    m_lastMinRadius = 0.0f;
    m_displayKey = m_jobKey;
    m_displayCamera = m_job->camera;
    m_displayFull = true;
    m_fullSeconds = m_jobSeconds;
    m_quickSeconds = 0.0;
    m_exactTooSlow =
        (m_job->mode != SplatMode::Exact ? m_jobSeconds / 2.0 : m_jobSeconds) > m_budget.budget();
    m_job.reset();
    m_stepTimer.stop();
    requestFrame();
  }
  m_surface->doneCurrent();
}

void ViewerWidget::onSettled() {
  m_interacting = false;
  if (!m_glReady || m_geometryDirty || m_colorsDirty || m_texturingDirty || !fullFrameIsSlow())
    return requestFrame();
  // The last moving frame stays on screen (the view has not changed since) while the full
  // one is drawn in steps.
  m_surface->makeCurrent();
  m_display->ensure(*m_gl, pixelSize());
  startFullFrameSteps();
  m_surface->doneCurrent();
}

void ViewerWidget::abortFullFrame() {
  m_job.reset();
  m_stepTimer.stop();
}

void ViewerWidget::paintGL() {
  const GLuint windowFbo = m_surface->defaultFramebufferObject();
  if (!m_glReady) {
    QPainter painter(m_surface);
    painter.fillRect(QRect(QPoint(0, 0), m_surface->size()), m_style.background);
    painter.setPen(Qt::white);
    painter.drawText(QRect(QPoint(0, 0), m_surface->size()), Qt::AlignCenter,
                     m_glError.isEmpty() ? tr("no OpenGL 3.3") : m_glError);
    return;
  }
  if (m_geometryDirty) {
    abortFullFrame();
    m_renderer.upload(m_scene->data());
    m_geometryDirty = m_colorsDirty = false;
  } else if (m_colorsDirty) {
    abortFullFrame();
    m_renderer.uploadColors(m_scene->data());
    m_colorsDirty = false;
  }
  if (m_texturingDirty) {
    abortFullFrame();
    m_renderer.uploadTexturing(m_scene->data());
  }
  m_texturingDirty = false;
  if (m_job && m_jobKey != m_frameKey) abortFullFrame();
  const QSize pixels = pixelSize();
  m_display->ensure(*m_gl, pixels);
  if (m_displayKey != m_frameKey && m_interacting) {
    // The view moves: straight into the window, no copy (its depth serves the overlays).
    renderQuickFrame(windowFbo);
  } else {
    if (m_displayKey != m_frameKey || (!m_displayFull && !m_job)) {
      if (fullFrameIsSlow()) {
        if (m_displayKey != m_frameKey) renderQuickFrame(m_display->fbo);
        startFullFrameSteps();
      } else {
        renderFullFrame();
      }
    }
    // The frame on screen: a copy of the display target.
    m_gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, m_display->fbo);
    m_gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, windowFbo);
    m_gl->glBlitFramebuffer(0, 0, m_display->size.width(), m_display->size.height(), 0, 0,
                            pixels.width(), pixels.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
    m_gl->glBindFramebuffer(GL_FRAMEBUFFER, windowFbo);
    m_depthSource = m_display->fbo;
    m_depthCamera = m_displayCamera;
  }
  QPainter painter(m_surface);
  paintOverlays(painter);
  painter.end();
  m_sincePaint.start();
}

void ViewerWidget::onFrameSwapped() {
  // What showing a frame costs after paintGL: the level of detail leaves that much of the
  // frame budget free.
  if (m_lastMode == SplatMode::Fast && m_sincePaint.isValid())
    m_budget.recordOverhead(double(m_sincePaint.nsecsElapsed()) * 1e-9);
  m_sincePaint.invalidate();
  const qint64 now = m_clock.nsecsElapsed();
  m_swapTimes.push_back(now);
  while (m_swapTimes.size() > 60 || (m_swapTimes.size() > 2 && now - m_swapTimes.front() > 2000000000))
    m_swapTimes.pop_front();
  emit frameShown();
}

void ViewerWidget::paintOverlays(QPainter& painter) {
  painter.setRenderHint(QPainter::Antialiasing);
  m_overlayPainter = &painter;
  for (ToolPlugin* tool : m_overlayPainters) tool->paintOverlay(painter);
  if (m_activeTool && m_hovered >= 0) {
    // The surfel a click would pick: a ring of its projected size.
    const QVector3D p = m_scene->data().position(std::size_t(m_hovered));
    if (const auto centre = m_camera.project(p)) {
      const float depth = QVector3D::dotProduct(p - m_camera.eye(), m_camera.forward());
      const float pixelsPerUnit = float(height()) * 0.5f /
                                  std::tan(qDegreesToRadians(m_camera.fieldOfViewY()) * 0.5f);
      const double radius = std::clamp(
          double(m_scene->data().radius(std::size_t(m_hovered)) * m_style.radiusScale * pixelsPerUnit /
                 std::max(depth, 1e-6f)),
          5.0, 60.0);
      painter.setBrush(Qt::NoBrush);
      painter.setPen(QPen(QColor(0, 0, 0, 160), 3.0));
      painter.drawEllipse(*centre, radius, radius);
      painter.setPen(QPen(QColor(255, 230, 0), 1.5));
      painter.drawEllipse(*centre, radius, radius);
    }
  }
  if (m_showFrameRate) {
    const QString text = tr("%1 fps  %2 splats  %3")
                             .arg(frameRate(), 0, 'f', 1)
                             .arg(m_lastSplats)
                             .arg(m_lastMode == SplatMode::Fast      ? tr("fast")
                                  : m_lastMode == SplatMode::Blended  ? tr("blended")
                                  : m_lastMode == SplatMode::Textured ? tr("textured")
                                                                      : tr("exact"));
    const QRect box = painter.fontMetrics().boundingRect(text).adjusted(-6, -3, 6, 3);
    const QRect placed = box.translated(8 - box.left(), 8 - box.top());
    painter.fillRect(placed, QColor(0, 0, 0, 150));
    painter.setPen(Qt::white);
    painter.drawText(placed, Qt::AlignCenter, text);
  }
  m_overlayPainter = nullptr;
}

float ViewerWidget::readDepth(const QPoint& devicePixel) {
  // Inside paintGL the context is current and a QPainter is active: read as native
  // painting. Elsewhere make the context current for the read.
  if (m_overlayPainter) m_overlayPainter->beginNativePainting();
  else m_surface->makeCurrent();
  GLint previous = 0;
  m_gl->glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  // Outside paintGL only the display target keeps a frame (the window's is swapped).
  m_gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, m_overlayPainter ? m_depthSource : m_display->fbo);
  float depth = 1.0f;
  m_gl->glReadPixels(devicePixel.x(), devicePixel.y(), 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, &depth);
  m_gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(previous));
  if (m_overlayPainter) m_overlayPainter->endNativePainting();
  else m_surface->doneCurrent();
  return depth;
}

bool ViewerWidget::isSurfelVisible(int index) {
  if (!m_glReady || index < 0 || index >= m_scene->surfelCount()) return false;
  if (m_displayKey != m_frameKey && !m_overlayPainter) {
    // No frame of the current view is kept: draw the one the view shows now.
    abortFullFrame();
    m_surface->makeCurrent();
    if (m_geometryDirty) {
      m_renderer.upload(m_scene->data());
      m_geometryDirty = m_colorsDirty = m_texturingDirty = false;
    }
    m_display->ensure(*m_gl, pixelSize());
    renderQuickFrame(m_display->fbo);
    m_surface->doneCurrent();
    requestFrame();
  }
  const Camera& camera = m_overlayPainter ? m_depthCamera : m_displayCamera;
  const QVector3D p = m_scene->data().position(std::size_t(index));
  const auto pos = camera.project(p);
  if (!pos || pos->x() < 0 || pos->y() < 0 || pos->x() >= camera.viewportSize().width() ||
      pos->y() >= camera.viewportSize().height())
    return false;
  const QSize pixels = pixelSize();
  const double sx = double(pixels.width()) / camera.viewportSize().width();
  const double sy = double(pixels.height()) / camera.viewportSize().height();
  const QPoint device(std::clamp(int(pos->x() * sx), 0, pixels.width() - 1),
                      std::clamp(int((camera.viewportSize().height() - pos->y()) * sy), 0, pixels.height() - 1));
  const float stored = readDepth(device);
  if (stored >= 1.0f) return false; // nothing drawn there: the surfel's own splat is culled
  // Eye-space depth of the stored value (perspective depth buffer).
  const float n = camera.nearPlane(), f = camera.farPlane();
  const float ndc = 2.0f * stored - 1.0f;
  const float surface = 2.0f * n * f / (f + n - ndc * (f - n));
  const float depth = QVector3D::dotProduct(p - camera.eye(), camera.forward());
  const float radius = std::max(m_scene->data().radius(std::size_t(index)) * m_style.radiusScale, m_lastMinRadius);
  // Neighbouring discs stick out in front of a surfel by up to a few radii at sharp
  // features (a spike's tip), so the surface drawn there may be that much nearer.
  return depth <= surface + kVisibilityRadii * radius + 1e-5f * camera.sceneRadius();
}

QImage ViewerWidget::grabFrame() {
  if (!m_glReady || !m_surface->isExposed()) return {};
  m_surface->makeCurrent();
  if (!fullFrameShown() || m_display->size != pixelSize()) {
    abortFullFrame();
    if (m_geometryDirty || m_colorsDirty || m_texturingDirty) {
      m_renderer.upload(m_scene->data());
      m_geometryDirty = m_colorsDirty = m_texturingDirty = false;
    }
    m_display->ensure(*m_gl, pixelSize());
    renderFullFrame();
  }
  const QSize pixels = m_display->size;
  QImage image(pixels, QImage::Format_RGBA8888);
  m_gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, m_display->fbo);
  m_gl->glPixelStorei(GL_PACK_ALIGNMENT, 4);
  m_gl->glReadPixels(0, 0, pixels.width(), pixels.height(), GL_RGBA, GL_UNSIGNED_BYTE, image.bits());
  image = image.mirrored(false, true).convertToFormat(QImage::Format_RGB32);
  image.setDevicePixelRatio(m_surface->devicePixelRatio());
  {
    QPainter painter(&image);
    m_depthSource = m_display->fbo; // depth reads in the overlays: the context is current
    m_depthCamera = m_displayCamera;
    paintOverlays(painter);
  }
  m_surface->doneCurrent();
  requestFrame();
  return image;
}

// --- input ---------------------------------------------------------------------------

void ViewerWidget::mousePressEvent(QMouseEvent* event) {
  m_pressPos = m_lastPos = event->localPos();
  m_pressButton = event->button();
  m_moved = false;
  m_drag = Drag::None;
  const bool navigateOnly = !m_activeTool || (event->modifiers() & Qt::ControlModifier);
  if (!navigateOnly && m_activeTool->mousePressEvent(event)) {
    m_drag = Drag::Tool;
    m_hovered = -1;
    requestFrame();
  }
}

void ViewerWidget::mouseMoveEvent(QMouseEvent* event) {
  const QPointF pos = event->localPos();
  if (event->buttons() == Qt::NoButton) {
    if (m_activeTool) m_activeTool->mouseMoveEvent(event);
    updateHover(pos);
    return;
  }
  if (m_drag == Drag::Tool) {
    m_activeTool->mouseMoveEvent(event);
    requestFrame();
    return;
  }
  const QPointF delta = pos - m_lastPos;
  m_lastPos = pos;
  if (!m_moved && (pos - m_pressPos).manhattanLength() > 3.0) m_moved = true;
  if (!m_moved) return;
  const bool panning = (event->buttons() & (Qt::RightButton | Qt::MiddleButton)) ||
                       (event->modifiers() & Qt::ShiftModifier);
  if (panning) {
    m_drag = Drag::Pan;
    m_camera.pan(float(delta.x()), float(delta.y()));
  } else if (event->buttons() & Qt::LeftButton) {
    m_drag = Drag::Orbit;
    m_camera.orbit(float(delta.x()), float(delta.y()));
  }
  m_hovered = -1;
  markInteracting();
  invalidateFrame();
  emit cameraChanged();
}

void ViewerWidget::mouseReleaseEvent(QMouseEvent* event) {
  const Drag drag = m_drag;
  const bool clicked = !m_moved && event->button() == Qt::LeftButton && m_pressButton == Qt::LeftButton;
  m_drag = Drag::None;
  m_moved = false;
  m_pressButton = Qt::NoButton;
  if (drag == Drag::Tool) {
    m_activeTool->mouseReleaseEvent(event);
    requestFrame();
    return;
  }
  if (!clicked) return;
  const bool navigateOnly = !m_activeTool || (event->modifiers() & Qt::ControlModifier);
  if (!navigateOnly && m_activeTool->mouseClickEvent(event)) {
    updateHover(event->localPos());
    requestFrame();
    return;
  }
  m_picked = pickAt(event->localPos());
  emit surfelPicked(m_picked);
}

void ViewerWidget::mouseDoubleClickEvent(QMouseEvent* event) {
  const bool navigateOnly = !m_activeTool || (event->modifiers() & Qt::ControlModifier);
  if (!navigateOnly || event->button() != Qt::LeftButton) {
    // In a tool's mode the second click of a double click is a click like the first.
    mousePressEvent(event);
    return;
  }
  // Navigate: centre on the surfel under the cursor, which becomes the orbit pivot.
  const Ray ray = m_camera.rayThrough(event->localPos());
  const PickHit hit = m_picker.pick(ray);
  m_pressButton = Qt::NoButton; // the release that follows is no click
  if (hit.surfel < 0) return;
  m_camera.centreOn(ray.origin + hit.distance * ray.direction);
  markInteracting();
  invalidateFrame();
  emit cameraChanged();
}

void ViewerWidget::wheelEvent(QWheelEvent* event) {
  const float steps = float(event->angleDelta().y()) / 120.0f;
  if (steps == 0.0f) return;
  // Zoom to the cursor: about the surface point under it, else about the point at the
  // target's depth; never closer to that surface than the minimum distance.
  const Ray ray = m_camera.rayThrough(event->position());
  const PickHit hit = m_picker.pick(ray);
  float surface = 0.0f;
  QVector3D point;
  if (hit.surfel >= 0) {
    surface = hit.distance;
    point = ray.origin + hit.distance * ray.direction;
  } else {
    const float along = std::max(QVector3D::dotProduct(ray.direction, m_camera.forward()), 1e-3f);
    point = ray.origin + (m_camera.distance() / along) * ray.direction;
  }
  m_camera.zoomAbout(point, std::pow(0.85f, steps), surface);
  m_hovered = -1;
  markInteracting();
  invalidateFrame();
  emit cameraChanged();
}

void ViewerWidget::keyPressEvent(QKeyEvent* event) {
  if (m_activeTool && m_activeTool->keyPressEvent(event)) {
    requestFrame();
    return;
  }
  QWidget::keyPressEvent(event);
}

void ViewerWidget::leaveEvent(QEvent*) {
  if (m_hovered >= 0) {
    m_hovered = -1;
    requestFrame();
  }
}

void ViewerWidget::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  m_camera.setViewportSize(size());
  invalidateFrame();
}

void ViewerWidget::updateHover(const QPointF& pos) {
  const int hovered = m_activeTool ? pickAt(pos) : -1;
  if (hovered == m_hovered) return;
  m_hovered = hovered;
  requestFrame();
}

} // namespace surfeltex
