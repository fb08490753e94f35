#include "splatrenderer.h"

#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QtMath>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace surfeltex {

namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in float aRadius;
layout(location = 3) in vec3 aColor;
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform float uPixelScale;   // pixels per unit length at distance 1
uniform float uMaxPointSize;
uniform float uRadiusScale;  // > 1 when only a subset of the surfels is drawn
out vec3 vCenter;            // eye space
out vec3 vNormal;            // eye space, facing the eye
out float vRadius;
out vec3 vColor;
void main() {
  vec4 eye = uModelView * vec4(aPosition, 1.0);
  vec3 n = normalize(mat3(uModelView) * aNormal);
  float radius = aRadius * uRadiusScale;
  vCenter = eye.xyz;
  vNormal = n;
  vRadius = radius;
  vColor = aColor;
  gl_Position = uProjection * eye;
  float depth = max(-eye.z - radius, 1e-6);
  gl_PointSize = clamp(2.0 * radius * uPixelScale / depth + 2.0, 1.0, uMaxPointSize);
  if (dot(n, eye.xyz) > 0.0 && -eye.z > radius) gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // back face
}
)";

const char* const kFragmentShader = R"(#version 330 core
in vec3 vCenter;
in vec3 vNormal;
in float vRadius;
in vec3 vColor;
uniform vec2 uViewport;      // device pixels
uniform vec2 uTanHalfFov;    // tan of half the horizontal / vertical field of view
uniform mat4 uProjection;
out vec4 fragColor;
void main() {
  vec2 ndc = gl_FragCoord.xy / uViewport * 2.0 - 1.0;
  vec3 dir = normalize(vec3(ndc * uTanHalfFov, -1.0));
  vec3 n = vNormal;
  float denom = dot(dir, n);
  if (abs(denom) < 1e-5) discard;
  float t = dot(vCenter, n) / denom;
  vec3 hit = t * dir;
  vec3 d = hit - vCenter;
  if (dot(d, d) > vRadius * vRadius) discard;
  vec4 clip = uProjection * vec4(hit, 1.0);
  gl_FragDepth = clamp(0.5 * clip.z / clip.w + 0.5, 0.0, 1.0);
  if (dot(n, -dir) < 0.0) n = -n;
  float diffuse = max(dot(n, -dir), 0.0);
  vec3 h = normalize(-dir + vec3(0.3, 0.4, 1.0));
  float specular = pow(max(dot(n, h), 0.0), 40.0);
  vec3 color = vColor * (0.25 + 0.75 * diffuse) + vec3(0.15 * specular);
  fragColor = vec4(color, 1.0);
}
)";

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
  m_program = std::make_unique<QOpenGLShaderProgram>();
  if (!m_program->addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader) ||
      !m_program->addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader) ||
      !m_program->link()) {
    if (error) *error = QStringLiteral("shader error: ") + m_program->log();
    m_program.reset();
    return false;
  }
  m_vao.create();
  for (QOpenGLBuffer* buffer : {&m_positions, &m_normals, &m_radii, &m_colors, &m_order}) {
    buffer->create();
    buffer->setUsagePattern(QOpenGLBuffer::StaticDraw);
  }
  m_initialized = true;
  return true;
}

void SplatRenderer::upload(const SurfelData& data) {
  if (!m_initialized) return;
  m_count = static_cast<int>(data.size());
  QOpenGLVertexArrayObject::Binder binder(&m_vao);
  auto fill = [this](QOpenGLBuffer& buffer, const void* bytes, std::size_t size, GLuint location,
                     int components, GLenum type, bool normalized) {
    buffer.bind();
    buffer.allocate(bytes, static_cast<int>(size));
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, components, type, normalized ? GL_TRUE : GL_FALSE, 0, nullptr);
    buffer.release();
  };
  fill(m_positions, data.positions.data(), data.positions.size() * sizeof(QVector3D), 0, 3,
       GL_FLOAT, false);
  fill(m_normals, data.normals.data(), data.normals.size() * sizeof(QVector3D), 1, 3, GL_FLOAT,
       false);
  fill(m_radii, data.radii.data(), data.radii.size() * sizeof(float), 2, 1, GL_FLOAT, false);
  fill(m_colors, data.colors.data(), data.colors.size() * sizeof(Rgb), 3, 3, GL_UNSIGNED_BYTE,
       true);
  // A fixed random order: any prefix is an evenly spread subset (level of detail).
  std::vector<GLuint> order(data.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(12345u));
  m_order.bind(); // element buffer binding is VAO state
  m_order.allocate(order.data(), static_cast<int>(order.size() * sizeof(GLuint)));
}

void SplatRenderer::uploadColors(const SurfelData& data) {
  if (!m_initialized || static_cast<int>(data.size()) != m_count) return upload(data);
  m_colors.bind();
  m_colors.write(0, data.colors.data(), static_cast<int>(data.colors.size() * sizeof(Rgb)));
  m_colors.release();
}

void SplatRenderer::render(const Camera& camera, const QSize& viewportPixels,
                           const QColor& background, int maxSplats) {
  if (!m_initialized) return;
  glViewport(0, 0, viewportPixels.width(), viewportPixels.height());
  glClearColor(background.redF(), background.greenF(), background.blueF(), 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (m_count == 0) return;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glEnable(GL_PROGRAM_POINT_SIZE);
  GLfloat sizeRange[2] = {1.0f, 64.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, sizeRange);

  const float tanY = std::tan(qDegreesToRadians(camera.fieldOfViewY()) * 0.5f);
  const float aspect = float(viewportPixels.width()) / float(std::max(viewportPixels.height(), 1));
  m_program->bind();
  m_program->setUniformValue("uModelView", camera.viewMatrix());
  m_program->setUniformValue("uProjection", camera.projectionMatrix());
  m_program->setUniformValue("uPixelScale", float(viewportPixels.height()) * 0.5f / tanY);
  m_program->setUniformValue("uMaxPointSize", sizeRange[1]);
  m_program->setUniformValue("uViewport", QVector2D(viewportPixels.width(), viewportPixels.height()));
  m_program->setUniformValue("uTanHalfFov", QVector2D(tanY * aspect, tanY));
  const bool subset = maxSplats > 0 && m_count > maxSplats;
  m_program->setUniformValue("uRadiusScale",
                             subset ? std::sqrt(float(m_count) / float(maxSplats)) : 1.0f);
  {
    QOpenGLVertexArrayObject::Binder binder(&m_vao);
    if (subset)
      glDrawElements(GL_POINTS, maxSplats, GL_UNSIGNED_INT, nullptr);
    else
      glDrawArrays(GL_POINTS, 0, m_count);
  }
  m_program->release();
}

void SplatRenderer::release() {
  if (!m_initialized) return;
  for (QOpenGLBuffer* buffer : {&m_positions, &m_normals, &m_radii, &m_colors, &m_order})
    buffer->destroy();
  m_vao.destroy();
  m_program.reset();
  m_initialized = false;
  m_count = 0;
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
