#pragma once
/// @file splatrenderer.h
/// @brief OpenGL 3.3 core splat renderer with three modes:
///  - Exact: every surfel is a point sprite large enough to cover its disc; the fragment
///    shader intersects the pixel's view ray with the disc (centre, normal, radius),
///    discards pixels outside it and writes the exact depth of the hit, so overlapping
///    splats resolve per pixel by the depth test.
///  - Blended: visibility-correct splat blending in three passes (after Botsch et al.,
///    "High-quality surface splatting on today's GPUs", 2005): (1) depth of the ray-cast
///    discs pushed back by epsilon (one radius of the splat), (2) every splat
///    within epsilon of the front surface adds weight * lit colour and weight (smooth
///    radial falloff) into an RGBA32F target, (3) a full-screen pass divides by the weight.
///    Overlapping splats of one surface blend smoothly; hidden ones never show through.
///  - Fast: a screen-aligned square point of the splat's projected size with the centre's
///    depth and per-splat lighting, no ray casting: the cheap mode while the view moves.
/// Lighting everywhere: a head light (diffuse + a little specular), two-sided; back-facing
/// splats are culled in the vertex shader. The surfels are stored once in the GPU in a
/// level-of-detail order (splatlod.h), so any level is one draw call of a prefix.
/// All calls need the caller's OpenGL context current.

#include "camera.h"
#include "splatlod.h"
#include "surfelscene.h"

#include <QColor>
#include <QOpenGLBuffer>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QString>

#include <memory>

namespace surfeltex {

enum class SplatMode { Fast, Exact, Blended };

class SplatRenderer : protected QOpenGLFunctions_3_3_Core {
public:
  SplatRenderer();
  ~SplatRenderer();
  SplatRenderer(const SplatRenderer&) = delete;
  SplatRenderer& operator=(const SplatRenderer&) = delete;

  /// Compiles the shaders. False (and `error`) if the context lacks OpenGL 3.3 core.
  bool initialize(QString* error);
  bool isInitialized() const { return m_initialized; }
  /// Uploads all attributes (and computes the levels of detail).
  void upload(const SurfelData& data);
  /// Uploads the colours only (same surfel count as the last upload()).
  void uploadColors(const SurfelData& data);
  /// Draws into the bound framebuffer; `viewportPixels` in device pixels. `level` < 0 or
  /// the last level: every surfel; else the spatially even subset of that level, with
  /// radii of at least its grid spacing so it covers the surface. Returns the splat count.
  int render(const Camera& camera, const QSize& viewportPixels, const QColor& background,
             SplatMode mode = SplatMode::Exact, int level = -1);
  /// The levels of detail of the uploaded surfels.
  const SplatLevels& levels() const { return m_levels; }
  /// Frees the GL objects (the context must be current).
  void release();
  /// "OpenGL <version> (<renderer>)" of the current context.
  QString glInfo();

private:
  void drawSplats(QOpenGLShaderProgram& program, const Camera& camera, const QSize& viewport,
                  int level);
  void ensureBlendTargets(const QSize& size);
  void releaseBlendTargets();

  bool m_initialized = false;
  int m_count = 0;
  SplatLevels m_levels;
  std::unique_ptr<QOpenGLShaderProgram> m_exact, m_fast, m_depth, m_accumulate, m_normalize;
  QOpenGLVertexArrayObject m_vao;
  QOpenGLVertexArrayObject m_emptyVao; ///< for the full-screen pass (core profile needs one)
  QOpenGLBuffer m_surfels{QOpenGLBuffer::VertexBuffer}; ///< position, radius, normal (LOD order)
  QOpenGLBuffer m_colors{QOpenGLBuffer::VertexBuffer};  ///< RGBA8 (LOD order)
  GLuint m_blendFbo = 0, m_accumTexture = 0, m_depthBuffer = 0;
  QSize m_blendSize;
};

} // namespace surfeltex
