#include "textureview.h"

#include "texturemapmodel.h"

#include <QMouseEvent>
#include <QPainter>

namespace surfeltex::texturemap {

TextureView::TextureView(TextureMapModel* model, QWidget* parent) : QWidget(parent), m_model(model) {
  setMouseTracking(false);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  auto refresh = [this] { update(); };
  connect(model, &TextureMapModel::anchorsReset, this, refresh);
  connect(model, &TextureMapModel::anchorInserted, this, refresh);
  connect(model, &TextureMapModel::anchorRemoved, this, refresh);
  connect(model, &TextureMapModel::anchorChanged, this, refresh);
  connect(model, &TextureMapModel::currentAnchorChanged, this, refresh);
  connect(model, &TextureMapModel::currentTextureChanged, this, refresh);
  connect(model, &TextureMapModel::textureChanged, this, refresh);
}

QRectF TextureView::imageRect() const {
  const QImage image = m_model->textureImage(m_model->currentTexture());
  const QSizeF available = QSizeF(size()) - QSizeF(8, 8);
  QSizeF imageSize = image.isNull() ? QSizeF(2, 1) : QSizeF(image.size());
  imageSize.scale(available, Qt::KeepAspectRatio);
  return QRectF(QPointF((width() - imageSize.width()) / 2, (height() - imageSize.height()) / 2),
                imageSize);
}

QPointF TextureView::uvToWidget(const QPointF& uv) const {
  const QRectF r = imageRect();
  return {r.left() + uv.x() * r.width(), r.top() + uv.y() * r.height()};
}

QPointF TextureView::widgetToUv(const QPointF& pos) const {
  const QRectF r = imageRect();
  return {(pos.x() - r.left()) / r.width(), (pos.y() - r.top()) / r.height()};
}

int TextureView::markerAt(const QPointF& pos) const {
  const auto& anchors = m_model->anchors();
  for (int row = int(anchors.size()) - 1; row >= 0; --row) {
    const AnchorItem& a = anchors[std::size_t(row)];
    if (a.texture != m_model->currentTexture()) continue;
    if (QLineF(uvToWidget(a.uv), pos).length() <= 6.0) return row;
  }
  return -1;
}

void TextureView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.fillRect(rect(), palette().window());
  const int id = m_model->currentTexture();
  const QImage image = m_model->textureImage(id);
  const QRectF r = imageRect();
  if (image.isNull()) {
    painter.fillRect(r, QColor(90, 90, 90));
    painter.setPen(Qt::white);
    painter.drawText(r, Qt::AlignCenter, tr("texture %1: no image").arg(id));
  } else {
    painter.drawImage(r, image);
  }
  const auto& anchors = m_model->anchors();
  painter.setPen(QPen(QColor(255, 255, 0, 200), 1.0));
  for (const auto& t : m_model->triangulation(id)) {
    QPointF corners[3];
    for (int k = 0; k < 3; ++k) corners[k] = uvToWidget(anchors[std::size_t(t[std::size_t(k)])].uv);
    painter.drawPolygon(corners, 3);
  }
  for (int row = 0; row < int(anchors.size()); ++row) {
    const AnchorItem& a = anchors[std::size_t(row)];
    if (a.texture != id) continue;
    const QPointF p = uvToWidget(a.uv);
    const bool current = row == m_model->currentAnchor();
    painter.setPen(QPen(Qt::black, 1.5));
    painter.setBrush(current ? QColor(255, 60, 60) : QColor(60, 200, 255));
    painter.drawEllipse(p, current ? 6.0 : 4.5, current ? 6.0 : 4.5);
    painter.setPen(Qt::white);
    painter.drawText(p + QPointF(7, -5), QString::number(row));
  }
}

void TextureView::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton) return;
  const int marker = markerAt(event->pos());
  m_dragStarted = false;
  if (marker >= 0) {
    m_model->setCurrentAnchor(marker);
  } else if (m_model->currentAnchor() >= 0) {
    const int row = m_model->currentAnchor();
    if (m_model->anchors()[std::size_t(row)].texture != m_model->currentTexture())
      m_model->setAnchorTexture(row, m_model->currentTexture());
    m_model->setAnchorUv(row, widgetToUv(event->pos()), false);
    m_dragStarted = true;
  }
  m_dragging = m_model->currentAnchor() >= 0;
}

void TextureView::mouseMoveEvent(QMouseEvent* event) {
  if (!m_dragging || !(event->buttons() & Qt::LeftButton)) return;
  // The first step of a drag opens an undo step, the following ones merge into it.
  m_model->setAnchorUv(m_model->currentAnchor(), widgetToUv(event->pos()), m_dragStarted);
  m_dragStarted = true;
}

void TextureView::mouseReleaseEvent(QMouseEvent*) { m_dragging = false; }

} // namespace surfeltex::texturemap
