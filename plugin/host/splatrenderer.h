#pragma once
/// @file splatrenderer.h
/// @brief OpenGL 3.3 core splat renderer: every surfel is drawn as a point sprite large
/// enough to cover its disc; the fragment shader intersects the pixel's view ray with
/// the disc (centre, normal, radius), discards pixels outside it and writes the exact
/// depth of the hit, so overlapping splats resolve per pixel. Lighting: a head light
/// (diffuse + a little specular), two-sided. Back-facing splats are culled.
/// All calls need the caller's OpenGL context current.

#include "camera.h"
#include "surfelscene.h"

#include <QColor>
#include <QOpenGLBuffer>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QString>

#include <memory>

namespace surfeltex {

class SplatRenderer : protected QOpenGLFunctions_3_3_Core {
public:
  SplatRenderer();
  ~SplatRenderer();
  SplatRenderer(const SplatRenderer&) = delete;
  SplatRenderer& operator=(const SplatRenderer&) = delete;

  /// Compiles the shaders. False (and `error`) if the context lacks OpenGL 3.3 core.
  bool initialize(QString* error);
  bool isInitialized() const { return m_initialized; }
  /// Uploads all attributes.
  void upload(const SurfelData& data);
  /// Uploads the colours only (same surfel count as the last upload()).
  void uploadColors(const SurfelData& data);
  /// Draws into the bound framebuffer; `viewportPixels` in device pixels. With
  /// `maxSplats` > 0 and more surfels than that, draws a fixed random subset of
  /// `maxSplats` surfels with radii scaled by sqrt(count / maxSplats) (level of detail
  /// while the user drags, so large models stay interactive).
  void render(const Camera& camera, const QSize& viewportPixels, const QColor& background,
              int maxSplats = 0);
  /// Frees the GL objects (the context must be current).
  void release();
  /// "OpenGL <version> (<renderer>)" of the current context.
  QString glInfo();

private:
  bool m_initialized = false;
  int m_count = 0;
  std::unique_ptr<QOpenGLShaderProgram> m_program;
  QOpenGLVertexArrayObject m_vao;
  QOpenGLBuffer m_positions{QOpenGLBuffer::VertexBuffer};
  QOpenGLBuffer m_normals{QOpenGLBuffer::VertexBuffer};
  QOpenGLBuffer m_radii{QOpenGLBuffer::VertexBuffer};
  QOpenGLBuffer m_colors{QOpenGLBuffer::VertexBuffer};
  QOpenGLBuffer m_order{QOpenGLBuffer::IndexBuffer}; ///< random permutation for the LOD subset
};

} // namespace surfeltex
