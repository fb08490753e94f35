#include "splatrenderer.h"

#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/texture_jacobian.h"

#include <QImage>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QtMath>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace surfeltex {

namespace {

/// A level of detail draws its splats with radii of at least this many grid spacings
/// (discs; fast splats are squares of the disc's diameter and need less).
constexpr float kLodCoverDisc = 1.25f;
constexpr float kLodCoverSquare = 1.0f;
/// Blended mode: splats closer than this many of their radii behind the front surface
/// belong to it and are blended.
constexpr float kBlendEpsilon = 1.0f;

enum Pass { kSplatPass = 0, kAccumulatePass = 1, kNormalizePass = 2 };

struct GpuSurfel {
  float position[3];
  float radius;
  float normal[3];
};

/// What the textured mode reads per surfel; a texture ID of -1: the surfel's colour.
struct GpuTexturing {
  float uv[2];
  float textureId;
  float gradientU[3]; ///< d u / d x on the surface (model coordinates)
  float gradientV[3];
};
constexpr int kTextureUnits = 8;

// What a splat carries from the vertex stage to the fragments (constant over a splat).
const char* const kSplatBlock = R"(
#ifdef FAST
#define SPLAT_MEMBERS flat vec3 color;
#elif defined(TEXTURED)
#define SPLAT_MEMBERS flat vec3 center; flat vec3 normal; flat float radius; flat vec3 color; \
  flat vec3 uvId; flat vec3 gradientU; flat vec3 gradientV;
#else
#define SPLAT_MEMBERS flat vec3 center; flat vec3 normal; flat float radius; flat vec3 color;
#endif
#ifdef QUADS
#define FRAGMENT_BLOCK SplatQuad
#else
#define FRAGMENT_BLOCK Splat
#endif
)";

// Head light, at most the surfel's colour; the highlight blends towards white.
const char* const kShading = R"(
uniform bool uLighting;
vec3 shade(vec3 base, vec3 n, vec3 toEye) {
  if (!uLighting) return base;
  if (dot(n, toEye) < 0.0) n = -n;
  float diffuse = max(dot(n, toEye), 0.0);
  vec3 h = normalize(toEye + vec3(0.3, 0.4, 1.0));
  float specular = pow(max(dot(n, h), 0.0), 40.0);
  vec3 lit = base * (0.35 + 0.6 * diffuse);
  return lit + 0.12 * specular * (vec3(1.0) - lit);
}
)";

const char* const kVertexShader = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aRadius;
layout(location = 2) in vec3 aNormal;
layout(location = 3) in vec3 aColor;
#ifdef TEXTURED
layout(location = 4) in vec3 aUvId;      // u, v, texture ID (-1: none)
layout(location = 5) in vec3 aGradientU;
layout(location = 6) in vec3 aGradientV;
#endif
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform float uPixelScale;   // pixels per unit length at distance 1
uniform float uMaxPointSize;
uniform float uMinRadius;    // > 0 when a level of detail is drawn
uniform float uRadiusScale;
uniform vec2 uTanHalfFov;    // tan of half the horizontal / vertical field of view
uniform float uNearPlane;
out Splat {
  SPLAT_MEMBERS
#ifdef QUADS
  flat float size;           // side of the square in pixels, 0: culled
#endif
} vs;
void main() {
  vec4 eye = uModelView * vec4(aPosition, 1.0);
  vec3 n = normalize(mat3(uModelView) * aNormal);
  float radius = max(aRadius * uRadiusScale, uMinRadius);
  gl_Position = uProjection * eye;
  float size = 0.0;
  vs.color = vec3(0.0);
#ifndef FAST
  vs.center = eye.xyz;
  vs.normal = n;
  vs.radius = radius;
#endif
#ifdef TEXTURED
  // The view is rigid: a gradient turns with the surface.
  vs.uvId = aUvId;
  vs.gradientU = mat3(uModelView) * aGradientU;
  vs.gradientV = mat3(uModelView) * aGradientV;
#endif
  // Culled: back faces, and splats whose bounding sphere lies outside the view (a quad
  // is drawn whatever its centre; beside the view and near the eye it would be huge).
  vec2 side = (abs(eye.xy) + eye.z * uTanHalfFov) * inversesqrt(1.0 + uTanHalfFov * uTanHalfFov);
  bool outside = side.x > radius || side.y > radius || -eye.z + radius < uNearPlane;
  if ((dot(n, eye.xyz) > 0.0 && -eye.z > radius) || outside) { // outside the clip volume
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
  } else {
#ifdef FAST
    size = 2.0 * radius * uPixelScale / max(-eye.z, 1e-6);
    vs.color = shade(aColor, n, normalize(-eye.xyz));
#else
    // Bound of the disc's projection: its bounding sphere seen at the nearest depth,
    // widened for the perspective stretch off the axis (1 / cos^2 of the angle), plus one
    // pixel so every pixel centre the disc covers lies inside the square.
    float depth = max(-eye.z - radius, 1e-6);
    float cosine = max(-eye.z, 1e-6) / max(length(eye.xyz), 1e-6);
    size = 2.0 * radius * uPixelScale / (depth * cosine * cosine) + 1.0;
    vs.color = aColor;
#endif
  }
#ifdef QUADS
  vs.size = size;
#else
  gl_PointSize = clamp(size, 1.0, uMaxPointSize);
#endif
}
)";

