#pragma once
/// @file anchortablemodel.h
/// @brief Table adaptor over TextureMapModel's anchors: surfel, position, texture ID, u, v.
/// Edits of surfel / texture / u / v go through the model's undoable setters.

#include <QAbstractTableModel>

namespace surfeltex::texturemap {

class TextureMapModel;

class AnchorTableModel : public QAbstractTableModel {
  Q_OBJECT
public:
  enum Column { Surfel, Position, Texture, U, V, ColumnCount };
  explicit AnchorTableModel(TextureMapModel* model, QObject* parent = nullptr);

  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role) const override;
  Qt::ItemFlags flags(const QModelIndex& index) const override;
  bool setData(const QModelIndex& index, const QVariant& value, int role) override;

private:
  TextureMapModel* m_model;
};

} // namespace surfeltex::texturemap
