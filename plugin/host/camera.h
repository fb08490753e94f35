#pragma once
/// @file camera.h
/// @brief Orbit camera: a target point, a distance and an orientation; perspective
/// projection. Pixel coordinates are widget pixels with y pointing down.
/// The near and far planes enclose the scene's bounding sphere; the near plane never comes
/// closer than half the minimum surface distance, which zooming keeps the eye away from
/// the surface under the cursor, so the camera does not enter the model.

#include "levelset/base/view.h"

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

/// "front", "back", ...: the spelling levelset::parse_view takes.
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
  /// How close zooming may bring the eye to the surface it zooms towards (world units;
  /// 0: a thousandth of the scene radius).
  void setMinimumSurfaceDistance(float distance);
  float minimumSurfaceDistance() const;
  void setPreset(ViewPreset preset);
  /// Looks at the target from the view's azimuth and elevation (levelset/base/view.h): the
  /// front view rotated by the azimuth about +y, then by the elevation towards +y.
  void setView(const levelset::View& view);

  /// Rotates about the target by pixel deltas (trackball-like: yaw about view-up,
  /// pitch about view-right).
  void orbit(float dxPixels, float dyPixels);
  /// Moves the target in the view plane by pixel deltas.
  void pan(float dxPixels, float dyPixels);
  /// Multiplies the distance (factor < 1 zooms in), towards the target.
  void zoom(float factor);
  /// Zooms by `factor` about `point`: `point` keeps its place on the screen (zoom to the
  /// cursor). `surfaceDistance` > 0 is the distance from the eye to the surface in that
  /// direction: zooming in stops at the minimum surface distance from it.
  void zoomAbout(const QVector3D& point, float factor, float surfaceDistance = 0.0f);
  /// Pans so `point` is at the view centre and makes it the target (the orbit pivot),
  /// keeping the eye's distance to it along the view direction.
  void centreOn(const QVector3D& point);

  QVector3D target() const { return m_target; }
  float distance() const { return m_distance; }
  QQuaternion rotation() const { return m_rotation; }
  QVector3D eye() const;

  QMatrix4x4 viewMatrix() const;
  QMatrix4x4 projectionMatrix() const;
  float fieldOfViewY() const { return m_fovY; }
  /// Unit view direction (world).
  QVector3D forward() const;
  /// Distances of the near and far clipping planes from the eye.
  float nearPlane() const;
  float farPlane() const;
  /// The scene's bounding sphere as given to fit().
  QVector3D sceneCentre() const { return m_sceneCentre; }
  float sceneRadius() const { return m_sceneRadius; }

  /// Projects a world point to widget pixels; nullopt if it is behind the eye.
  std::optional<QPointF> project(const QVector3D& world) const;
  /// The ray through a widget pixel (world space).
  Ray rayThrough(const QPointF& pixel) const;

private:
  QSize m_viewport{640, 480};
  QVector3D m_target;
  float m_distance = 3.0f;
  QVector3D m_sceneCentre;
  float m_sceneRadius = 1.0f;
  float m_minSurfaceDistance = 0.0f;
  float m_fovY = 40.0f; // degrees
  QQuaternion m_rotation; // camera-to-world rotation
};

} // namespace surfeltex