// Expands a splat into a screen-aligned square of any size (two triangles).
const char* const kQuadGeometryShader = R"(
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 uViewport;
in Splat {
  SPLAT_MEMBERS
  flat float size;
} vs[];
out SplatQuad {
  SPLAT_MEMBERS
} gs;
void main() {
  if (vs[0].size <= 0.0) return;
  vec4 c = gl_in[0].gl_Position;
  vec2 extent = vec2(vs[0].size) / uViewport * c.w; // half the side, in clip units
  const vec2 corners[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
  for (int k = 0; k < 4; ++k) {
    gl_Position = vec4(c.xy + corners[k] * extent, c.zw);
    gs.color = vs[0].color;
#ifndef FAST
    gs.center = vs[0].center;
    gs.normal = vs[0].normal;
    gs.radius = vs[0].radius;
#endif
#ifdef TEXTURED
    gs.uvId = vs[0].uvId;
    gs.gradientU = vs[0].gradientU;
    gs.gradientV = vs[0].gradientV;
#endif
    EmitVertex();
  }
  EndPrimitive();
}
)";

// Ray-cast disc: PASS 0 exact, 1 depth pushed back by epsilon, 2 weighted accumulation.
const char* const kDiscFragmentShader = R"(
in FRAGMENT_BLOCK {
  SPLAT_MEMBERS
} s;
uniform vec2 uViewport;      // device pixels
uniform vec2 uTanHalfFov;    // tan of half the horizontal / vertical field of view
uniform mat4 uProjection;
uniform float uEpsilon;      // in splat radii
out vec4 fragColor;
#ifdef TEXTURED
uniform sampler2D uTextures[8];
// GLSL 3.30 indexes sampler arrays by constants only.
vec3 lookUp(int id, vec2 uv, vec2 dx, vec2 dy) {
  switch (id) {
  case 0: return textureGrad(uTextures[0], uv, dx, dy).rgb;
  case 1: return textureGrad(uTextures[1], uv, dx, dy).rgb;
  case 2: return textureGrad(uTextures[2], uv, dx, dy).rgb;
  case 3: return textureGrad(uTextures[3], uv, dx, dy).rgb;
  case 4: return textureGrad(uTextures[4], uv, dx, dy).rgb;
  case 5: return textureGrad(uTextures[5], uv, dx, dy).rgb;
  case 6: return textureGrad(uTextures[6], uv, dx, dy).rgb;
  default: return textureGrad(uTextures[7], uv, dx, dy).rgb;
  }
}
#endif
void main() {
  vec2 ndc = gl_FragCoord.xy / uViewport * 2.0 - 1.0;
  vec3 dir = normalize(vec3(ndc * uTanHalfFov, -1.0));
  float denom = dot(dir, s.normal);
#ifdef TEXTURED
  // (u, v) on the disc's plane and its screen derivatives, before any fragment is
  // discarded: every pixel of the square lies on the plane, so the derivatives are the
  // Jacobian's (a grazing plane is taken at a bounded slope).
  float safeDenom = denom < 0.0 ? min(denom, -0.05) : max(denom, 0.05);
  vec3 onPlane = (dot(s.center, s.normal) / safeDenom) * dir - s.center;
  vec2 uv = s.uvId.xy + vec2(dot(s.gradientU, onPlane), dot(s.gradientV, onPlane));
  vec2 uvDx = dFdx(uv), uvDy = dFdy(uv);
#endif
  if (abs(denom) < 1e-5) discard;
  vec3 hit = (dot(s.center, s.normal) / denom) * dir;
  vec3 d = hit - s.center;
  float r2 = dot(d, d) / (s.radius * s.radius);
  if (r2 > 1.0) discard;
#if PASS == 1
  hit += dir * (uEpsilon * s.radius);
#endif
  vec4 clip = uProjection * vec4(hit, 1.0);
  gl_FragDepth = clamp(0.5 * clip.z / clip.w + 0.5, 0.0, 1.0);
#if PASS == 1
  fragColor = vec4(0.0);
#else
#ifdef TEXTURED
  vec3 base = s.uvId.z >= 0.0 ? lookUp(int(s.uvId.z + 0.5), uv, uvDx, uvDy) : s.color;
#else
  vec3 base = s.color;
#endif
  vec3 color = shade(base, s.normal, -dir);
#if PASS == 2
  float w = 1.0 - r2;
  w = 1e-3 + w * w;          // smooth falloff to the rim, never 0 inside the disc
  fragColor = vec4(color * w, w);
#else
  fragColor = vec4(color, 1.0);
#endif
#endif
}
)";

