#pragma once
/// @file camera.h
/// @brief Orbit camera: a target point, a distance and an orientation; perspective
/// projection. Pixel coordinates are widget pixels with y pointing down.

#include <QMatrix4x4>
#include <QPointF>
#include <QQuaternion>
#include <QSize>
#include <QString>
#include <QVector3D>

#include <optional>

namespace surfeltex {

/// The standard views. "Front" looks along -z (camera on +z), y up.
enum class ViewPreset { Front, Back, Left, Right, Top, Bottom };

/// "front", "back", ... (lower case); nullopt for anything else.
std::optional<ViewPreset> viewPresetFromString(const QString& name);
QString viewPresetName(ViewPreset preset);

struct Ray {
  QVector3D origin;
  QVector3D direction; ///< unit
};

class Camera {
public:
  void setViewportSize(const QSize& size);
  QSize viewportSize() const { return m_viewport; }

  /// Centres the bounding box and sets the distance so the whole box is visible.
  void fit(const QVector3D& boundsMin, const QVector3D& boundsMax);
  void setPreset(ViewPreset preset);

  /// Rotates about the target by pixel deltas (trackball-like: yaw about view-up,
  /// pitch about view-right).
  void orbit(float dxPixels, float dyPixels);
  /// Moves the target in the view plane by pixel deltas.
  void pan(float dxPixels, float dyPixels);
  /// Multiplies the distance (factor < 1 zooms in).
  void zoom(float factor);

  QVector3D target() const { return m_target; }
  float distance() const { return m_distance; }
  QQuaternion rotation() const { return m_rotation; }
  QVector3D eye() const;

  QMatrix4x4 viewMatrix() const;
  QMatrix4x4 projectionMatrix() const;
  float fieldOfViewY() const { return m_fovY; }

  /// Projects a world point to widget pixels; nullopt if it is behind the eye.
  std::optional<QPointF> project(const QVector3D& world) const;
  /// The ray through a widget pixel (world space).
  Ray rayThrough(const QPointF& pixel) const;

private:
  QSize m_viewport{640, 480};
  QVector3D m_target;
  float m_distance = 3.0f;
  float m_sceneRadius = 1.0f;
  float m_fovY = 40.0f; // degrees
  QQuaternion m_rotation; // camera-to-world rotation
};

} // namespace surfeltex
