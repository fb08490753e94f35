#pragma once
/// @file offscreenrenderer.h
/// @brief Renders a scene into an image without a window (own OpenGL 3.3 core context on
/// a QOffscreenSurface, framebuffer object): `--screenshot`, `--benchmark-frames`, tests.

#include "camera.h"
#include "surfelscene.h"

#include <QImage>
#include <QSize>
#include <QString>

#include <memory>

namespace surfeltex {

/// Sets the application's default surface format to OpenGL 3.3 core with a depth buffer.
/// Call before creating the QApplication.
void setDefaultSurfaceFormat();

class OffscreenRenderer {
public:
  OffscreenRenderer();
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Creates the context; false and `error` when OpenGL 3.3 core is not available.
  bool initialize(QString* error);
  void setScene(const SurfelData& data);
  void updateColors(const SurfelData& data);
  /// Renders one frame of `size` pixels seen by `camera` (its viewport is set to size).
  QImage render(Camera camera, const QSize& size);
  /// Renders `frames` frames (orbiting the camera a little each time) and returns frames
  /// per second, measured with glFinish after every frame. `maxSplats` as in
  /// SplatRenderer::render (0: every surfel).
  double benchmark(Camera camera, const QSize& size, int frames, int maxSplats = 0);
  QString glInfo() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace surfeltex
