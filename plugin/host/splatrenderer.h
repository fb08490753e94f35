#pragma once
/// @file splatrenderer.h
/// @brief OpenGL 3.3 core splat renderer with three modes:
///  - Exact: every surfel is a screen-aligned square large enough to cover its disc; the
///    fragment shader intersects the pixel's view ray with the disc (centre, normal,
///    radius), discards pixels outside it and writes the exact depth of the hit, so
///    overlapping splats resolve per pixel by the depth test.
///  - Blended: visibility-correct splat blending in three passes (after Botsch et al.,
///    "High-quality surface splatting on today's GPUs", 2005): (1) depth of the ray-cast
///    discs pushed back by epsilon (one radius of the splat), (2) every splat
///    within epsilon of the front surface adds weight * lit colour and weight (smooth
///    radial falloff) into an RGBA32F target, (3) a full-screen pass divides by the weight
///    and writes the front surface's depth into the target.
///    Overlapping splats of one surface blend smoothly; hidden ones never show through.
///  - Textured: the blended passes, each fragment's colour looked up in its surfel's texture
///    at the surfel's (u, v) plus its texture-space Jacobian (levelset/texturemap/
///    texture_jacobian.h, estimated from the neighbours at upload) times the fragment's
///    offset on the disc, filtered by textureGrad with the Jacobian's screen derivatives
///    (mipmapped GL textures, one sampler unit per texture ID), so texture detail finer than
///    a surfel shows. Surfels without coordinates or whose image is not loaded keep their
///    colour; without any, the mode draws as Blended.
///  - Fast: a screen-aligned square of the splat's projected size with the centre's
///    depth and per-splat lighting, no ray casting: the cheap mode while the view moves.
/// The squares are point sprites while every splat fits the point-size limit of the
/// OpenGL implementation (GL_POINT_SIZE_RANGE), else quads a geometry shader emits, so a
/// splat close to the eye is never clamped into a smaller square.
/// Lighting: a head light (diffuse + a little specular that blends towards white), two-
/// sided, at most the surfel's colour, so colours never saturate; or unlit (the colours as
/// stored). Back-facing splats are culled in the vertex shader. The surfels are stored
/// once in the GPU in a level-of-detail order (splatlod.h), so any level is one draw call
/// of a prefix. A frame can be drawn in steps of a bounded number of splats
/// (begin() / step()), so a slow full-quality frame never blocks the caller for long.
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

#include <array>
#include <memory>

namespace surfeltex {

enum class SplatMode { Fast, Exact, Blended, Textured };

/// The viewer's default background.
inline const QColor kDefaultBackground(40, 44, 52);

/// How splats look (the View menu's settings).
struct SplatStyle {
  bool lighting = true;     ///< head light; false: the surfels' colours as stored
  float radiusScale = 1.0f; ///< multiplies every splat radius
  QColor background = kDefaultBackground;
};

/// A frame drawn in steps: SplatRenderer::begin(), then step() until it returns true.
struct SplatFrame {
  Camera camera;             ///< its viewport is set to `size`
  QSize size;                ///< device pixels
  SplatMode mode = SplatMode::Exact;
  int level = -1;            ///< level of detail (< 0: every surfel)
  SplatStyle style;
  GLuint target = 0;         ///< framebuffer (colour + depth) that receives the frame
  // Progress, kept by the renderer.
  int pass = 0;
  int next = 0;              ///< first splat of the pass not drawn yet
  int splats = 0;            ///< splats of the level
  bool quads = false;        ///< splats as geometry-shader quads (some exceed the point limit)
  bool finished = false;
};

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
  /// Uploads what the textured mode draws (same surfel count as the last upload()): the
  /// texture coordinates, their Jacobians and the texture images data.textureImages names.
  /// Images that cannot be read are left out (their surfels keep their colours).
  void uploadTexturing(const SurfelData& data);
  /// True when the textured mode has coordinates and at least one image to draw.
  bool hasTexturing() const { return m_textureMask != 0; }
  /// Draws a whole frame into the bound framebuffer; `viewportPixels` in device pixels.
  /// `level` < 0 or the last level: every surfel; else the spatially even subset of that
  /// level, with radii of at least its grid spacing so it covers the surface.
  /// `splatsPerStep` > 0: through begin() and step()s of that many splats (the same image).
  /// Returns the splat count.
  int render(const Camera& camera, const QSize& viewportPixels, SplatMode mode = SplatMode::Exact,
             int level = -1, const SplatStyle& style = {}, int splatsPerStep = 0);
  /// Starts `frame`: clears its target (and the blending targets).
  void begin(SplatFrame& frame);
  /// Draws up to `maxSplats` more splats of `frame` (the last step also the blended
  /// frame's final pass); true when the frame is complete. Other GL work may come
  /// between steps, but only one blended frame may be in progress at a time.
  bool step(SplatFrame& frame, int maxSplats);
  /// Splats a frame of `level` draws.
  int splatCount(int level) const;
  /// The smallest splat radius drawn at `level` (its grid spacing times the cover factor).
  float minimumRadius(int level, SplatMode mode) const;
  /// The largest projected splat a point sprite can draw (pixels).
  float maxPointSize() const { return m_maxPointSize; }
  /// The levels of detail of the uploaded surfels.
  const SplatLevels& levels() const { return m_levels; }
  /// Frees the GL objects (the context must be current).
  void release();
  /// "OpenGL <version> (<renderer>)" of the current context.
  QString glInfo();

private:
  struct Programs {
    std::unique_ptr<QOpenGLShaderProgram> exact, depth, accumulate, textured, fast;
  };
  int clampLevel(int level) const;
  bool needsQuads(const SplatFrame& frame) const;
  QOpenGLShaderProgram& program(const SplatFrame& frame, int pass);
  void drawSplats(QOpenGLShaderProgram& program, const SplatFrame& frame, int first, int count);
  void normalize(const SplatFrame& frame);
  void ensureBlendTargets(const QSize& size);
  void releaseBlendTargets();
  void releaseTextures();
  bool blends(const SplatFrame& frame) const;
  bool drawsTextures(const SplatFrame& frame) const;

  bool m_initialized = false;
  int m_count = 0;
  SplatLevels m_levels;
  float m_maxRadius = 0.0f;       ///< largest surfel radius
  QVector3D m_boundsCentre;       ///< bounding sphere of the surfel centres
  float m_boundsRadius = 0.0f;
  float m_maxPointSize = 64.0f;
  Programs m_points, m_quads;
  std::unique_ptr<QOpenGLShaderProgram> m_normalize;
  QOpenGLVertexArrayObject m_vao;
  QOpenGLVertexArrayObject m_emptyVao; ///< for the full-screen pass (core profile needs one)
  QOpenGLBuffer m_surfels{QOpenGLBuffer::VertexBuffer}; ///< position, radius, normal (LOD order)
  QOpenGLBuffer m_colors{QOpenGLBuffer::VertexBuffer};  ///< RGBA8 (LOD order)
  QOpenGLBuffer m_texturing{QOpenGLBuffer::VertexBuffer}; ///< (u, v), texture ID, Jacobian (LOD order)
  std::array<GLuint, 8> m_textures{};  ///< mipmapped image per texture ID, 0 where none
  unsigned m_textureMask = 0;          ///< bit per texture ID with an image
  GLuint m_blendFbo = 0, m_accumTexture = 0, m_depthTexture = 0;
  QSize m_blendSize;
};

} // namespace surfeltex
