#pragma once
/// @file optionspanel.h
/// @brief Every option of `surfeltex run`'s parameterization and mapping, as widgets: first
/// evolution, projection, pole, phi = 0 direction and centre (or surfels for them), grids,
/// step limit, repair, fallbacks, threads, uv layout, wrap and filter. The choices and their
/// descriptions come from the library's enum tables, as the CLI's do. Each change is written
/// straight into the model's options; options the model gets otherwise (a project file) show.

#include <QWidget>

class QCheckBox;
class QComboBox;
class QLineEdit;
class QSpinBox;

namespace surfeltex::texturemap {

class TextureMapModel;

class OptionsPanel : public QWidget {
  Q_OBJECT
public:
  explicit OptionsPanel(TextureMapModel* model, QWidget* parent = nullptr);

  /// Parses "x,y,z" (commas or spaces). False if it is not three finite numbers.
  static bool parseVector(const QString& text, double out[3]);

  /// Shows the model's options (after a project was loaded), writing nothing back.
  void refresh();

private:
  void setVectorOption(QLineEdit* edit); ///< empty text: unset (automatic, the centroid)

  TextureMapModel* m_model;
  QComboBox* m_first;
  QComboBox* m_projection;
  QLineEdit* m_pole;
  QLineEdit* m_zero;
  QLineEdit* m_center;
  QSpinBox* m_poleSurfel;
  QSpinBox* m_zeroSurfel;
  QSpinBox* m_resolution;
  QSpinBox* m_harmonicResolution;
  QSpinBox* m_maxSteps;
  QSpinBox* m_threads;
  QCheckBox* m_repair;
  QCheckBox* m_fallbacks[3];
  QComboBox* m_layout;
  QComboBox* m_wrap;
  QComboBox* m_filter;
};

} // namespace surfeltex::texturemap
