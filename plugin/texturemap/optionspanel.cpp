#include "optionspanel.h"

#include "texturemapmodel.h"

#include "levelset/texturemap/textures.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QRegularExpression>
#include <QSignalBlocker>
#include <QSpinBox>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <limits>
#include <optional>
#include <span>
#include <vector>

namespace surfeltex::texturemap {

namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

namespace {

QString qt(std::string_view text) { return QString::fromUtf8(text.data(), int(text.size())); }

/// A combo box of an enum's choices: the spelling shown, the description as tooltip.
template <typename E>
QComboBox* enumCombo(QWidget* parent, const QString& name, std::span<const levelset::EnumName<E>> table, E current) {
  auto* combo = new QComboBox(parent);
  combo->setObjectName(name);
  for (const levelset::EnumName<E>& entry : table) {
    combo->addItem(qt(entry.name), int(entry.value));
    combo->setItemData(combo->count() - 1, qt(entry.description), Qt::ToolTipRole);
  }
  combo->setCurrentIndex(combo->findData(int(current)));
  return combo;
}

QString vectorText(const levelset::Vec3& v) {
  return QStringLiteral("%1,%2,%3").arg(v.x, 0, 'g', 17).arg(v.y, 0, 'g', 17).arg(v.z, 0, 'g', 17);
}

/// Empty for an unset vector (the automatic axis, the centroid).
QString optionalVectorText(const std::optional<levelset::Vec3>& v) { return v ? vectorText(*v) : QString(); }

QSpinBox* spin(QWidget* parent, const QString& name, int low, int high, int value, const QString& special = {}) {
  auto* box = new QSpinBox(parent);
  box->setObjectName(name);
  box->setRange(low, high);
  box->setValue(value);
  if (!special.isEmpty()) box->setSpecialValueText(special);
  return box;
}

} // namespace

bool OptionsPanel::parseVector(const QString& text, double out[3]) {
  const QStringList parts = text.split(QRegularExpression(QStringLiteral("[,\\s]+")), Qt::SkipEmptyParts);
  if (parts.size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    bool ok = false;
    out[k] = parts[k].toDouble(&ok);
    if (!ok || !std::isfinite(out[k])) return false;
  }
  return true;
}

OptionsPanel::OptionsPanel(TextureMapModel* model, QWidget* parent) : QWidget(parent), m_model(model) {
  sm::PipelineOptions& o = model->pipelineOptions();
  auto* form = new QFormLayout(this);
  form->setContentsMargins(0, 0, 0, 0);

  m_first = enumCombo(this, QStringLiteral("firstEvolutionCombo"), sm::first_evolution_names(), o.first);
  connect(m_first, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { m_model->pipelineOptions().first = sm::FirstEvolution(m_first->currentData().toInt()); });
  form->addRow(tr("First evolution"), m_first);

  m_projection = enumCombo(this, QStringLiteral("projectionCombo"), sm::projection_names(), o.sphere.projection);
  connect(m_projection, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] {
    m_model->pipelineOptions().sphere.projection = sm::SphereProjection(m_projection->currentData().toInt());
  });
  form->addRow(tr("Projection"), m_projection);

  auto vectorEdit = [this](const QString& name, const QString& text, const QString& placeholder) {
    auto* edit = new QLineEdit(text, this);
    edit->setObjectName(name);
    edit->setPlaceholderText(placeholder);
    return edit;
  };
  // Empty: the automatic pole and phi = 0 direction, the centroid.
  m_pole = vectorEdit(QStringLiteral("poleEdit"), optionalVectorText(o.sphere.pole), tr("auto (x,y,z)"));
  m_zero = vectorEdit(QStringLiteral("zeroEdit"), optionalVectorText(o.sphere.zero), tr("auto (x,y,z)"));
  m_center = vectorEdit(QStringLiteral("centerEdit"), QString(), tr("centroid"));
  for (QLineEdit* edit : {m_pole, m_zero, m_center})
    connect(edit, &QLineEdit::textChanged, this, [this, edit] { setVectorOption(edit); });
  form->addRow(tr("Pole (theta = 0)"), m_pole);
  form->addRow(tr("phi = 0 direction"), m_zero);
  form->addRow(tr("Centre"), m_center);