const char* const kFastFragmentShader = R"(
in FRAGMENT_BLOCK {
  SPLAT_MEMBERS
} s;
out vec4 fragColor;
void main() { fragColor = vec4(s.color, 1.0); }
)";

const char* const kFullScreenVertexShader = R"(
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// Blended pass 3: the weighted mean colour and the front surface's depth.
const char* const kNormalizeFragmentShader = R"(
uniform sampler2D uAccum;
uniform sampler2D uDepth;
uniform vec3 uBackground;
out vec4 fragColor;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 sum = texelFetch(uAccum, p, 0);
  gl_FragDepth = texelFetch(uDepth, p, 0).r;
  fragColor = sum.a > 0.0 ? vec4(sum.rgb / sum.a, 1.0) : vec4(uBackground, 1.0);
}
)";

std::unique_ptr<QOpenGLShaderProgram> buildProgram(const QByteArray& defines, const char* vertex,
                                                   const char* geometry, const char* fragment,
                                                   QString* error) {
  const QByteArray header =
      QByteArrayLiteral("#version 330 core\n") + defines + kSplatBlock + kShading;
  auto program = std::make_unique<QOpenGLShaderProgram>();
  if (!program->addShaderFromSourceCode(QOpenGLShader::Vertex, header + vertex) ||
      (geometry && !program->addShaderFromSourceCode(QOpenGLShader::Geometry, header + geometry)) ||
      !program->addShaderFromSourceCode(QOpenGLShader::Fragment, header + fragment) ||
      !program->link()) {
    if (error) *error = QStringLiteral("shader error: ") + program->log();
    return nullptr;
  }
  return program;
}

} // namespace

SplatRenderer::SplatRenderer() = default;
SplatRenderer::~SplatRenderer() = default;

