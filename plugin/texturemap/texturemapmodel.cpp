#include "texturemapmodel.h"

#include "anchorcommands.h"
#include "texturepreview.h"

#include "levelset/base/error.h"
#include "levelset/base/interrupter.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/map.h"

#include <sfl/io.h>

#include <QDir>
#include <QFileInfo>
#include <QtConcurrent/QtConcurrentRun>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>

namespace surfeltex::texturemap {

namespace su = levelset::surfels;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

/// Interrupter shared between the GUI (cancel, progress display) and the worker thread.
class ProgressInterrupter : public levelset::Interrupter {
public:
  void start(const std::string& stage) override {
    std::lock_guard lock(m_mutex);
    m_stage = stage;
    m_percent = 0;
  }
  bool was_interrupted(double percent) override {
    if (percent >= 0) m_percent = int(std::clamp(percent, 0.0, 100.0));
    return m_cancel.load();
  }
  void cancel() { m_cancel = true; }
  bool cancelled() const { return m_cancel.load(); }
  int percent() const { return m_percent.load(); }
  std::string stage() const {
    std::lock_guard lock(m_mutex);
    return m_stage;
  }

private:
  std::atomic<bool> m_cancel{false};
  std::atomic<int> m_percent{0};
  mutable std::mutex m_mutex;
  std::string m_stage;
};

struct LoadedTexture {
  int id = 0;
  QString path;
  QImage image;
};

struct TextureMapModel::WorkerResult {
  std::optional<sm::Parameterization> param; ///< Parameterize
  bool reused = false;
  std::optional<sfl::Scene> mapped;          ///< Apply: the working scene with the mapping stored
  std::vector<AnchorItem> anchors;           ///< LoadProject
  std::vector<LoadedTexture> textures;
  std::optional<tx::ProjectOptions> options;
  QString projectPath;
  bool projectLoaded = false;
  int textureId = -1;                        ///< LoadTexture
  QString texturePath;
  QImage textureImage;
  bool cancelled = false;
  QString error;
};

TextureMapModel::TextureMapModel(QObject* parent) : QObject(parent) {
  m_progressTimer.setInterval(50);
  connect(&m_progressTimer, &QTimer::timeout, this, &TextureMapModel::pollProgress);
}

TextureMapModel::~TextureMapModel() {
  cancel();
  waitForWorker();
}

void TextureMapModel::setSurfels(const SurfelData& data) {
  cancel();
  waitForWorker();
  m_undo.clear();
  m_anchors.clear();
  m_currentAnchor = -1;
  m_param.reset();
  m_reused = false;
  m_applied = false;
  m_cloud = data.cloud;
  if (data.size() == 0) {
    m_scene.reset();
  } else if (data.source) {
    m_scene = std::make_shared<sfl::Scene>(*data.source);
  } else {
    m_scene = std::make_shared<sfl::Scene>(
        su::scene_from_cloud(m_cloud, data.title.isEmpty() ? "surfeltex" : data.title.toStdString()));
  }
  emit anchorsReset();
  emit currentAnchorChanged(-1);
  emit modelChanged();
}

QVector3D TextureMapModel::surfelPosition(int index) const {
  if (index < 0 || index >= surfelCount()) return {};
  const levelset::Vec3& p = m_cloud.positions[std::size_t(index)];
  return QVector3D(float(p.x), float(p.y), float(p.z));
}

// --- anchors -----------------------------------------------------------------------

int TextureMapModel::addAnchor(int surfel, int texture, std::optional<QPointF> uv) {
  if (surfel < 0 || surfel >= surfelCount() || texture < 0 || texture >= kTextureSlots) return -1;
  AnchorItem item;
  item.surfel = surfel;
  item.texture = texture;
  if (uv) {
    item.uv = *uv;
  } else if (m_param) {
    const levelset::Vec2 d = m_param->default_uv(std::size_t(surfel));
    item.uv = QPointF(d.x, d.y);
  }
  const int row = anchorCount();
  m_undo.push(new AddAnchorCommand(this, row, item));
  setCurrentAnchor(row);
  return row;
}

void TextureMapModel::removeAnchor(int row) {
  if (row < 0 || row >= anchorCount()) return;
  m_undo.push(new RemoveAnchorCommand(this, row));
}

void TextureMapModel::setAnchorUv(int row, const QPointF& uv, bool continuingDrag) {
  if (row < 0 || row >= anchorCount()) return;
  AnchorItem after = m_anchors[std::size_t(row)];
  after.uv = QPointF(std::clamp(uv.x(), 0.0, 1.0), std::clamp(uv.y(), 0.0, 1.0));
  if (after == m_anchors[std::size_t(row)] && !continuingDrag) return;
  m_undo.push(new ChangeAnchorCommand(this, row, m_anchors[std::size_t(row)], after,
                                      ChangeAnchorCommand::Kind::Uv, continuingDrag));
}

void TextureMapModel::setAnchorTexture(int row, int texture) {
  if (row < 0 || row >= anchorCount() || texture < 0 || texture >= kTextureSlots) return;
  AnchorItem after = m_anchors[std::size_t(row)];
  if (after.texture == texture) return;
  after.texture = texture;
  m_undo.push(new ChangeAnchorCommand(this, row, m_anchors[std::size_t(row)], after,
                                      ChangeAnchorCommand::Kind::Texture, false));
}

void TextureMapModel::setAnchorSurfel(int row, int surfel, bool continuingDrag) {
  if (row < 0 || row >= anchorCount() || surfel < 0 || surfel >= surfelCount()) return;
  AnchorItem after = m_anchors[std::size_t(row)];
  if (after.surfel == surfel) return;
  after.surfel = surfel;
  m_undo.push(new ChangeAnchorCommand(this, row, m_anchors[std::size_t(row)], after,
                                      ChangeAnchorCommand::Kind::Surfel, continuingDrag));
}

void TextureMapModel::replaceAnchors(std::vector<AnchorItem> anchors, const QString& text) {
  m_undo.push(new ReplaceAnchorsCommand(this, m_anchors, std::move(anchors), text));
}

void TextureMapModel::setCurrentAnchor(int row) {
  if (row < -1 || row >= anchorCount()) row = -1;
  if (row == m_currentAnchor) return;
  m_currentAnchor = row;
  if (row >= 0) setCurrentTexture(m_anchors[std::size_t(row)].texture);
  emit currentAnchorChanged(row);
}

void TextureMapModel::setCurrentTexture(int id) {
  if (id < 0 || id >= kTextureSlots || id == m_currentTexture) return;
  m_currentTexture = id;
  emit currentTextureChanged(id);
}

void TextureMapModel::insertAnchorRaw(int row, const AnchorItem& item) {
  row = std::clamp(row, 0, anchorCount());
  m_anchors.insert(m_anchors.begin() + row, item);
  emit anchorInserted(row);
}

void TextureMapModel::removeAnchorRaw(int row) {
  if (row < 0 || row >= anchorCount()) return;
  m_anchors.erase(m_anchors.begin() + row);
  if (m_currentAnchor >= anchorCount()) m_currentAnchor = anchorCount() - 1;
  emit anchorRemoved(row);
  emit currentAnchorChanged(m_currentAnchor);
}

void TextureMapModel::setAnchorRaw(int row, const AnchorItem& item) {
  if (row < 0 || row >= anchorCount()) return;
  m_anchors[std::size_t(row)] = item;
  emit anchorChanged(row);
}

void TextureMapModel::setAnchorsRaw(std::vector<AnchorItem> anchors) {
  m_anchors = std::move(anchors);
  if (m_currentAnchor >= anchorCount()) m_currentAnchor = -1;
  emit anchorsReset();
  emit currentAnchorChanged(m_currentAnchor);
}

tx::AnchorSet TextureMapModel::project() const {
  tx::AnchorSet set = anchorSet();
  for (int id = 0; id < kTextureSlots; ++id)
    if (!m_texturePaths[std::size_t(id)].isEmpty()) set.textures[id] = m_texturePaths[std::size_t(id)].toStdString();
  set.options = tx::ProjectOptions{m_options, m_textureOptions};
  return set;
}

QString TextureMapModel::projectPathFor(const QString& sflPath) {
  const QFileInfo info(sflPath);
  return info.dir().filePath(info.completeBaseName() + QStringLiteral(".anchors.json"));
}

tx::AnchorSet TextureMapModel::anchorSet() const {
  tx::AnchorSet set;
  for (const AnchorItem& item : m_anchors) {
    tx::Anchor anchor;
    anchor.surfel = std::size_t(item.surfel);
    anchor.texture = item.texture;
    anchor.uv = {item.uv.x(), item.uv.y()};
    set.anchors.push_back(anchor);
  }
  return set;
}

bool TextureMapModel::saveAnchors(const QString& path, QString* error) {
  try {
    tx::write_anchors(project(), path.toStdString());
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool TextureMapModel::startLoadAnchors(const QString& path) {
  m_jobError.clear();
  if (!m_scene) {
    m_jobError = tr("no model");
    return false;
  }
  auto positions = std::make_shared<const std::vector<levelset::Vec3>>(m_cloud.positions);
  const bool started = startJob(Job::LoadProject, [path, positions](WorkerResult& result, ProgressInterrupter* progress) {
    progress->start("load project");
    result.projectPath = path;
    const tx::AnchorSet set = tx::read_anchors(path.toStdString());
    std::vector<tx::ResolvedAnchor> resolved;
    try {
      resolved = tx::resolve_anchors(set, *positions);
    } catch (const levelset::Error& e) { // names the anchor; the file is ours to say
      result.error = QStringLiteral("%1: %2").arg(path, QString::fromUtf8(e.what()));
      return;
    }
    for (const tx::ResolvedAnchor& a : resolved)
      result.anchors.push_back({int(a.surfel), a.texture, QPointF(a.uv.x, a.uv.y)});
    // Every image before anything changes: one that fails leaves the whole state as it was.
    for (const auto& [id, image] : set.textures) {
      const QString imagePath = QString::fromStdString(image);
      QString imageError;
      QImage preview = loadTexturePreview(imagePath, kTexturePreviewSide, &imageError);
      if (preview.isNull()) {
        result.error = tr("%1: texture %2: %3").arg(path).arg(id).arg(imageError);
        return;
      }
      result.textures.push_back({id, QFileInfo(imagePath).absoluteFilePath(), std::move(preview)});
      if (progress->was_interrupted(100.0 * double(result.textures.size()) / double(set.textures.size())))
        throw levelset::Cancelled();
    }
    result.options = set.options;
    result.projectLoaded = true;
  });
  if (!started) m_jobError = tr("busy");
  return started;
}

bool TextureMapModel::loadAnchors(const QString& path, QString* error) {
  return finishedWithoutError(startLoadAnchors(path), error);
}

bool TextureMapModel::finishedWithoutError(bool started, QString* error) {
  if (started) waitForWorker();
  const bool ok = started && m_jobError.isEmpty();
  if (!ok && error) *error = m_jobError;
  return ok;
}

void TextureMapModel::finishLoadProject(WorkerResult& result, bool cancelled) {
  if (cancelled || !result.projectLoaded) {
    m_jobError = cancelled ? tr("%1: cancelled").arg(result.projectPath) : result.error;
    emit projectLoadFinished(false, m_jobError);
    return;
  }
  replaceAnchors(std::move(result.anchors), tr("Load anchors from %1").arg(QFileInfo(result.projectPath).fileName()));
  for (LoadedTexture& t : result.textures) {
    m_texturePaths[std::size_t(t.id)] = t.path;
    m_textureImages[std::size_t(t.id)] = std::move(t.image);
    emit textureChanged(t.id);
  }
  if (result.options) {
    m_options = result.options->pipeline;
    m_textureOptions = result.options->texture;
    if (m_param) m_param->layout = m_options.sphere.layout;
    emit optionsChanged();
  }
  emit progressChanged(100, tr("done"));
  emit projectLoadFinished(true, tr("loaded %n anchor(s) from %1", nullptr, anchorCount()).arg(result.projectPath));
}

// --- textures ----------------------------------------------------------------------

bool TextureMapModel::loadTexture(int id, const QString& path, QString* error) {
  if (id < 0 || id >= kTextureSlots) {
    if (error) *error = tr("texture ID %1 outside 0..7").arg(id);
    return false;
  }
  // Through the library's loader, as `surfeltex map` reads it; a failure keeps the slot.
  const QImage image = loadTexturePreview(path, kTexturePreviewSide, error);
  if (image.isNull()) return false;
  m_texturePaths[std::size_t(id)] = QFileInfo(path).absoluteFilePath();
  m_textureImages[std::size_t(id)] = image;
  emit textureChanged(id);
  return true;
}

bool TextureMapModel::startLoadTexture(int id, const QString& path) {
  if (id < 0 || id >= kTextureSlots) return false;
  const bool started = startJob(Job::LoadTexture, [id, path](WorkerResult& result, ProgressInterrupter* progress) {
    progress->start("load texture");
    result.textureId = id;
    result.texturePath = QFileInfo(path).absoluteFilePath();
    result.textureImage = loadTexturePreview(path, kTexturePreviewSide, &result.error);
  });
  if (started) emit textureLoadStarted(id);
  return started;
}

void TextureMapModel::finishLoadTexture(WorkerResult& result, bool cancelled) {
  const int id = result.textureId;
  if (cancelled || result.textureImage.isNull()) {
    emit textureLoadFinished(id, false, cancelled ? tr("cancelled") : result.error);
    return;
  }
  m_texturePaths[std::size_t(id)] = result.texturePath;
  m_textureImages[std::size_t(id)] = std::move(result.textureImage);
  emit textureChanged(id);
  emit textureLoadFinished(id, true, tr("texture %1: %2").arg(id).arg(QFileInfo(result.texturePath).fileName()));
}

QString TextureMapModel::texturePath(int id) const {
  return id >= 0 && id < kTextureSlots ? m_texturePaths[std::size_t(id)] : QString();
}

QImage TextureMapModel::textureImage(int id) const {
  return id >= 0 && id < kTextureSlots ? m_textureImages[std::size_t(id)] : QImage();
}

// --- parameterization -------------------------------------------------------------

void TextureMapModel::setUvLayout(sm::UvLayout layout) {
  m_options.sphere.layout = layout;
  if (m_param) m_param->layout = layout;
}

bool TextureMapModel::startJob(Job job, std::function<void(WorkerResult&, ProgressInterrupter*)> work) {
  if (m_watcher) return false;
  m_job = job;
  m_interrupter = std::make_shared<ProgressInterrupter>();
  auto interrupter = m_interrupter;
  m_watcher = new QFutureWatcher<std::shared_ptr<WorkerResult>>(this);
  connect(m_watcher, &QFutureWatcherBase::finished, this, &TextureMapModel::onWorkerFinished);
  m_watcher->setFuture(QtConcurrent::run([work = std::move(work), interrupter] {
    auto result = std::make_shared<WorkerResult>();
    try {
      work(*result, interrupter.get());
    } catch (const levelset::Cancelled&) {
      result->cancelled = true;
    } catch (const std::exception& e) {
      result->error = QString::fromUtf8(e.what());
    }
    return result;
  }));
  m_progressTimer.start();
  emit progressChanged(0, tr("starting"));
  return true;
}

bool TextureMapModel::startParameterization() {
  if (!m_scene) return false;
  std::shared_ptr<const sfl::Scene> scene = m_scene;
  auto cloud = std::make_shared<const su::SurfelCloud>(m_cloud);
  const sm::PipelineOptions options = m_options;
  const bool started = startJob(Job::Parameterize, [scene, cloud, options](WorkerResult& result,
                                                                           ProgressInterrupter* progress) {
    // The stored parameterization if the model has one, else the pipeline of `surfeltex parameterize`.
    result.reused = su::has_directions(*scene);
    result.param = result.reused ? sm::parameterization_from_directions(su::stored_directions(*scene),
                                                                        cloud->positions, options.sphere, cloud->radii)
                                 : sm::parameterize_model(*cloud, options, progress).param;
    result.param->layout = options.sphere.layout;
  });
  if (started) emit parameterizationStarted();
  return started;
}

void TextureMapModel::cancel() {
  if (m_interrupter) m_interrupter->cancel();
}

void TextureMapModel::waitForWorker() {
  if (!m_watcher) return;
  m_watcher->waitForFinished();
  onWorkerFinished();
}

void TextureMapModel::pollProgress() {
  if (m_interrupter)
    emit progressChanged(m_interrupter->percent(), QString::fromStdString(m_interrupter->stage()));
}

void TextureMapModel::onWorkerFinished() {
  if (!m_watcher) return;
  m_progressTimer.stop();
  std::shared_ptr<WorkerResult> result = m_watcher->result();
  m_watcher->disconnect(this);
  m_watcher->deleteLater();
  m_watcher = nullptr;
  const bool cancelled = result->cancelled || (m_interrupter && m_interrupter->cancelled());
  m_interrupter.reset();
  switch (m_job) {
  case Job::Parameterize: return finishParameterization(*result, cancelled);
  case Job::Apply: return finishApply(*result, cancelled);
  case Job::LoadTexture: return finishLoadTexture(*result, cancelled);
  case Job::LoadProject: return finishLoadProject(*result, cancelled);
  }
}

void TextureMapModel::finishParameterization(WorkerResult& result, bool cancelled) {
  if (cancelled) {
    emit parameterizationFinished(false, tr("cancelled"));
    return;
  }
  if (!result.param) {
    emit parameterizationFinished(false, result.error);
    return;
  }
  m_param = std::move(result.param);
  m_reused = result.reused;
  if (!m_reused) su::store_directions(*m_scene, m_param->directions);
  emit progressChanged(100, tr("done"));
  emit parameterizationFinished(true, m_reused ? tr("reused the stored parameterization")
                                               : tr("parameterized %1 surfels").arg(surfelCount()));
  emit anchorsReset(); // triangulations changed
}

std::vector<std::array<int, 3>> TextureMapModel::triangulation(int id) const {
  std::vector<std::array<int, 3>> result;
  if (!m_param) return result;
  std::vector<int> rows;
  std::vector<levelset::Vec3> directions;
  std::vector<levelset::Vec2> uvs;
  for (int row = 0; row < anchorCount(); ++row) {
    const AnchorItem& a = m_anchors[std::size_t(row)];
    if (a.texture != id || a.surfel < 0 || std::size_t(a.surfel) >= m_param->size()) continue;
    rows.push_back(row);
    directions.push_back(m_param->directions[std::size_t(a.surfel)]);
    uvs.emplace_back(a.uv.x(), a.uv.y());
  }
  if (rows.size() < 3) return result;
  try {
    const tx::AnchorTriangulation triangulation(directions, uvs);
    for (const auto& t : triangulation.triangles())
      result.push_back({rows[t[0]], rows[t[1]], rows[t[2]]});
  } catch (const std::exception&) {
    // degenerate anchor set: nothing to draw (apply() reports the reason)
  }
  return result;
}

// --- mapping -----------------------------------------------------------------------

bool TextureMapModel::startApply() {
  m_jobError.clear();
  if (!m_scene || !m_param) {
    m_jobError = tr("parameterize the model first");
    return false;
  }
  // The worker maps copies: edits in the GUI meanwhile do not reach it.
  auto scene = std::make_shared<const sfl::Scene>(*m_scene);
  auto cloud = std::make_shared<const su::SurfelCloud>(m_cloud);
  auto param = std::make_shared<const sm::Parameterization>(*m_param);
  const tx::AnchorSet anchors = anchorSet();
  const tx::TextureOptions options = m_textureOptions;
  std::vector<std::pair<int, std::string>> images;
  for (int id = 0; id < kTextureSlots; ++id)
    if (!m_texturePaths[std::size_t(id)].isEmpty())
      images.emplace_back(id, m_texturePaths[std::size_t(id)].toStdString());
  const bool started = startJob(Job::Apply, [scene, cloud, param, anchors, options, images](
                                                WorkerResult& result, ProgressInterrupter* progress) {
    tx::TextureSet textures(options);
    {
      const levelset::StageScope stage(progress, "load textures");
      for (const auto& [id, image] : images) textures.load(id, image);
    }
    const tx::MapResult mapped = tx::map_textures(*cloud, *param, anchors, textures, {}, progress);
    result.mapped = *scene;
    tx::store_result(*result.mapped, mapped);
  });
  if (!started) {
    m_jobError = tr("busy");
    return false;
  }
  emit applyStarted();
  return true;
}

bool TextureMapModel::apply(QString* error) { return finishedWithoutError(startApply(), error); }

void TextureMapModel::finishApply(WorkerResult& result, bool cancelled) {
  if (cancelled || !result.mapped) {
    m_jobError = cancelled ? tr("cancelled") : result.error;
    emit applyFinished(false, m_jobError);
    return;
  }
  *m_scene = std::move(*result.mapped);
  m_applied = true;
  emit progressChanged(100, tr("done"));
  emit applyFinished(true, tr("textures applied"));
  emit applied();
}

std::vector<Rgb> TextureMapModel::colors() const {
  std::vector<Rgb> result;
  if (!m_scene) return result;
  for (const sfl::SurfelSet& set : m_scene->sets) {
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    const auto c = res.diffuse_colors();
    for (std::size_t i = 0; i < res.size(); ++i)
      result.push_back(c.empty() ? Rgb{200, 200, 200} : Rgb{c[i].r, c[i].g, c[i].b});
  }
  return result;
}

std::vector<QVector2D> TextureMapModel::textureCoordinates() const {
  std::vector<QVector2D> result;
  if (!m_scene) return result;
  for (const sfl::SurfelSet& set : m_scene->sets) {
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& res = set.default_resolution();
    const auto uv = res.texture_uvs();
    if (uv.empty()) return {};
    for (std::size_t i = 0; i < res.size(); ++i) result.emplace_back(uv[i].x, uv[i].y);
  }
  return result;
}

bool TextureMapModel::saveSfl(const QString& path, QString* error) {
  if (!m_scene) {
    if (error) *error = tr("no model");
    return false;
  }
  try {
    sfl::write_file(path.toStdString(), *m_scene);
    tx::write_anchors(project(), projectPathFor(path).toStdString());
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

} // namespace surfeltex::texturemap
