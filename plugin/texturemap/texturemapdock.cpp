#include "texturemapdock.h"

#include "anchortablemodel.h"
#include "optionspanel.h"
#include "texturemapmodel.h"
#include "textureview.h"

#include <QAction>
#include <QButtonGroup>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QTableView>
#include <QStyledItemDelegate>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

namespace surfeltex::texturemap {


namespace {

/// A label that wraps its text within the width it gets and never asks for more.
QLabel* wrappingLabel(QWidget* parent) {
  auto* label = new QLabel(parent);
  label->setWordWrap(true);
  label->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  return label;
}

/// Undo or redo with a fixed label; the step it would take is its tooltip.
QAction* undoAction(QUndoStack* stack, bool redo, QObject* parent) {
  auto* action = new QAction(redo ? QObject::tr("Redo") : QObject::tr("Undo"), parent);
  if (redo) {
    action->setShortcuts({QKeySequence(QStringLiteral("Ctrl+Shift+Z")), QKeySequence(QStringLiteral("Ctrl+Y"))});
    QObject::connect(action, &QAction::triggered, stack, &QUndoStack::redo);
    QObject::connect(stack, &QUndoStack::canRedoChanged, action, &QAction::setEnabled);
    QObject::connect(stack, &QUndoStack::redoTextChanged, action, [action](const QString& text) {
      action->setToolTip(text.isEmpty() ? QObject::tr("Redo") : QObject::tr("Redo: %1").arg(text));
    });
    action->setEnabled(stack->canRedo());
  } else {
    action->setShortcut(QKeySequence(QStringLiteral("Ctrl+Z")));
    QObject::connect(action, &QAction::triggered, stack, &QUndoStack::undo);
    QObject::connect(stack, &QUndoStack::canUndoChanged, action, &QAction::setEnabled);
    QObject::connect(stack, &QUndoStack::undoTextChanged, action, [action](const QString& text) {
      action->setToolTip(text.isEmpty() ? QObject::tr("Undo") : QObject::tr("Undo: %1").arg(text));
    });
    action->setEnabled(stack->canUndo());
  }
  return action;
}

/// Edits u and v with six decimals (QDoubleSpinBox's default two would round 0.1889 to
/// 0.19); an edit that leaves the value as shown changes nothing and adds no undo step.
class UvDelegate : public QStyledItemDelegate {
public:
  using QStyledItemDelegate::QStyledItemDelegate;

  QWidget* createEditor(QWidget* parent, const QStyleOptionViewItem& option,
                        const QModelIndex& index) const override {
    if (!isUv(index)) return QStyledItemDelegate::createEditor(parent, option, index);
    auto* editor = new QDoubleSpinBox(parent);
    editor->setDecimals(6);
    editor->setRange(0.0, 1.0);
    editor->setSingleStep(0.01);
    editor->setFrame(false);
    return editor;
  }

