#include "offscreenrenderer.h"

#include <QElapsedTimer>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>

#include <algorithm>
#include <vector>

namespace surfeltex {

void setDefaultSurfaceFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setSamples(0);
  QSurfaceFormat::setDefaultFormat(format);
}

struct OffscreenRenderer::Impl {
  QOpenGLContext context;
  QOffscreenSurface surface;
  SplatRenderer renderer;
  std::unique_ptr<QOpenGLFramebufferObject> fbo;
  QString info;

  void ensureFbo(const QSize& size) {
    if (fbo && fbo->size() == size) return;
    QOpenGLFramebufferObjectFormat format;
    format.setAttachment(QOpenGLFramebufferObject::Depth);
    fbo = std::make_unique<QOpenGLFramebufferObject>(size, format);
  }
  ~Impl() {
    if (context.makeCurrent(&surface)) {
      fbo.reset();
      renderer.release();
      context.doneCurrent();
    }
  }
};

OffscreenRenderer::OffscreenRenderer() : m_impl(std::make_unique<Impl>()) {}
OffscreenRenderer::~OffscreenRenderer() = default;

bool OffscreenRenderer::initialize(QString* error) {
  QSurfaceFormat format = QSurfaceFormat::defaultFormat();
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  m_impl->context.setFormat(format);
  if (!m_impl->context.create()) {
    if (error) *error = QStringLiteral("cannot create an OpenGL context");
    return false;
  }
  m_impl->surface.setFormat(m_impl->context.format());
  m_impl->surface.create();
  if (!m_impl->context.makeCurrent(&m_impl->surface)) {
    if (error) *error = QStringLiteral("cannot make the OpenGL context current");
    return false;
  }
  m_impl->info = m_impl->renderer.glInfo();
  return m_impl->renderer.initialize(error);
}

void OffscreenRenderer::setScene(const SurfelData& data) {
  m_impl->context.makeCurrent(&m_impl->surface);
  m_impl->renderer.upload(data);
}

void OffscreenRenderer::updateColors(const SurfelData& data) {
  m_impl->context.makeCurrent(&m_impl->surface);
  m_impl->renderer.uploadColors(data);
}

QImage OffscreenRenderer::render(Camera camera, const QSize& size, SplatMode mode, int level,
                                 const SplatStyle& style, int splatsPerStep) {
  m_impl->context.makeCurrent(&m_impl->surface);
  m_impl->ensureFbo(size);
  camera.setViewportSize(size);
  m_impl->fbo->bind();
  m_impl->renderer.render(camera, size, mode, level, style, splatsPerStep);
  // OpenGL's rows run bottom-up: flipped, the image's first row is the top of the view.
  QImage image = m_impl->fbo->toImage(true);
  m_impl->fbo->release();
  return image.convertToFormat(QImage::Format_RGB32);
}

OffscreenRenderer::BenchmarkResult OffscreenRenderer::benchmark(Camera camera, const QSize& size,
                                                                int frames, SplatMode mode,
                                                                int level, FrameBudget* budget) {
  m_impl->context.makeCurrent(&m_impl->surface);
  m_impl->ensureFbo(size);
  camera.setViewportSize(size);
  m_impl->fbo->bind();
  auto* f = m_impl->context.functions();
  m_impl->renderer.render(camera, size, mode, level); // warm-up
  f->glFinish();
  BenchmarkResult result;
  std::vector<double> seconds;
  for (int i = 0; i < frames; ++i) {
    camera.orbit(4.0f, 0.0f);
    QElapsedTimer timer;
    timer.start();
    const int drawLevel = budget ? budget->chooseLevel(m_impl->renderer.levels()) : level;
    result.splats = m_impl->renderer.render(camera, size, mode, drawLevel);
    f->glFinish();
    seconds.push_back(double(timer.nsecsElapsed()) * 1e-9);
    if (budget) budget->record(result.splats, seconds.back());
  }
  m_impl->fbo->release();
  std::nth_element(seconds.begin(), seconds.begin() + std::ptrdiff_t(seconds.size() / 2),
                   seconds.end());
  const double median = seconds.empty() ? 0.0 : seconds[seconds.size() / 2];
  result.medianFps = median > 0.0 ? 1.0 / median : 0.0;
  return result;
}

const SplatLevels& OffscreenRenderer::levels() const { return m_impl->renderer.levels(); }

bool OffscreenRenderer::hasTexturing() const { return m_impl->renderer.hasTexturing(); }

QString OffscreenRenderer::glInfo() const { return m_impl->info; }

} // namespace surfeltex
