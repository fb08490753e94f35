#include "splatrenderer.h"

#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QtMath>

#include <algorithm>
#include <cmath>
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

struct GpuSurfel {
  float position[3];
  float radius;
  float normal[3];
};

const char* const kShading = R"(
vec3 shade(vec3 base, vec3 n, vec3 toEye) {
  if (dot(n, toEye) < 0.0) n = -n;
  float diffuse = max(dot(n, toEye), 0.0);
  vec3 h = normalize(toEye + vec3(0.3, 0.4, 1.0));
  float specular = pow(max(dot(n, h), 0.0), 40.0);
  return base * (0.25 + 0.75 * diffuse) + vec3(0.15 * specular);
}
)";

const char* const kVertexShader = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aRadius;
layout(location = 2) in vec3 aNormal;
layout(location = 3) in vec3 aColor;
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform float uPixelScale;   // pixels per unit length at distance 1
uniform float uMaxPointSize;
uniform float uMinRadius;    // > 0 when a level of detail is drawn
#ifdef FAST
flat out vec3 vColor;
#else
out vec3 vCenter;            // eye space
out vec3 vNormal;            // eye space
out float vRadius;
out vec3 vColor;
#endif
void main() {
  vec4 eye = uModelView * vec4(aPosition, 1.0);
  vec3 n = normalize(mat3(uModelView) * aNormal);
  float radius = max(aRadius, uMinRadius);
  gl_Position = uProjection * eye;
  if (dot(n, eye.xyz) > 0.0 && -eye.z > radius) { // back face: outside the clip volume
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 1.0;
#ifdef FAST
    vColor = vec3(0.0);
#else
    vCenter = vec3(0.0); vNormal = n; vRadius = 0.0; vColor = vec3(0.0);
#endif
    return;
  }
#ifdef FAST
  gl_PointSize = clamp(2.0 * radius * uPixelScale / max(-eye.z, 1e-6), 1.0, uMaxPointSize);
  vColor = shade(aColor, n, normalize(-eye.xyz));
#else
  // Bound of the disc's projection: its bounding sphere seen at the nearest depth, widened
  // for the perspective stretch off the axis (1 / cos^2 of the angle), plus one pixel so
  // every pixel centre the disc covers lies inside the square.
  float depth = max(-eye.z - radius, 1e-6);
  float cosine = max(-eye.z, 1e-6) / max(length(eye.xyz), 1e-6);
  gl_PointSize = clamp(2.0 * radius * uPixelScale / (depth * cosine * cosine) + 1.0, 1.0,
                       uMaxPointSize);
  vCenter = eye.xyz;
  vNormal = n;
  vRadius = radius;
  vColor = aColor;
#endif
}
)";

// Ray-cast disc: PASS 0 exact, 1 depth pushed back by epsilon, 2 weighted accumulation.
const char* const kDiscFragmentShader = R"(
in vec3 vCenter;
in vec3 vNormal;
in float vRadius;
in vec3 vColor;
uniform vec2 uViewport;      // device pixels
uniform vec2 uTanHalfFov;    // tan of half the horizontal / vertical field of view
uniform mat4 uProjection;
uniform float uEpsilon;      // in splat radii
out vec4 fragColor;
void main() {
  vec2 ndc = gl_FragCoord.xy / uViewport * 2.0 - 1.0;
  vec3 dir = normalize(vec3(ndc * uTanHalfFov, -1.0));
  float denom = dot(dir, vNormal);
  if (abs(denom) < 1e-5) discard;
  vec3 hit = (dot(vCenter, vNormal) / denom) * dir;
  vec3 d = hit - vCenter;
  float r2 = dot(d, d) / (vRadius * vRadius);
  if (r2 > 1.0) discard;
#if PASS == 1
  hit += dir * (uEpsilon * vRadius);
#endif
  vec4 clip = uProjection * vec4(hit, 1.0);
  gl_FragDepth = clamp(0.5 * clip.z / clip.w + 0.5, 0.0, 1.0);
#if PASS == 1
  fragColor = vec4(0.0);
#else
  vec3 color = shade(vColor, vNormal, -dir);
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
flat in vec3 vColor;
out vec4 fragColor;
void main() { fragColor = vec4(vColor, 1.0); }
)";

const char* const kFullScreenVertexShader = R"(
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

const char* const kNormalizeFragmentShader = R"(
uniform sampler2D uAccum;
uniform vec3 uBackground;
out vec4 fragColor;
void main() {
  vec4 sum = texelFetch(uAccum, ivec2(gl_FragCoord.xy), 0);
  fragColor = sum.a > 0.0 ? vec4(sum.rgb / sum.a, 1.0) : vec4(uBackground, 1.0);
}
)";