  void setModelData(QWidget* editor, QAbstractItemModel* model, const QModelIndex& index) const override {
    auto* spin = qobject_cast<QDoubleSpinBox*>(editor);
    if (!spin || !isUv(index)) return QStyledItemDelegate::setModelData(editor, model, index);
    spin->interpretText();
    // The editor showed the stored value rounded to its decimals; unchanged, keep it.
    const double shown = QString::number(index.data(Qt::EditRole).toDouble(), 'f', spin->decimals()).toDouble();
    if (spin->value() == shown) return;
    model->setData(index, spin->value(), Qt::EditRole);
  }

private:
  static bool isUv(const QModelIndex& index) {
    return index.column() == AnchorTableModel::U || index.column() == AnchorTableModel::V;
  }
};

} // namespace

TextureMapDock::TextureMapDock(TextureMapModel* model, QWidget* parent)
    : QWidget(parent), m_model(model), m_tableModel(new AnchorTableModel(model, this)) {
  auto* layout = new QVBoxLayout(this);

  // Texture slots 0..7
  auto* slotGrid = new QGridLayout;
  m_slots = new QButtonGroup(this);
  m_slots->setExclusive(true);
  for (int id = 0; id < kTextureSlots; ++id) {
    auto* button = new QToolButton(this);
    button->setObjectName(QStringLiteral("textureSlot%1").arg(id));
    button->setCheckable(true);
    button->setToolButtonStyle(Qt::ToolButtonTextUnderIcon);
    button->setIconSize(QSize(48, 24));
    button->setText(QStringLiteral("ID %1").arg(id));
    button->setChecked(id == model->currentTexture());
    m_slots->addButton(button, id);
    slotGrid->addWidget(button, id / 4, id % 4);
  }
  connect(m_slots, &QButtonGroup::idClicked, model, &TextureMapModel::setCurrentTexture);
  m_loadTexture = new QPushButton(tr("Load image..."), this);
  m_loadTexture->setObjectName(QStringLiteral("loadTextureButton"));
  connect(m_loadTexture, &QPushButton::clicked, this, &TextureMapDock::loadTextureDialog);
  layout->addLayout(slotGrid);
  layout->addWidget(m_loadTexture);

  m_textureView = new TextureView(model, this);
  m_textureView->setObjectName(QStringLiteral("textureView"));
  m_textureView->setMinimumHeight(160);
  layout->addWidget(m_textureView, 2);

  // Anchor table + edit buttons
  m_table = new QTableView(this);
  m_table->setObjectName(QStringLiteral("anchorTable"));
  m_table->setModel(m_tableModel);
  m_table->setItemDelegate(new UvDelegate(m_table));
  m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
  m_table->setSelectionMode(QAbstractItemView::SingleSelection);
  m_table->horizontalHeader()->setStretchLastSection(true);
  m_table->verticalHeader()->setDefaultSectionSize(20);
  layout->addWidget(m_table, 1);
  auto* editRow = new QHBoxLayout;
  m_delete = new QPushButton(tr("Delete"), this);
  m_delete->setObjectName(QStringLiteral("deleteAnchorButton"));
  m_delete->setToolTip(tr("Delete the selected anchor (Del)"));
  // The Delete key anywhere in the window (a cell editor keeps it for its text).
  m_deleteAction = new QAction(tr("Delete anchor"), this);
  m_deleteAction->setShortcut(QKeySequence::Delete);
  addAction(m_deleteAction);
  connect(m_deleteAction, &QAction::triggered, this, [this] { m_model->removeAnchor(m_model->currentAnchor()); });
  connect(m_delete, &QPushButton::clicked, m_deleteAction, &QAction::trigger);
  auto* undo = new QToolButton(this);
  undo->setObjectName(QStringLiteral("undoButton"));
  undo->setDefaultAction(undoAction(model->undoStack(), false, this));
  auto* redo = new QToolButton(this);
  redo->setObjectName(QStringLiteral("redoButton"));
  redo->setDefaultAction(undoAction(model->undoStack(), true, this));
  m_hint = wrappingLabel(this);
  m_hint->setObjectName(QStringLiteral("hintLabel"));
  editRow->addWidget(m_hint, 1);
  editRow->addWidget(m_delete);
  editRow->addWidget(undo);
  editRow->addWidget(redo);
  layout->addLayout(editRow);

  // Parameterization and mapping options (those of `surfeltex run`), shown on demand
  auto* options = new QGroupBox(tr("Options"), this);
  options->setObjectName(QStringLiteral("optionsGroup"));
  options->setCheckable(true);
  options->setChecked(false);
  auto* optionsLayout = new QVBoxLayout(options);
  m_options = new OptionsPanel(model, options);
  m_options->setObjectName(QStringLiteral("optionsPanel"));
  m_options->setVisible(false);
  optionsLayout->addWidget(m_options);
  connect(options, &QGroupBox::toggled, m_options, &QWidget::setVisible);
  layout->addWidget(options);
  auto* paramRow = new QHBoxLayout;
  m_parameterize = new QPushButton(tr("Parameterize"), this);
  m_parameterize->setObjectName(QStringLiteral("parameterizeButton"));
  m_cancel = new QPushButton(tr("Cancel"), this);
  m_cancel->setObjectName(QStringLiteral("cancelButton"));
  m_progress = new QProgressBar(this);
  m_progress->setObjectName(QStringLiteral("progressBar"));
  m_progress->setRange(0, 100);
  paramRow->addWidget(m_parameterize);
  paramRow->addWidget(m_progress, 1);
  paramRow->addWidget(m_cancel);
  layout->addLayout(paramRow);
  connect(m_parameterize, &QPushButton::clicked, model, &TextureMapModel::startParameterization);
  connect(m_cancel, &QPushButton::clicked, model, &TextureMapModel::cancel);
  connect(model, &TextureMapModel::parameterizationStarted, this, [this] {
    showStatus(tr("parameterizing..."));
    updateButtons();
  });
  connect(model, &TextureMapModel::progressChanged, this, [this](int percent, const QString& stage) {
    m_progress->setValue(percent);
    m_progress->setFormat(stage + QStringLiteral(" %p%"));
  });
  connect(model, &TextureMapModel::parameterizationFinished, this, [this](bool ok, const QString& message) {
    if (!ok) m_progress->setValue(0);
    showStatus(ok ? message : tr("parameterization: %1").arg(message));
    updateButtons();
  });
  connect(model, &TextureMapModel::applyStarted, this, [this] {
    showStatus(tr("applying..."));
    updateButtons();
  });
  connect(model, &TextureMapModel::applyFinished, this, [this](bool ok, const QString& message) {
    if (!ok) m_progress->setValue(0);
    showStatus(ok ? message : tr("apply: %1").arg(message));
    updateButtons();
  });
  connect(model, &TextureMapModel::projectLoadFinished, this, [this](bool ok, const QString& message) {
    if (!ok) m_progress->setValue(0);
    showStatus(message);
    updateButtons();
  });
  connect(model, &TextureMapModel::textureLoadStarted, this, [this](int id) {
    showStatus(tr("loading texture %1...").arg(id));
    updateButtons();
  });
  connect(model, &TextureMapModel::textureLoadFinished, this, [this](int, bool ok, const QString& message) {
    if (!ok) m_progress->setValue(0);
    showStatus(message);
    updateButtons();
  });

  // Apply + files
  auto* applyRow = new QHBoxLayout;
  m_apply = new QPushButton(tr("Apply"), this);
  m_apply->setObjectName(QStringLiteral("applyButton"));
  connect(m_apply, &QPushButton::clicked, this, &TextureMapDock::applyMapping);
  auto* saveAnchors = new QPushButton(tr("Save anchors..."), this);
  saveAnchors->setObjectName(QStringLiteral("saveAnchorsButton"));
  connect(saveAnchors, &QPushButton::clicked, this, &TextureMapDock::saveAnchorsDialog);
  auto* loadAnchors = new QPushButton(tr("Load anchors..."), this);
  loadAnchors->setObjectName(QStringLiteral("loadAnchorsButton"));
  connect(loadAnchors, &QPushButton::clicked, this, &TextureMapDock::loadAnchorsDialog);
  auto* saveSfl = new QPushButton(tr("Save SFL..."), this);
  saveSfl->setObjectName(QStringLiteral("saveSflButton"));
  connect(saveSfl, &QPushButton::clicked, this, &TextureMapDock::saveSflDialog);
  applyRow->addWidget(m_apply);
  applyRow->addWidget(loadAnchors);
  applyRow->addWidget(saveAnchors);
  applyRow->addWidget(saveSfl);
  layout->addLayout(applyRow);
  m_status = wrappingLabel(this);
  m_status->setObjectName(QStringLiteral("statusLabel"));
  layout->addWidget(m_status);

  // Model -> widgets
  connect(model, &TextureMapModel::textureChanged, this, &TextureMapDock::updateSlot);
  connect(model, &TextureMapModel::currentTextureChanged, this, [this](int id) {
    if (QAbstractButton* b = m_slots->button(id)) b->setChecked(true);
  });
  connect(model, &TextureMapModel::currentAnchorChanged, this, [this] {
    syncSelection();
    updateButtons();
  });
  connect(model, &TextureMapModel::anchorsReset, this, &TextureMapDock::syncSelection);
  connect(model, &TextureMapModel::anchorInserted, this, &TextureMapDock::syncSelection);
  connect(model, &TextureMapModel::modelChanged, this, [this] {
    // A new model: nothing said about the previous one still holds.
    m_progress->setValue(0);
    m_progress->setFormat(QStringLiteral("%p%"));
    m_status->clear();
    updateButtons();
  });
  connect(model, &TextureMapModel::applied, this, [this] { showStatus(tr("textures applied")); });
  connect(m_table->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
          [this](const QModelIndex& current) {
            if (current.isValid()) m_model->setCurrentAnchor(current.row());
          });
  updateButtons();
}

void TextureMapDock::syncSelection() {
  const int row = m_model->currentAnchor();
  QItemSelectionModel* selection = m_table->selectionModel();
  if (row < 0) {
    selection->clearSelection();
    return;
  }
  if (selection->currentIndex().row() != row)
    selection->setCurrentIndex(m_tableModel->index(row, 0),
                               QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
}

void TextureMapDock::updateSlot(int id) {
  QAbstractButton* button = m_slots->button(id);
  if (!button) return;
  const QImage image = m_model->textureImage(id);
  button->setIcon(QIcon(QPixmap::fromImage(image.scaled(96, 48, Qt::KeepAspectRatio, Qt::SmoothTransformation))));
  button->setToolTip(m_model->texturePath(id));
}

void TextureMapDock::updateButtons() {
  const bool busy = m_model->isBusy();
  m_parameterize->setEnabled(m_model->hasModel() && !busy);
  m_cancel->setEnabled(busy);
  m_apply->setEnabled(m_model->hasParameterization() && !busy);
  m_loadTexture->setEnabled(!busy);
  m_delete->setEnabled(m_model->currentAnchor() >= 0);
  m_deleteAction->setEnabled(m_delete->isEnabled());
  m_hint->setText(m_model->hasParameterization()
                      ? tr("Place anchors (P): click the model; drag a marker to move it.")
                      : tr("Parameterize first: anchors take their (u, v) from it."));
}

void TextureMapDock::showStatus(const QString& text) {
  m_status->setText(text);
  if (!text.isEmpty()) emit statusMessage(text);
}

void TextureMapDock::loadTextureDialog() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Texture image for ID %1").arg(m_model->currentTexture()), QString(),
      tr("Images (*.png *.jpg *.jpeg *.bmp *.tif *.tiff *.exr *.webp *.tga *.hdr);;All files (*)"));
  if (path.isEmpty()) return;
  if (!m_model->startLoadTexture(m_model->currentTexture(), path)) showStatus(tr("busy: cancel the running job first"));
}

