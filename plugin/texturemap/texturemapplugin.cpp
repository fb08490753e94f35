#include "texturemapplugin.h"

#include "surfelscene.h"
#include "texturemapdock.h"

#include <QFileInfo>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPainter>
#include <QPixmap>

namespace surfeltex::texturemap {

TextureMapPlugin::TextureMapPlugin(QObject* parent) : QObject(parent) {
  m_model.setObjectName(QStringLiteral("textureMapModel"));
}

QIcon TextureMapPlugin::icon() const {
  QPixmap pixmap(32, 32);
  pixmap.fill(Qt::transparent);
  QPainter painter(&pixmap);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setBrush(QColor(70, 140, 230));
  painter.setPen(QPen(Qt::black, 1.5));
  painter.drawEllipse(QRectF(3, 3, 26, 26));
  painter.setPen(QPen(QColor(255, 220, 0), 2));
  painter.drawLine(QPointF(8, 16), QPointF(24, 16));
  painter.drawLine(QPointF(16, 6), QPointF(16, 26));
  return QIcon(pixmap);
}

void TextureMapPlugin::attach(ViewerHost* host) {
  m_host = host;
  SurfelScene* scene = host->scene();
  connect(scene, &SurfelScene::geometryChanged, this, [this, scene] {
    m_model.setSurfels(scene->data());
    offerProject(scene->fileName());
  });
  if (!scene->isEmpty()) m_model.setSurfels(scene->data());
  auto repaint = [this] {
    if (m_host) m_host->updateView();
  };
  connect(&m_model, &TextureMapModel::anchorsReset, this, repaint);
  connect(&m_model, &TextureMapModel::anchorInserted, this, repaint);
  connect(&m_model, &TextureMapModel::anchorRemoved, this, repaint);
  connect(&m_model, &TextureMapModel::anchorChanged, this, repaint);
  connect(&m_model, &TextureMapModel::currentAnchorChanged, this, repaint);
  // The images the textured splat mode draws: the model's, whenever one changes.
  auto showTextures = [this, scene] {
    std::array<QString, kTextureSlots> images;
    for (int id = 0; id < kTextureSlots; ++id) images[std::size_t(id)] = m_model.texturePath(id);
    scene->setTextureImages(images);
  };
  connect(&m_model, &TextureMapModel::textureChanged, this, showTextures);
  connect(&m_model, &TextureMapModel::applied, this, [this, scene, showTextures] {
    scene->setColors(m_model.colors());
    scene->setTextureCoordinates(m_model.textureCoordinates());
    scene->setSource(m_model.scene());
    showTextures();
    m_host->showStatusMessage(tr("texture mapping applied"));
  });
}

void TextureMapPlugin::offerProject(const QString& modelPath) {
  if (!m_dock || modelPath.isEmpty() || m_host->scene()->data().uvs.empty()) return;
  const QString project = TextureMapModel::projectPathFor(modelPath);
  if (!QFileInfo::exists(project)) return;
  const auto answer = QMessageBox::question(
      m_host->viewWidget()->window(), tr("Load the anchors?"),
      tr("%1 has a project file beside it:\n%2\n\nLoad its anchors, textures and options?")
          .arg(QFileInfo(modelPath).fileName(), project),
      QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (answer == QMessageBox::Yes) m_dock->loadProject(project);
}

QWidget* TextureMapPlugin::createDockWidget(QWidget* parent) {
  auto* dock = new TextureMapDock(&m_model, parent);
  m_dock = dock;
  connect(dock, &TextureMapDock::statusMessage, this, [this](const QString& text) {
    if (m_host) m_host->showStatusMessage(text);
  });
  return dock;
}

int TextureMapPlugin::anchorNear(const QPointF& viewPos) const {
  const auto& anchors = m_model.anchors();
  for (int row = int(anchors.size()) - 1; row >= 0; --row) {
    const int surfel = anchors[std::size_t(row)].surfel;
    QPointF p;
    if (m_host->projectToView(m_model.surfelPosition(surfel), &p) && QLineF(p, viewPos).length() <= 6.0 &&
        m_host->isSurfelVisible(surfel))
      return row;
  }
  return -1;
}

bool TextureMapPlugin::mousePressEvent(QMouseEvent* event) {
  if (!m_host || event->button() != Qt::LeftButton) return false;
  const int near = anchorNear(event->localPos());
  if (near < 0) return false; // a click places, a drag orbits: the view decides
  m_model.setCurrentAnchor(near);
  m_dragRow = near;
  m_dragMoved = false;
  return true;
}

bool TextureMapPlugin::mouseMoveEvent(QMouseEvent* event) {
  if (m_dragRow < 0 || !(event->buttons() & Qt::LeftButton)) return false;
  const int surfel = m_host->pickSurfel(event->localPos());
  if (surfel >= 0 && surfel != m_model.anchors()[std::size_t(m_dragRow)].surfel) {
    m_model.setAnchorSurfel(m_dragRow, surfel, m_dragMoved);
    m_dragMoved = true;
  }
  return true;
}

bool TextureMapPlugin::mouseReleaseEvent(QMouseEvent*) {
  if (m_dragRow < 0) return false;
  if (m_dragMoved)
    m_host->showStatusMessage(
        tr("anchor %1 moved to surfel %2").arg(m_dragRow).arg(m_model.anchors()[std::size_t(m_dragRow)].surfel));
  m_dragRow = -1;
  return true;
}

bool TextureMapPlugin::mouseClickEvent(QMouseEvent* event) {
  if (!m_host) return false;
  const int surfel = m_host->pickSurfel(event->localPos());
  if (surfel < 0) return false; // background
  if (!m_model.hasParameterization()) {
    m_host->showStatusMessage(tr("Parameterize the model first: an anchor takes its (u, v) from the "
                                 "parameterization"));
    return true;
  }
  m_model.addAnchor(surfel, m_model.currentTexture());
  m_host->showStatusMessage(tr("anchor %1 on surfel %2").arg(m_model.anchorCount() - 1).arg(surfel));
  return true;
}

void TextureMapPlugin::paintOverlay(QPainter& painter) {
  if (!m_host) return;
  const auto& anchors = m_model.anchors();
  for (int row = 0; row < int(anchors.size()); ++row) {
    const int surfel = anchors[std::size_t(row)].surfel;
    QPointF p;
    if (!m_host->projectToView(m_model.surfelPosition(surfel), &p) || !m_host->isSurfelVisible(surfel)) continue;
    const bool current = row == m_model.currentAnchor();
    painter.setPen(QPen(Qt::black, 1.5));
    painter.setBrush(current ? QColor(255, 60, 60) : QColor(60, 200, 255));
    painter.drawEllipse(p, current ? 6.0 : 4.5, current ? 6.0 : 4.5);
    painter.setPen(Qt::white);
    painter.drawText(p + QPointF(7, -5), QString::number(row));
  }
}

} // namespace surfeltex::texturemap