bool SplatRenderer::initialize(QString* error) {
  QOpenGLContext* context = QOpenGLContext::currentContext();
  if (context == nullptr) {
    if (error) *error = QStringLiteral("no current OpenGL context");
    return false;
  }
  const QSurfaceFormat format = context->format();
  if (format.version() < qMakePair(3, 3)) {
    if (error)
      *error = QStringLiteral("OpenGL 3.3 is needed, the context has %1.%2")
                   .arg(format.majorVersion())
                   .arg(format.minorVersion());
    return false;
  }
  if (!initializeOpenGLFunctions()) {
    if (error) *error = QStringLiteral("cannot resolve the OpenGL 3.3 core functions");
    return false;
  }
  bool ok = true;
  for (const bool quads : {false, true}) {
    Programs& p = quads ? m_quads : m_points;
    const QByteArray variant = quads ? QByteArrayLiteral("#define QUADS 1\n") : QByteArray();
    const char* geometry = quads ? kQuadGeometryShader : nullptr;
    p.exact = buildProgram(variant + "#define PASS 0\n", kVertexShader, geometry, kDiscFragmentShader, error);
    p.depth = buildProgram(variant + "#define PASS 1\n", kVertexShader, geometry, kDiscFragmentShader, error);
    p.accumulate =
        buildProgram(variant + "#define PASS 2\n", kVertexShader, geometry, kDiscFragmentShader, error);
    p.textured = buildProgram(variant + "#define PASS 2\n#define TEXTURED 1\n", kVertexShader, geometry,
                              kDiscFragmentShader, error);
    p.fast = buildProgram(variant + "#define FAST 1\n", kVertexShader, geometry, kFastFragmentShader, error);
    ok = ok && p.exact && p.depth && p.accumulate && p.textured && p.fast;
  }
  m_normalize = buildProgram("", kFullScreenVertexShader, nullptr, kNormalizeFragmentShader, error);
  if (!ok || !m_normalize) {
    m_points = {}, m_quads = {}, m_normalize.reset();
    return false;
  }
  GLfloat sizeRange[2] = {1.0f, 64.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, sizeRange);
  m_maxPointSize = sizeRange[1];
  m_vao.create();
  m_emptyVao.create();
  for (QOpenGLBuffer* buffer : {&m_surfels, &m_colors, &m_texturing}) {
    buffer->create();
    buffer->setUsagePattern(QOpenGLBuffer::StaticDraw);
  }
  m_initialized = true;
  return true;
}

void SplatRenderer::upload(const SurfelData& data) {
  if (!m_initialized) return;
  m_count = static_cast<int>(data.size());
  m_levels = buildSplatLevels(data);
  std::vector<GpuSurfel> surfels(data.size());
  QVector3D lo, hi;
  m_maxRadius = 0.0f;
  for (std::size_t k = 0; k < surfels.size(); ++k) {
    const std::size_t i = m_levels.order[k];
    const QVector3D p = data.position(i);
    const QVector3D n = data.normal(i);
    surfels[k] = {{p.x(), p.y(), p.z()}, data.radius(i), {n.x(), n.y(), n.z()}};
    m_maxRadius = std::max(m_maxRadius, data.radius(i));
    for (int a = 0; a < 3; ++a) {
      lo[a] = k == 0 ? p[a] : std::min(lo[a], p[a]);
      hi[a] = k == 0 ? p[a] : std::max(hi[a], p[a]);
    }
  }
  m_boundsCentre = 0.5f * (lo + hi);
  m_boundsRadius = 0.5f * (hi - lo).length();
  QOpenGLVertexArrayObject::Binder binder(&m_vao);
  m_surfels.bind();
  m_surfels.allocate(surfels.data(), static_cast<int>(surfels.size() * sizeof(GpuSurfel)));
  const auto stride = GLsizei(sizeof(GpuSurfel));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(GpuSurfel, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(GpuSurfel, radius)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(GpuSurfel, normal)));
  m_surfels.release();
  m_colors.bind();
  m_colors.allocate(static_cast<int>(data.size() * 4));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, 4, nullptr);
  m_colors.release();
  m_texturing.bind();
  m_texturing.allocate(static_cast<int>(data.size() * sizeof(GpuTexturing)));
  const auto texturingStride = GLsizei(sizeof(GpuTexturing));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 3, GL_FLOAT, GL_FALSE, texturingStride,
                        reinterpret_cast<const void*>(offsetof(GpuTexturing, uv)));
  glEnableVertexAttribArray(5);
  glVertexAttribPointer(5, 3, GL_FLOAT, GL_FALSE, texturingStride,
                        reinterpret_cast<const void*>(offsetof(GpuTexturing, gradientU)));
  glEnableVertexAttribArray(6);
  glVertexAttribPointer(6, 3, GL_FLOAT, GL_FALSE, texturingStride,
                        reinterpret_cast<const void*>(offsetof(GpuTexturing, gradientV)));
  m_texturing.release();
  uploadColors(data);
  uploadTexturing(data);
}

