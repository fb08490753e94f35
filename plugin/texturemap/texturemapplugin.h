#pragma once
/// @file texturemapplugin.h
/// @brief The texture-mapping tool plug-in: a click on the model adds an anchor at the
/// picked surfel (or selects the anchor under the cursor); anchors are drawn on the model;
/// Apply writes the mapped colours into the viewer's scene.

#include "texturemapmodel.h"
#include "toolplugin.h"

#include <QObject>

namespace surfeltex::texturemap {

class TextureMapPlugin : public QObject, public ToolPlugin {
  Q_OBJECT
  Q_PLUGIN_METADATA(IID SurfeltexToolPlugin_iid FILE "texturemap.json")
  Q_INTERFACES(surfeltex::ToolPlugin)
public:
  explicit TextureMapPlugin(QObject* parent = nullptr);

  QString name() const override { return QStringLiteral("Texture Mapping"); }
  QIcon icon() const override;
  void attach(ViewerHost* host) override;
  QWidget* createDockWidget(QWidget* parent) override;
  bool mousePressEvent(QMouseEvent* event) override;
  void paintOverlay(QPainter& painter) override;

  TextureMapModel* model() { return &m_model; }

private:
  int anchorNear(const QPointF& viewPos) const;

  ViewerHost* m_host = nullptr;
  TextureMapModel m_model;
};

} // namespace surfeltex::texturemap