std::unique_ptr<QOpenGLShaderProgram> buildProgram(const QByteArray& defines, const char* vertex,
                                                   const char* fragment, QString* error) {
  const QByteArray header = QByteArrayLiteral("#version 330 core\n") + defines + kShading;
  auto program = std::make_unique<QOpenGLShaderProgram>();
  if (!program->addShaderFromSourceCode(QOpenGLShader::Vertex, header + vertex) ||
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
  m_exact = buildProgram("#define PASS 0\n", kVertexShader, kDiscFragmentShader, error);
  m_depth = buildProgram("#define PASS 1\n", kVertexShader, kDiscFragmentShader, error);
  m_accumulate = buildProgram("#define PASS 2\n", kVertexShader, kDiscFragmentShader, error);
  m_fast = buildProgram("#define FAST 1\n", kVertexShader, kFastFragmentShader, error);
  m_normalize = buildProgram("", kFullScreenVertexShader, kNormalizeFragmentShader, error);
  if (!m_exact || !m_depth || !m_accumulate || !m_fast || !m_normalize) {
    m_exact.reset(), m_depth.reset(), m_accumulate.reset(), m_fast.reset(), m_normalize.reset();
    return false;
  }
  m_vao.create();
  m_emptyVao.create();
  for (QOpenGLBuffer* buffer : {&m_surfels, &m_colors}) {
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
  for (std::size_t k = 0; k < surfels.size(); ++k) {
    const std::size_t i = m_levels.order[k];
    const QVector3D& p = data.positions[i];
    const QVector3D& n = data.normals[i];
    surfels[k] = {{p.x(), p.y(), p.z()}, data.radii[i], {n.x(), n.y(), n.z()}};
  }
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
  uploadColors(data);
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

void SplatRenderer::drawSplats(QOpenGLShaderProgram& program, const Camera& camera,
                               const QSize& viewport, int level) {
  const int last = static_cast<int>(m_levels.ends.size()) - 1;
  if (level < 0 || level > last) level = last;
  GLfloat sizeRange[2] = {1.0f, 64.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, sizeRange);
  const float tanY = std::tan(qDegreesToRadians(camera.fieldOfViewY()) * 0.5f);
  const float aspect = float(viewport.width()) / float(std::max(viewport.height(), 1));
  program.bind();
  program.setUniformValue("uModelView", camera.viewMatrix());
  program.setUniformValue("uProjection", camera.projectionMatrix());
  program.setUniformValue("uPixelScale", float(viewport.height()) * 0.5f / tanY);
  program.setUniformValue("uMaxPointSize", sizeRange[1]);
  const float cover = &program == m_fast.get() ? kLodCoverSquare : kLodCoverDisc;
  program.setUniformValue("uMinRadius", cover * m_levels.cell[std::size_t(level)]);
  program.setUniformValue("uViewport", QVector2D(viewport.width(), viewport.height()));
  program.setUniformValue("uTanHalfFov", QVector2D(tanY * aspect, tanY));
  program.setUniformValue("uEpsilon", kBlendEpsilon);
  {
    QOpenGLVertexArrayObject::Binder binder(&m_vao);
    glDrawArrays(GL_POINTS, 0, m_levels.ends[std::size_t(level)]);
  }
  program.release();
}

int SplatRenderer::render(const Camera& camera, const QSize& viewportPixels,
                          const QColor& background, SplatMode mode, int level) {
  if (!m_initialized) return 0;
  glViewport(0, 0, viewportPixels.width(), viewportPixels.height());
  glClearColor(background.redF(), background.greenF(), background.blueF(), 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (m_count == 0) return 0;
  const int last = static_cast<int>(m_levels.ends.size()) - 1;
  const int drawn = m_levels.ends[std::size_t(level < 0 || level > last ? last : level)];
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glEnable(GL_PROGRAM_POINT_SIZE);
  if (mode == SplatMode::Fast) {
    drawSplats(*m_fast, camera, viewportPixels, level);
    return drawn;
  }
  if (mode == SplatMode::Exact) {
    drawSplats(*m_exact, camera, viewportPixels, level);
    return drawn;
  }
  GLint target = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  ensureBlendTargets(viewportPixels);
  glBindFramebuffer(GL_FRAMEBUFFER, m_blendFbo);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // 1: visibility, the front surface pushed back by epsilon
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  drawSplats(*m_depth, camera, viewportPixels, level);
  // 2: every splat in front of that adds weight * colour and weight
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  drawSplats(*m_accumulate, camera, viewportPixels, level);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  // 3: normalise into the caller's framebuffer
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target));
  glDisable(GL_DEPTH_TEST);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m_accumTexture);
  m_normalize->bind();
  m_normalize->setUniformValue("uAccum", 0);
  m_normalize->setUniformValue("uBackground",
                               QVector3D(background.redF(), background.greenF(), background.blueF()));
  {
    QOpenGLVertexArrayObject::Binder binder(&m_emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  m_normalize->release();
  glBindTexture(GL_TEXTURE_2D, 0);
  glEnable(GL_DEPTH_TEST);
  return drawn;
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
  glBindTexture(GL_TEXTURE_2D, 0);
  glGenRenderbuffers(1, &m_depthBuffer);
  glBindRenderbuffer(GL_RENDERBUFFER, m_depthBuffer);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size.width(), size.height());
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  glGenFramebuffers(1, &m_blendFbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m_blendFbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_accumTexture, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_depthBuffer);
}

void SplatRenderer::releaseBlendTargets() {
  if (m_blendFbo != 0) glDeleteFramebuffers(1, &m_blendFbo);
  if (m_accumTexture != 0) glDeleteTextures(1, &m_accumTexture);
  if (m_depthBuffer != 0) glDeleteRenderbuffers(1, &m_depthBuffer);
  m_blendFbo = m_accumTexture = m_depthBuffer = 0;
  m_blendSize = QSize();
}

void SplatRenderer::release() {
  if (!m_initialized) return;
  releaseBlendTargets();
  m_surfels.destroy();
  m_colors.destroy();
  m_vao.destroy();
  m_emptyVao.destroy();
  m_exact.reset(), m_depth.reset(), m_accumulate.reset(), m_fast.reset(), m_normalize.reset();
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