void SplatRenderer::uploadTexturing(const SurfelData& data) {
  if (!m_initialized) return;
  if (static_cast<int>(data.size()) != m_count) return upload(data);
  releaseTextures();
  std::vector<GpuTexturing> texturing(data.size(), GpuTexturing{{0.0f, 0.0f}, -1.0f, {0, 0, 0}, {0, 0, 0}});
  if (!data.uvs.empty()) {
    for (int id = 0; id < kTextureUnits; ++id) {
      const QString& path = data.textureImages[std::size_t(id)];
      if (path.isEmpty()) continue;
      const QImage image = QImage(path).convertToFormat(QImage::Format_RGBA8888);
      if (image.isNull()) continue;
      GLuint texture = 0;
      glGenTextures(1, &texture);
      glBindTexture(GL_TEXTURE_2D, texture);
      // Row 0 of the image (v = 0) at t = 0: the texture coordinates need no flip.
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width(), image.height(), 0, GL_RGBA,
                   GL_UNSIGNED_BYTE, image.constBits());
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT); // across the seam u = 0 / 1
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      glBindTexture(GL_TEXTURE_2D, 0);
      m_textures[std::size_t(id)] = texture;
      m_textureMask |= 1u << id;
    }
  }
  if (m_textureMask != 0) {
    const std::size_t n = data.size();
    std::vector<levelset::Vec2> uvs(n);
    for (std::size_t i = 0; i < n; ++i) uvs[i] = levelset::Vec2(data.uvs[i].x(), data.uvs[i].y());
    const std::vector<std::uint8_t> ids =
        data.source ? levelset::surfels::stored_texture_ids(*data.source) : std::vector<std::uint8_t>(n, 0);
    const std::vector<levelset::texturemap::UvGradient> gradients = levelset::texturemap::estimate_uv_gradients(
        data.cloud.positions, data.cloud.normals, uvs, ids.size() == n ? ids : std::vector<std::uint8_t>(n, 0));
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = m_levels.order[k];
      const int id = ids.size() == n ? ids[i] : 0;
      if ((m_textureMask & (1u << id)) == 0) continue;
      const auto& g = gradients[i];
      texturing[k] = {{float(uvs[i].x), float(uvs[i].y)},
                      float(id),
                      {float(g.u.x), float(g.u.y), float(g.u.z)},
                      {float(g.v.x), float(g.v.y), float(g.v.z)}};
    }
  }
  m_texturing.bind();
  m_texturing.write(0, texturing.data(), static_cast<int>(texturing.size() * sizeof(GpuTexturing)));
  m_texturing.release();
}

void SplatRenderer::releaseTextures() {
  for (GLuint& texture : m_textures)
    if (texture != 0) glDeleteTextures(1, &texture), texture = 0;
  m_textureMask = 0;
}

bool SplatRenderer::blends(const SplatFrame& frame) const {
  return frame.mode == SplatMode::Blended || frame.mode == SplatMode::Textured;
}

bool SplatRenderer::drawsTextures(const SplatFrame& frame) const {
  return frame.mode == SplatMode::Textured && m_textureMask != 0;
}

void SplatRenderer::uploadColors(const SurfelData& data) {
  if (!m_initialized || static_cast<int>(data.size()) != m_count) return upload(data);
  std::vector<std::uint8_t> rgba(data.size() * 4);
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Rgb& c = data.colors[m_levels.order[k]];
    rgba[4 * k] = c[0], rgba[4 * k + 1] = c[1], rgba[4 * k + 2] = c[2], rgba[4 * k + 3] = 255;
  }
  m_colors.bind();
  m_colors.write(0, rgba.data(), static_cast<int>(rgba.size()));
  m_colors.release();
}

int SplatRenderer::clampLevel(int level) const {
  const int last = static_cast<int>(m_levels.ends.size()) - 1;
  return level < 0 || level > last ? last : level;
}

int SplatRenderer::splatCount(int level) const {
  return m_levels.ends.empty() ? 0 : m_levels.ends[std::size_t(clampLevel(level))];
}

float SplatRenderer::minimumRadius(int level, SplatMode mode) const {
  if (m_levels.cell.empty()) return 0.0f;
  const float cover = mode == SplatMode::Fast ? kLodCoverSquare : kLodCoverDisc;
  return cover * m_levels.cell[std::size_t(clampLevel(level))];
}

