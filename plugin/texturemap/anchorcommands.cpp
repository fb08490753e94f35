#include "anchorcommands.h"

namespace surfeltex::texturemap {

AddAnchorCommand::AddAnchorCommand(TextureMapModel* model, int row, AnchorItem item)
    : m_model(model), m_row(row), m_item(item) {
  setText(QObject::tr("Add anchor on surfel %1").arg(item.surfel));
}
void AddAnchorCommand::redo() { m_model->insertAnchorRaw(m_row, m_item); }
void AddAnchorCommand::undo() { m_model->removeAnchorRaw(m_row); }

RemoveAnchorCommand::RemoveAnchorCommand(TextureMapModel* model, int row)
    : m_model(model), m_row(row), m_item(model->anchors().at(std::size_t(row))) {
  setText(QObject::tr("Delete anchor %1").arg(row));
}
void RemoveAnchorCommand::redo() { m_model->removeAnchorRaw(m_row); }
void RemoveAnchorCommand::undo() { m_model->insertAnchorRaw(m_row, m_item); }

ChangeAnchorCommand::ChangeAnchorCommand(TextureMapModel* model, int row, AnchorItem before,
                                         AnchorItem after, Kind kind, bool continuing)
    : m_model(model), m_row(row), m_before(before), m_after(after), m_kind(kind),
      m_continuing(continuing) {
  switch (kind) {
  case Kind::Uv: setText(QObject::tr("Move anchor %1 in the texture").arg(row)); break;
  case Kind::Texture: setText(QObject::tr("Set texture of anchor %1").arg(row)); break;
  case Kind::Surfel: setText(QObject::tr("Move anchor %1 to another surfel").arg(row)); break;
  }
}
void ChangeAnchorCommand::redo() { m_model->setAnchorRaw(m_row, m_after); }
void ChangeAnchorCommand::undo() { m_model->setAnchorRaw(m_row, m_before); }
int ChangeAnchorCommand::id() const {
  switch (m_kind) {
  case Kind::Uv: return 0x5f1;
  case Kind::Surfel: return 0x5f2;
  case Kind::Texture: break;
  }
  return -1;
}
bool ChangeAnchorCommand::mergeWith(const QUndoCommand* other) {
  const auto* next = static_cast<const ChangeAnchorCommand*>(other);
  if (next->m_row != m_row || !next->m_continuing) return false;
  m_after = next->m_after;
  return true;
}

ReplaceAnchorsCommand::ReplaceAnchorsCommand(TextureMapModel* model, std::vector<AnchorItem> before,
                                             std::vector<AnchorItem> after, const QString& text)
    : m_model(model), m_before(std::move(before)), m_after(std::move(after)) {
  setText(text);
}
void ReplaceAnchorsCommand::redo() { m_model->setAnchorsRaw(m_after); }
void ReplaceAnchorsCommand::undo() { m_model->setAnchorsRaw(m_before); }

} // namespace surfeltex::texturemap
