#include "anchortablemodel.h"

#include "texturemapmodel.h"

namespace surfeltex::texturemap {

AnchorTableModel::AnchorTableModel(TextureMapModel* model, QObject* parent)
    : QAbstractTableModel(parent), m_model(model) {
  // The anchor model has already changed when it signals: a reset keeps the views simple
  // and exact for every kind of edit.
  auto reset = [this] {
    beginResetModel();
    endResetModel();
  };
  connect(model, &TextureMapModel::anchorsReset, this, reset);
  connect(model, &TextureMapModel::anchorInserted, this, reset);
  connect(model, &TextureMapModel::anchorRemoved, this, reset);
  connect(model, &TextureMapModel::anchorChanged, this, [this](int row) {
    emit dataChanged(index(row, 0), index(row, ColumnCount - 1));
  });
}

int AnchorTableModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : m_model->anchorCount();
}

int AnchorTableModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : ColumnCount;
}

QVariant AnchorTableModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= m_model->anchorCount()) return {};
  const AnchorItem& a = m_model->anchors()[std::size_t(index.row())];
  if (role != Qt::DisplayRole && role != Qt::EditRole) return {};
  switch (index.column()) {
  case Surfel: return a.surfel;
  case Position: {
    const QVector3D p = m_model->surfelPosition(a.surfel);
    return QStringLiteral("%1, %2, %3")
        .arg(double(p.x()), 0, 'g', 4)
        .arg(double(p.y()), 0, 'g', 4)
        .arg(double(p.z()), 0, 'g', 4);
  }
  case Texture: return a.texture;
  case U: return role == Qt::EditRole ? QVariant(a.uv.x()) : QVariant(QString::number(a.uv.x(), 'f', 4));
  case V: return role == Qt::EditRole ? QVariant(a.uv.y()) : QVariant(QString::number(a.uv.y(), 'f', 4));
  default: return {};
  }
}

QVariant AnchorTableModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (role != Qt::DisplayRole) return {};
  if (orientation == Qt::Vertical) return section;
  switch (section) {
  case Surfel: return tr("Surfel");
  case Position: return tr("Position");
  case Texture: return tr("Texture");
  case U: return tr("u");
  case V: return tr("v");
  default: return {};
  }
}

Qt::ItemFlags AnchorTableModel::flags(const QModelIndex& index) const {
  Qt::ItemFlags f = QAbstractTableModel::flags(index);
  if (index.isValid() && index.column() != Position) f |= Qt::ItemIsEditable;
  return f;
}

bool AnchorTableModel::setData(const QModelIndex& index, const QVariant& value, int role) {
  if (!index.isValid() || role != Qt::EditRole) return false;
  const int row = index.row();
  bool ok = false;
  switch (index.column()) {
  case Surfel: {
    const int surfel = value.toInt(&ok);
    if (!ok || surfel < 0 || surfel >= m_model->surfelCount()) return false;
    m_model->setAnchorSurfel(row, surfel);
    return true;
  }
  case Texture: {
    const int id = value.toInt(&ok);
    if (!ok || id < 0 || id >= kTextureSlots) return false;
    m_model->setAnchorTexture(row, id);
    return true;
  }
  case U:
  case V: {
    const double x = value.toDouble(&ok);
    if (!ok || x < 0.0 || x > 1.0) return false;
    QPointF uv = m_model->anchors()[std::size_t(row)].uv;
    (index.column() == U ? uv.rx() : uv.ry()) = x;
    m_model->setAnchorUv(row, uv, false);
    return true;
  }
  default: return false;
  }
}

} // namespace surfeltex::texturemap