  m_poleSurfel = spin(this, QStringLiteral("poleSurfelSpin"), -1, std::numeric_limits<int>::max(), -1, tr("none"));
  m_zeroSurfel = spin(this, QStringLiteral("zeroSurfelSpin"), -1, std::numeric_limits<int>::max(), -1, tr("none"));
  auto surfelOption = [](int value) {
    return value < 0 ? std::optional<std::size_t>() : std::optional<std::size_t>(std::size_t(value));
  };
  connect(m_poleSurfel, qOverload<int>(&QSpinBox::valueChanged), this,
          [this, surfelOption](int v) { m_model->pipelineOptions().sphere.pole_surfel = surfelOption(v); });
  connect(m_zeroSurfel, qOverload<int>(&QSpinBox::valueChanged), this,
          [this, surfelOption](int v) { m_model->pipelineOptions().sphere.zero_surfel = surfelOption(v); });
  form->addRow(tr("Pole through surfel"), m_poleSurfel);
  form->addRow(tr("phi = 0 through surfel"), m_zeroSurfel);

  m_resolution = spin(this, QStringLiteral("resolutionSpin"), -1, 4096, o.resolution);
  m_resolution->setToolTip(tr("First-evolution grid cells along the longest axis (0: auto; -1: from the surfel radii)"));
  connect(m_resolution, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int v) { m_model->pipelineOptions().resolution = v; });
  form->addRow(tr("Grid cells"), m_resolution);
  m_harmonicResolution =
      spin(this, QStringLiteral("harmonicResolutionSpin"), 8, sm::HarmonicOptions::kMaxResolution, o.sphere.harmonic.resolution);
  connect(m_harmonicResolution, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int v) { m_model->pipelineOptions().sphere.harmonic.resolution = v; });
  form->addRow(tr("Harmonic grid cells"), m_harmonicResolution);
  m_maxSteps = spin(this, QStringLiteral("maxStepsSpin"), 1, std::numeric_limits<int>::max(), int(o.max_steps));
  connect(m_maxSteps, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int v) { m_model->pipelineOptions().max_steps = v; });
  form->addRow(tr("Step limit"), m_maxSteps);
  m_threads = spin(this, QStringLiteral("threadsSpin"), 0, 1024, o.threads, tr("all"));
  m_threads->setToolTip(tr("Worker threads; the result does not depend on them"));
  connect(m_threads, qOverload<int>(&QSpinBox::valueChanged), this,
          [this](int v) { m_model->pipelineOptions().threads = v; });
  form->addRow(tr("Threads"), m_threads);

  m_repair = new QCheckBox(tr("Repair fold-overs"), this);
  m_repair->setObjectName(QStringLiteral("repairCheck"));
  m_repair->setChecked(o.repair_folds);
  connect(m_repair, &QCheckBox::toggled, this, [this](bool on) { m_model->pipelineOptions().repair_folds = on; });
  form->addRow(QString(), m_repair);

  // The fallbacks, in the pipeline's order; unticked ones leave the list.
  const sm::SphereProjection fallbacks[3] = {sm::SphereProjection::Tutte, sm::SphereProjection::Hierarchical,
                                             sm::SphereProjection::Harmonic};
  auto* fallbackRow = new QHBoxLayout;
  for (int k = 0; k < 3; ++k) {
    m_fallbacks[k] = new QCheckBox(qt(sm::to_string(fallbacks[k])), this);
    m_fallbacks[k]->setObjectName(qt(sm::to_string(fallbacks[k])) + QStringLiteral("FallbackCheck"));
    m_fallbacks[k]->setToolTip(qt(sm::description(fallbacks[k])));
    m_fallbacks[k]->setChecked(true);
    fallbackRow->addWidget(m_fallbacks[k]);
    connect(m_fallbacks[k], &QCheckBox::toggled, this, [this, fallbacks] {
      std::vector<sm::SphereProjection>& list = m_model->pipelineOptions().fallbacks;
      list.clear();
      for (int j = 0; j < 3; ++j)
        if (m_fallbacks[j]->isChecked()) list.push_back(fallbacks[j]);
    });
  }
  form->addRow(tr("Fallbacks"), fallbackRow);

  m_layout = enumCombo(this, QStringLiteral("layoutCombo"), sm::uv_layout_names(), o.sphere.layout);
  connect(m_layout, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { m_model->setUvLayout(sm::UvLayout(m_layout->currentData().toInt())); });
  form->addRow(tr("Default uv"), m_layout);

  tx::TextureOptions& t = model->textureOptions();
  m_wrap = enumCombo(this, QStringLiteral("wrapCombo"), tx::texture_wrap_names(), t.wrap);
  connect(m_wrap, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { m_model->textureOptions().wrap = tx::TextureWrap(m_wrap->currentData().toInt()); });
  form->addRow(tr("Wrap"), m_wrap);
  m_filter = enumCombo(this, QStringLiteral("filterCombo"), tx::texture_filter_names(), t.filter);
  connect(m_filter, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { m_model->textureOptions().filter = tx::TextureFilter(m_filter->currentData().toInt()); });
  form->addRow(tr("Filter"), m_filter);
  connect(model, &TextureMapModel::optionsChanged, this, &OptionsPanel::refresh);
}