bool SplatRenderer::needsQuads(const SplatFrame& frame) const {
  // The largest square a splat of this frame can need: the largest radius at the
  // smallest depth any surfel can have, stretched by the widest angle off the axis.
  const Camera& camera = frame.camera;
  const float radius =
      std::max(m_maxRadius * frame.style.radiusScale, minimumRadius(frame.level, frame.mode));
  const float toCentre = (m_boundsCentre - camera.eye()).length();
  const float depth = std::max(toCentre - m_boundsRadius - radius, camera.nearPlane());
  const float tanY = std::tan(qDegreesToRadians(camera.fieldOfViewY()) * 0.5f);
  const float tanX = tanY * float(frame.size.width()) / float(std::max(frame.size.height(), 1));
  const float cosine2 = 1.0f / (1.0f + tanX * tanX + tanY * tanY);
  const float pixelScale = float(frame.size.height()) * 0.5f / tanY;
  return 2.0f * radius * pixelScale / (depth * cosine2) + 1.0f > m_maxPointSize;
}

QOpenGLShaderProgram& SplatRenderer::program(const SplatFrame& frame, int pass) {
  Programs& p = frame.quads ? m_quads : m_points;
  if (frame.mode == SplatMode::Fast) return *p.fast;
  if (frame.mode == SplatMode::Exact) return *p.exact;
  if (pass == kSplatPass) return *p.depth;
  return drawsTextures(frame) ? *p.textured : *p.accumulate;
}

void SplatRenderer::drawSplats(QOpenGLShaderProgram& program, const SplatFrame& frame, int first,
                               int count) {
  const Camera& camera = frame.camera;
  const QSize& viewport = frame.size;
  const float tanY = std::tan(qDegreesToRadians(camera.fieldOfViewY()) * 0.5f);
  const float aspect = float(viewport.width()) / float(std::max(viewport.height(), 1));
  program.bind();
  program.setUniformValue("uModelView", camera.viewMatrix());
  program.setUniformValue("uProjection", camera.projectionMatrix());
  program.setUniformValue("uPixelScale", float(viewport.height()) * 0.5f / tanY);
  program.setUniformValue("uMaxPointSize", m_maxPointSize);
  program.setUniformValue("uMinRadius", minimumRadius(frame.level, frame.mode));
  program.setUniformValue("uRadiusScale", frame.style.radiusScale);
  program.setUniformValue("uLighting", frame.style.lighting);
  program.setUniformValue("uViewport", QVector2D(viewport.width(), viewport.height()));
  program.setUniformValue("uTanHalfFov", QVector2D(tanY * aspect, tanY));
  program.setUniformValue("uNearPlane", camera.nearPlane());
  program.setUniformValue("uEpsilon", kBlendEpsilon);
  const bool textured = drawsTextures(frame) && &program == (frame.quads ? m_quads : m_points).textured.get();
  if (textured)
    for (int id = 0; id < kTextureUnits; ++id) {
      glActiveTexture(GLenum(GL_TEXTURE0 + id));
      glBindTexture(GL_TEXTURE_2D, m_textures[std::size_t(id)]);
      program.setUniformValue(qPrintable(QStringLiteral("uTextures[%1]").arg(id)), id);
    }
  {
    QOpenGLVertexArrayObject::Binder binder(&m_vao);
    glDrawArrays(GL_POINTS, first, count);
  }
  if (textured) {
    for (int id = kTextureUnits - 1; id >= 0; --id) {
      glActiveTexture(GLenum(GL_TEXTURE0 + id));
      glBindTexture(GL_TEXTURE_2D, 0);
    }
  }
  program.release();
}

