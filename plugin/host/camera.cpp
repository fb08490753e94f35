#include "camera.h"

#include <QtMath>

#include <algorithm>
#include <cmath>

namespace surfeltex {

QString viewPresetName(ViewPreset preset) {
  switch (preset) {
  case ViewPreset::Front: return QStringLiteral("front");
  case ViewPreset::Back: return QStringLiteral("back");
  case ViewPreset::Left: return QStringLiteral("left");
  case ViewPreset::Right: return QStringLiteral("right");
  case ViewPreset::Top: return QStringLiteral("top");
  case ViewPreset::Bottom: return QStringLiteral("bottom");
  }
  return {};
}

void Camera::setViewportSize(const QSize& size) {
  m_viewport = QSize(std::max(1, size.width()), std::max(1, size.height()));
}

void Camera::fit(const QVector3D& boundsMin, const QVector3D& boundsMax) {
  m_target = 0.5f * (boundsMin + boundsMax);
  m_sceneCentre = m_target;
  m_sceneRadius = std::max(0.5f * (boundsMax - boundsMin).length(), 1e-6f);
  const float aspect = float(m_viewport.width()) / float(m_viewport.height());
  const float halfY = qDegreesToRadians(m_fovY) * 0.5f;
  const float halfX = std::atan(std::tan(halfY) * aspect);
  const float half = std::min(halfX, halfY);
  m_distance = m_sceneRadius / std::sin(half) * 1.05f;
}

void Camera::setPreset(ViewPreset preset) { setView(levelset::parse_view(viewPresetName(preset).toStdString())); }

void Camera::setView(const levelset::View& view) {
  // Camera-to-world rotation: the camera looks along its -z.
  m_rotation = QQuaternion::fromAxisAndAngle(0, 1, 0, float(view.azimuth_deg)) *
               QQuaternion::fromAxisAndAngle(1, 0, 0, float(-view.elevation_deg));
}

void Camera::orbit(float dxPixels, float dyPixels) {
  const float degreesPerPixel = 180.0f / float(std::max(m_viewport.height(), 1));
  const QVector3D up = m_rotation.rotatedVector(QVector3D(0, 1, 0));
  const QVector3D right = m_rotation.rotatedVector(QVector3D(1, 0, 0));
  const QQuaternion yaw = QQuaternion::fromAxisAndAngle(up, -dxPixels * degreesPerPixel);
  const QQuaternion pitch = QQuaternion::fromAxisAndAngle(right, -dyPixels * degreesPerPixel);
  m_rotation = (yaw * pitch * m_rotation).normalized();
}

void Camera::pan(float dxPixels, float dyPixels) {
  const float worldPerPixel = 2.0f * m_distance * std::tan(qDegreesToRadians(m_fovY) * 0.5f) /
                              float(std::max(m_viewport.height(), 1));
  const QVector3D up = m_rotation.rotatedVector(QVector3D(0, 1, 0));
  const QVector3D right = m_rotation.rotatedVector(QVector3D(1, 0, 0));
  m_target += (-dxPixels * right + dyPixels * up) * worldPerPixel;
}

void Camera::setMinimumSurfaceDistance(float distance) { m_minSurfaceDistance = std::max(distance, 0.0f); }

float Camera::minimumSurfaceDistance() const {
  return m_minSurfaceDistance > 0.0f ? m_minSurfaceDistance : m_sceneRadius * 1e-3f;
}

void Camera::zoom(float factor) {
  m_distance = std::clamp(m_distance * factor, minimumSurfaceDistance(), m_sceneRadius * 1e3f);
}

void Camera::zoomAbout(const QVector3D& point, float factor, float surfaceDistance) {
  // Scaling the eye's position about `point` (orientation fixed) keeps every ray through
  // `point`, so it stays under the cursor.
  const float pointDistance = (point - eye()).length();
  float k = factor;
  if (k < 1.0f && surfaceDistance > 0.0f)
    k = std::max(k, std::min(1.0f, minimumSurfaceDistance() / surfaceDistance));
  k = std::clamp(k, minimumSurfaceDistance() / std::max(m_distance, 1e-30f),
                 m_sceneRadius * 1e3f / std::max(m_distance, 1e-30f));
  if (pointDistance <= 0.0f) return zoom(k);
  m_target = point + k * (m_target - point);
  m_distance *= k;
}

void Camera::centreOn(const QVector3D& point) {
  const QVector3D from = eye();
  const float along = QVector3D::dotProduct(point - from, forward());
  if (along <= minimumSurfaceDistance() * 0.5f) return; // behind or at the eye
  // Pan (the eye moves in its view plane) until `point` lies on the view axis.
  m_target = point;
  m_distance = along;
}
QVector3D Camera::eye() const {
  return m_target + m_rotation.rotatedVector(QVector3D(0, 0, m_distance));
}

QMatrix4x4 Camera::viewMatrix() const {
  QMatrix4x4 view;
  view.lookAt(eye(), m_target, m_rotation.rotatedVector(QVector3D(0, 1, 0)));
  return view;
}

QVector3D Camera::forward() const { return m_rotation.rotatedVector(QVector3D(0, 0, -1)); }

float Camera::nearPlane() const {
  // The scene's sphere (with a margin) in front of the eye; once the eye is inside it,
  // half the minimum surface distance, which zooming keeps the eye away from the surface.
  const float toCentre = QVector3D::dotProduct(m_sceneCentre - eye(), forward());
  return std::max(toCentre - 1.05f * m_sceneRadius, 0.5f * minimumSurfaceDistance());
}

float Camera::farPlane() const {
  const float toCentre = QVector3D::dotProduct(m_sceneCentre - eye(), forward());
  return std::max(toCentre + 1.05f * m_sceneRadius, 2.0f * nearPlane());
}

QMatrix4x4 Camera::projectionMatrix() const {
  QMatrix4x4 proj;
  proj.perspective(m_fovY, float(m_viewport.width()) / float(m_viewport.height()), nearPlane(),
                   farPlane());
  return proj;
}

std::optional<QPointF> Camera::project(const QVector3D& world) const {
  const QVector4D clip = projectionMatrix() * viewMatrix() * QVector4D(world, 1.0f);
  if (clip.w() <= 0.0f) return std::nullopt;
  const float x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return QPointF((x + 1.0) * 0.5 * m_viewport.width(), (1.0 - y) * 0.5 * m_viewport.height());
}

Ray Camera::rayThrough(const QPointF& pixel) const {
  const float ndcX = float(2.0 * pixel.x() / m_viewport.width() - 1.0);
  const float ndcY = float(1.0 - 2.0 * pixel.y() / m_viewport.height());
  const float tanY = std::tan(qDegreesToRadians(m_fovY) * 0.5f);
  const float aspect = float(m_viewport.width()) / float(m_viewport.height());
  const QVector3D dirCamera(ndcX * tanY * aspect, ndcY * tanY, -1.0f);
  return {eye(), m_rotation.rotatedVector(dirCamera).normalized()};
}

} // namespace surfeltex