void OptionsPanel::refresh() {
  const QList<QWidget*> widgets = findChildren<QWidget*>();
  std::vector<std::unique_ptr<QSignalBlocker>> blockers;
  for (QWidget* w : widgets) blockers.push_back(std::make_unique<QSignalBlocker>(w));
  const sm::PipelineOptions& o = m_model->pipelineOptions();
  auto select = [](QComboBox* combo, int value) { combo->setCurrentIndex(combo->findData(value)); };
  select(m_first, int(o.first));
  select(m_projection, int(o.sphere.projection));
  select(m_layout, int(o.sphere.layout));
  select(m_wrap, int(m_model->textureOptions().wrap));
  select(m_filter, int(m_model->textureOptions().filter));
  for (QLineEdit* edit : {m_pole, m_zero, m_center}) edit->setStyleSheet(QString());
  m_pole->setText(optionalVectorText(o.sphere.pole));
  m_zero->setText(optionalVectorText(o.sphere.zero));
  m_center->setText(optionalVectorText(o.sphere.center));
  m_poleSurfel->setValue(o.sphere.pole_surfel ? int(*o.sphere.pole_surfel) : -1);
  m_zeroSurfel->setValue(o.sphere.zero_surfel ? int(*o.sphere.zero_surfel) : -1);
  m_resolution->setValue(o.resolution);
  m_harmonicResolution->setValue(o.sphere.harmonic.resolution);
  m_maxSteps->setValue(int(std::min<std::int64_t>(o.max_steps, std::numeric_limits<int>::max())));
  m_threads->setValue(o.threads);
  m_repair->setChecked(o.repair_folds);
  const sm::SphereProjection fallbacks[3] = {sm::SphereProjection::Tutte, sm::SphereProjection::Hierarchical,
                                             sm::SphereProjection::Harmonic};
  for (int k = 0; k < 3; ++k)
    m_fallbacks[k]->setChecked(std::find(o.fallbacks.begin(), o.fallbacks.end(), fallbacks[k]) != o.fallbacks.end());
}

void OptionsPanel::setVectorOption(QLineEdit* edit) {
  double v[3];
  const bool empty = edit->text().trimmed().isEmpty();
  const bool ok = empty || parseVector(edit->text(), v);
  edit->setStyleSheet(ok ? QString() : QStringLiteral("color: #c00000"));
  if (!ok) return;
  const std::optional<levelset::Vec3> value = empty ? std::nullopt : std::optional<levelset::Vec3>({v[0], v[1], v[2]});
  sm::ParameterizationOptions& sphere = m_model->pipelineOptions().sphere;
  if (edit == m_pole) sphere.pole = value;
  if (edit == m_zero) sphere.zero = value;
  if (edit == m_center) sphere.center = value;
}

} // namespace surfeltex::texturemap