void SplatRenderer::begin(SplatFrame& frame) {
  frame.camera.setViewportSize(frame.size);
  frame.pass = kSplatPass;
  frame.next = 0;
  frame.splats = m_initialized ? splatCount(frame.level) : 0;
  frame.quads = m_initialized && m_count > 0 && needsQuads(frame);
  frame.finished = false;
  if (!m_initialized) return;
  const QColor& background = frame.style.background;
  glBindFramebuffer(GL_FRAMEBUFFER, frame.target);
  glViewport(0, 0, frame.size.width(), frame.size.height());
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glClearColor(background.redF(), background.greenF(), background.blueF(), 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (blends(frame) && frame.splats > 0) {
    ensureBlendTargets(frame.size);
    glBindFramebuffer(GL_FRAMEBUFFER, m_blendFbo);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glBindFramebuffer(GL_FRAMEBUFFER, frame.target);
  }
}

bool SplatRenderer::step(SplatFrame& frame, int maxSplats) {
  if (frame.finished) return true;
  if (!m_initialized || frame.splats == 0) return frame.finished = true;
  const bool blended = blends(frame);
  if (frame.pass == kNormalizePass) {
    normalize(frame);
    return frame.finished = true;
  }
  const int count = std::min(std::max(maxSplats, 1), frame.splats - frame.next);
  glBindFramebuffer(GL_FRAMEBUFFER, blended ? m_blendFbo : frame.target);
  glViewport(0, 0, frame.size.width(), frame.size.height());
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glDisable(GL_CULL_FACE);
  if (!blended || frame.pass == kSplatPass) {
    // Exact / fast splats, or blended pass 1: the visibility, pushed back by epsilon.
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    const GLboolean colour = blended ? GL_FALSE : GL_TRUE;
    glColorMask(colour, colour, colour, colour);
  } else {
    // Blended pass 2: every splat in front of that adds weight * colour and weight.
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
  }
  drawSplats(program(frame, frame.pass), frame, frame.next, count);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glBindFramebuffer(GL_FRAMEBUFFER, frame.target);
  frame.next += count;
  if (frame.next < frame.splats) return false;
  frame.next = 0;
  if (!blended) return frame.finished = true;
  ++frame.pass;
  return false;
}

void SplatRenderer::normalize(const SplatFrame& frame) {
  const QColor& background = frame.style.background;
  glBindFramebuffer(GL_FRAMEBUFFER, frame.target);
  glViewport(0, 0, frame.size.width(), frame.size.height());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, m_depthTexture);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m_accumTexture);
  m_normalize->bind();
  m_normalize->setUniformValue("uAccum", 0);
  m_normalize->setUniformValue("uDepth", 1);
  m_normalize->setUniformValue("uBackground",
                               QVector3D(background.redF(), background.greenF(), background.blueF()));
  {
    QOpenGLVertexArrayObject::Binder binder(&m_emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  m_normalize->release();
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDepthFunc(GL_LESS);
}

int SplatRenderer::render(const Camera& camera, const QSize& viewportPixels, SplatMode mode,
                          int level, const SplatStyle& style, int splatsPerStep) {
  GLint target = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  SplatFrame frame;
  frame.camera = camera;
  frame.size = viewportPixels;
  frame.mode = mode;
  frame.level = level;
  frame.style = style;
  frame.target = GLuint(target);
  begin(frame);
  while (!step(frame, splatsPerStep > 0 ? splatsPerStep : std::numeric_limits<int>::max())) {
  }
  return frame.splats;
}

void SplatRenderer::ensureBlendTargets(const QSize& size) {
  if (m_blendFbo != 0 && m_blendSize == size) return;
  releaseBlendTargets();
  m_blendSize = size;
  glGenTextures(1, &m_accumTexture);
  glBindTexture(GL_TEXTURE_2D, m_accumTexture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, size.width(), size.height(), 0, GL_RGBA, GL_FLOAT,
               nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenTextures(1, &m_depthTexture);
  glBindTexture(GL_TEXTURE_2D, m_depthTexture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, size.width(), size.height(), 0,
               GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  glGenFramebuffers(1, &m_blendFbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m_blendFbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_accumTexture, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m_depthTexture, 0);
}

void SplatRenderer::releaseBlendTargets() {
  if (m_blendFbo != 0) glDeleteFramebuffers(1, &m_blendFbo);
  if (m_accumTexture != 0) glDeleteTextures(1, &m_accumTexture);
  if (m_depthTexture != 0) glDeleteTextures(1, &m_depthTexture);
  m_blendFbo = m_accumTexture = m_depthTexture = 0;
  m_blendSize = QSize();
}

void SplatRenderer::release() {
  if (!m_initialized) return;
  releaseBlendTargets();
  releaseTextures();
  m_surfels.destroy();
  m_colors.destroy();
  m_texturing.destroy();
  m_vao.destroy();
  m_emptyVao.destroy();
  m_points = {}, m_quads = {}, m_normalize.reset();
  m_initialized = false;
  m_count = 0;
  m_levels = {};
}

QString SplatRenderer::glInfo() {
  QOpenGLContext* context = QOpenGLContext::currentContext();
  if (context == nullptr) return QStringLiteral("no OpenGL context");
  auto* f = context->functions();
  return QStringLiteral("OpenGL %1 (%2)")
      .arg(reinterpret_cast<const char*>(f->glGetString(GL_VERSION)))
      .arg(reinterpret_cast<const char*>(f->glGetString(GL_RENDERER)));
}

} // namespace surfeltex
