#pragma once
/// @file texturemapplugin.h
/// @brief The texture-mapping tool plug-in. In its mode ("Place anchors", key P) a click
/// on the model adds an anchor at the picked surfel, once the model is parameterized (an
/// anchor takes its first (u, v) from the parameterization); a press on a marker selects
/// that anchor and dragging it over the model moves it to the surfel under the cursor (one
/// undo step). Markers of hidden surfels are neither drawn nor picked. Apply writes the
/// mapped colours into the viewer's scene. Opening a textured model with a project file
/// beside it (TextureMapModel::projectPathFor) asks whether to load it.

#include "texturemapmodel.h"
#include "toolplugin.h"

#include <QObject>
#include <QPointer>

namespace surfeltex::texturemap {

class TextureMapDock;

class TextureMapPlugin : public QObject, public ToolPlugin {
  Q_OBJECT
  Q_PLUGIN_METADATA(IID SurfeltexToolPlugin_iid FILE "texturemap.json")
  Q_INTERFACES(surfeltex::ToolPlugin)
public:
  explicit TextureMapPlugin(QObject* parent = nullptr);

  QString name() const override { return QStringLiteral("Texture Mapping"); }
  QIcon icon() const override;
  QString modeName() const override { return tr("Place anchors"); }
  QKeySequence shortcut() const override { return QKeySequence(Qt::Key_P); }
  void attach(ViewerHost* host) override;
  QWidget* createDockWidget(QWidget* parent) override;
  bool mousePressEvent(QMouseEvent* event) override;
  bool mouseMoveEvent(QMouseEvent* event) override;
  bool mouseReleaseEvent(QMouseEvent* event) override;
  bool mouseClickEvent(QMouseEvent* event) override;
  void paintOverlay(QPainter& painter) override;

  TextureMapModel* model() { return &m_model; }

private:
  int anchorNear(const QPointF& viewPos) const;
  void offerProject(const QString& modelPath);

  ViewerHost* m_host = nullptr;
  TextureMapModel m_model;
  QPointer<TextureMapDock> m_dock;
  int m_dragRow = -1;       ///< the anchor whose marker is being dragged
  bool m_dragMoved = false; ///< the drag has moved it (later steps merge into one undo step)
};

} // namespace surfeltex::texturemap
