#pragma once
/// @file anchorcommands.h
/// @brief Undo commands of the anchor editor: add, delete, change (uv drags merge), replace all.

#include "texturemapmodel.h"

#include <QUndoCommand>

namespace surfeltex::texturemap {

class AddAnchorCommand : public QUndoCommand {
public:
  AddAnchorCommand(TextureMapModel* model, int row, AnchorItem item);
  void redo() override;
  void undo() override;

private:
  TextureMapModel* m_model;
  int m_row;
  AnchorItem m_item;
};

class RemoveAnchorCommand : public QUndoCommand {
public:
  RemoveAnchorCommand(TextureMapModel* model, int row);
  void redo() override;
  void undo() override;

private:
  TextureMapModel* m_model;
  int m_row;
  AnchorItem m_item;
};

/// Replaces one anchor's fields. Kind::Uv and Kind::Surfel steps with `continuing` merge
/// into the previous step of the same kind and anchor (a drag is one undo step).
class ChangeAnchorCommand : public QUndoCommand {
public:
  enum class Kind { Uv, Texture, Surfel };
  ChangeAnchorCommand(TextureMapModel* model, int row, AnchorItem before, AnchorItem after,
                      Kind kind, bool continuing);
  void redo() override;
  void undo() override;
  int id() const override;
  bool mergeWith(const QUndoCommand* other) override;

private:
  TextureMapModel* m_model;
  int m_row;
  AnchorItem m_before, m_after;
  Kind m_kind;
  bool m_continuing;
};

class ReplaceAnchorsCommand : public QUndoCommand {
public:
  ReplaceAnchorsCommand(TextureMapModel* model, std::vector<AnchorItem> before,
                        std::vector<AnchorItem> after, const QString& text);
  void redo() override;
  void undo() override;

private:
  TextureMapModel* m_model;
  std::vector<AnchorItem> m_before, m_after;
};

} // namespace surfeltex::texturemap
