#pragma once
/// @file texturemapdock.h
/// @brief The texture-mapping tool's dock: eight texture slots, the texture view, the
/// anchor table with delete (also the Delete key) / undo / redo, the options of
/// `surfeltex run` (OptionsPanel), Parameterize, Apply and image loading (in the worker:
/// one progress bar and Cancel), and saving / loading the project (anchors, textures,
/// options) and the textured SFL.
/// Its width never follows its texts: the undo / redo buttons keep their labels (the step
/// is in the tooltip) and the status texts wrap within the width the dock has.

#include <QWidget>

class QAction;
class QButtonGroup;
class QLabel;
class QProgressBar;
class QPushButton;
class QTableView;
class QToolButton;

namespace surfeltex::texturemap {

class AnchorTableModel;
class OptionsPanel;
class TextureMapModel;
class TextureView;

class TextureMapDock : public QWidget {
  Q_OBJECT
public:
  explicit TextureMapDock(TextureMapModel* model, QWidget* parent = nullptr);
  TextureMapModel* model() const { return m_model; }
  TextureView* textureView() const { return m_textureView; }
  QTableView* anchorTable() const { return m_table; }

signals:
  /// Every status text, for the host's status bar too.
  void statusMessage(const QString& text);

public slots:
  void loadTextureDialog();
  void saveAnchorsDialog();
  void loadAnchorsDialog();
  /// Starts loading a project / anchor file (TextureMapModel::startLoadAnchors); the outcome
  /// in the status. False if it did not start (no model, a job runs).
  bool loadProject(const QString& path);
  void saveSflDialog();
  void applyMapping();

private:
  void updateSlot(int id);
  void updateButtons();
  void syncSelection();
  void showStatus(const QString& text);

  TextureMapModel* m_model;
  AnchorTableModel* m_tableModel;
  QButtonGroup* m_slots;
  TextureView* m_textureView;
  QTableView* m_table;
  OptionsPanel* m_options;
  QPushButton* m_loadTexture;
  QPushButton* m_parameterize;
  QPushButton* m_cancel;
  QPushButton* m_apply;
  QPushButton* m_delete;
  QAction* m_deleteAction;
  QProgressBar* m_progress;
  QLabel* m_hint;
  QLabel* m_status;
};

} // namespace surfeltex::texturemap