void TextureMapDock::saveAnchorsDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save anchors"), QString(),
                                                    tr("Anchor JSON (*.json)"));
  QString error;
  if (path.isEmpty()) return;
  showStatus(m_model->saveAnchors(path, &error) ? tr("saved the anchors, textures and options to %1").arg(path)
                                                : error);
}

void TextureMapDock::loadAnchorsDialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Load anchors"), QString(),
                                                    tr("Anchor JSON (*.json);;All files (*)"));
  if (!path.isEmpty()) loadProject(path);
}

bool TextureMapDock::loadProject(const QString& path) {
  const bool started = m_model->startLoadAnchors(path);
  showStatus(started ? tr("loading %1...").arg(path) : tr("%1: %2").arg(path, m_model->jobError()));
  updateButtons();
  return started;
}

void TextureMapDock::saveSflDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save textured model"), QString(),
                                                    tr("SFL (*.sfl)"));
  QString error;
  if (path.isEmpty()) return;
  showStatus(m_model->saveSfl(path, &error) ? tr("saved the textured model to %1, its anchors, textures and "
                                                "options to %2")
                                                 .arg(path, TextureMapModel::projectPathFor(path))
                                           : error);
}

void TextureMapDock::applyMapping() {
  if (!m_model->startApply()) showStatus(tr("apply: %1").arg(m_model->jobError()));
}

} // namespace surfeltex::texturemap
