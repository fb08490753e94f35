#pragma once
/// @file textureview.h
/// @brief Shows the current texture with the anchors of that texture as numbered markers
/// and their triangulation. Click: sets the current anchor's (u, v) (or picks a marker);
/// drag: moves it (one undo step per drag).

#include <QWidget>

namespace surfeltex::texturemap {

class TextureMapModel;

class TextureView : public QWidget {
  Q_OBJECT
public:
  explicit TextureView(TextureMapModel* model, QWidget* parent = nullptr);
  QSize sizeHint() const override { return {320, 180}; }
  QSize minimumSizeHint() const override { return {160, 90}; }

  /// The image rectangle inside the widget (where uv (0,0)-(1,1) is drawn).
  QRectF imageRect() const;
  QPointF uvToWidget(const QPointF& uv) const;
  QPointF widgetToUv(const QPointF& pos) const;

protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;

private:
  int markerAt(const QPointF& pos) const;

  TextureMapModel* m_model;
  bool m_dragging = false;
  bool m_dragStarted = false;
};

} // namespace surfeltex::texturemap
