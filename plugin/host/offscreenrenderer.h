#pragma once
/// @file offscreenrenderer.h
/// @brief Renders a scene into an image without a window (own OpenGL 3.3 core context on
/// a QOffscreenSurface, framebuffer object): `--screenshot`, `--benchmark-frames`, tests.

#include "camera.h"
#include "splatlod.h"
#include "splatrenderer.h"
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
  /// Renders one frame of `size` pixels seen by `camera` (its viewport is set to size),
  /// upright (the first image row is the top of the view). `level` as in
  /// SplatRenderer::render (< 0: every surfel). `splatsPerStep` > 0 draws the frame in
  /// steps of that many splats, as the view does.
  QImage render(Camera camera, const QSize& size, SplatMode mode = SplatMode::Blended,
                int level = -1, const SplatStyle& style = {}, int splatsPerStep = 0);

  struct BenchmarkResult {
    double medianFps = 0.0; ///< 1 / median frame time
    int splats = 0;         ///< splats drawn in the last frame
  };
  /// Renders `frames` frames (orbiting the camera a little each time), timing each with
  /// glFinish. With `budget`, every frame draws the level the budget chooses and reports
  /// its time to it (what the view does while the user drags); else `level`.
  BenchmarkResult benchmark(Camera camera, const QSize& size, int frames, SplatMode mode,
                            int level = -1, FrameBudget* budget = nullptr);
  /// The levels of detail of the scene.
  const SplatLevels& levels() const;
  /// Whether the scene has texture coordinates and images for SplatMode::Textured.
  bool hasTexturing() const;
  QString glInfo() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace surfeltex
