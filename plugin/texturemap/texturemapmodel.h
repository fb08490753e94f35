#pragma once
/// @file texturemapmodel.h
/// @brief The texture-mapping tool's document: the working SFL scene, eight texture
/// slots, the anchors (every edit a QUndoCommand on undoStack(); uv drags merge into one
/// step), the parameterization and the mapping, each one call of the library that
/// `surfeltex` calls, with the same options. Parameterize, Apply and texture loading run in
/// one worker thread, one job at a time, with progress and cancellation; so does loading a
/// project file, images included.
/// The project file is the anchor JSON with the texture paths and the options.
/// Widgets only translate events into calls of this class; tests drive it directly.

#include "surfelscene.h"

#include "levelset/spheremap/parameterization.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/surfels/cloud.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/textures.h"

#include <sfl/scene.h>

#include <QFutureWatcher>
#include <QImage>
#include <QObject>
#include <QPointF>
#include <QString>
#include <QTimer>
#include <QUndoStack>
#include <QVector3D>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace surfeltex::texturemap {

constexpr int kTextureSlots = levelset::texturemap::kMaxTextures;
/// Texture images are shown at most this many pixels on their longer side.
constexpr int kTexturePreviewSide = 1024;

struct AnchorItem {
  int surfel = -1;
  int texture = 0;
  QPointF uv{0.5, 0.5};
  friend bool operator==(const AnchorItem&, const AnchorItem&) = default;
};

class ProgressInterrupter;

class TextureMapModel : public QObject {
  Q_OBJECT
public:
  explicit TextureMapModel(QObject* parent = nullptr);
  ~TextureMapModel() override;

  // --- the model --------------------------------------------------------------------
  /// Takes the surfels to map (a new model: anchors, undo history and parameterization
  /// are reset). Uses data.source when it is an SFL scene, else builds one.
  void setSurfels(const SurfelData& data);
  bool hasModel() const { return m_scene != nullptr; }
  int surfelCount() const { return int(m_cloud.size()); }
  QVector3D surfelPosition(int index) const;
  /// The working scene (the input until apply(), then with the mapping stored).
  std::shared_ptr<const sfl::Scene> scene() const { return m_scene; }

  // --- anchors (undoable) -----------------------------------------------------------
  const std::vector<AnchorItem>& anchors() const { return m_anchors; }
  int anchorCount() const { return int(m_anchors.size()); }
  QUndoStack* undoStack() { return &m_undo; }
  /// Adds an anchor on `surfel` (uv: the parameterization's default uv if there is one,
  /// else the centre); returns its row and makes it current. -1 for a bad surfel index.
  int addAnchor(int surfel, int texture, std::optional<QPointF> uv = std::nullopt);
  void removeAnchor(int row);
  /// Sets an anchor's (u, v). `continuingDrag` merges the step into the previous uv step
  /// of the same anchor (one undo step per drag).
  void setAnchorUv(int row, const QPointF& uv, bool continuingDrag = false);
  void setAnchorTexture(int row, int texture);
  /// Moves an anchor to another surfel; `continuingDrag` as for setAnchorUv.
  void setAnchorSurfel(int row, int surfel, bool continuingDrag = false);
  /// Replaces all anchors (one undo step), e.g. after loading a file.
  void replaceAnchors(std::vector<AnchorItem> anchors, const QString& text);

  int currentAnchor() const { return m_currentAnchor; }
  void setCurrentAnchor(int row);
  int currentTexture() const { return m_currentTexture; }
  void setCurrentTexture(int id);

  /// Raw edits, used by the undo commands (not undoable themselves).
  void insertAnchorRaw(int row, const AnchorItem& item);
  void removeAnchorRaw(int row);
  void setAnchorRaw(int row, const AnchorItem& item);
  void setAnchorsRaw(std::vector<AnchorItem> anchors);

  /// The anchors as the library's AnchorSet (by surfel index).
  levelset::texturemap::AnchorSet anchorSet() const;
  /// The project: the anchors, the texture paths and the options, as the library's AnchorSet.
  levelset::texturemap::AnchorSet project() const;
  /// Writes the project file: the anchor JSON that `surfeltex map --anchors` reads, with the
  /// texture paths (relative to its folder) and the options.
  bool saveAnchors(const QString& path, QString* error);
  /// Reads a project / anchor JSON file in the worker and restores what it holds: the
  /// anchors (resolved against the model; one undo step), the textures it names and its
  /// options. On any error (bad JSON, an anchor on no surfel, an unreadable image) nothing
  /// changes. End: projectLoadFinished(). False while a job runs.
  bool startLoadAnchors(const QString& path);
  /// startLoadAnchors() and waitForWorker(): true once loaded, else the reason in `error`.
  bool loadAnchors(const QString& path, QString* error);
  /// Where saveSfl() puts the project file beside an SFL: OUT.anchors.json for OUT.sfl.
  static QString projectPathFor(const QString& sflPath);

  // --- textures ---------------------------------------------------------------------
  /// Loads an image into slot `id` through the mapping library's loader (OpenImageIO);
  /// false and `error` (what and which file) if it cannot be used, the slot unchanged.
  bool loadTexture(int id, const QString& path, QString* error);
  /// The same in the worker; the end: textureLoadFinished().
  bool startLoadTexture(int id, const QString& path);
  QString texturePath(int id) const;
  QImage textureImage(int id) const;

  // --- parameterization -------------------------------------------------------------
  /// The options of the next parameterization: first evolution, projection, frame, fallbacks,
  /// repair (the options of `surfeltex parameterize`).
  levelset::spheremap::PipelineOptions& pipelineOptions() { return m_options; }
  /// Wrap and filter of the texture lookups of apply().
  levelset::texturemap::TextureOptions& textureOptions() { return m_textureOptions; }
  /// Sets the layout of the default coordinates, also of the parameterization computed already.
  void setUvLayout(levelset::spheremap::UvLayout layout);
  bool hasParameterization() const { return m_param.has_value(); }
  const std::optional<levelset::spheremap::Parameterization>& parameterization() const { return m_param; }
  /// True if the last parameterization was the one stored in the model.
  bool parameterizationReused() const { return m_reused; }
  /// Starts the parameterization in the worker (reusing a stored one if the model has it).
  /// Progress: progressChanged(); end: parameterizationFinished(). False while a job runs.
  bool startParameterization();
  /// Asks the worker's job to stop. The result is discarded even if the worker already
  /// finished: after a cancel the model stays as it was.
  void cancel();
  bool isBusy() const { return m_watcher != nullptr; }
  bool isParameterizing() const { return isBusy() && m_job == Job::Parameterize; }
  /// Blocks until the running job has finished and its end is signalled (tests, closing).
  void waitForWorker();

  /// Spherical Delaunay triangulation of the anchors of texture `id` (anchor rows,
  /// counter-clockwise), from the library; empty without a parameterization or with
  /// fewer than three anchors.
  std::vector<std::array<int, 3>> triangulation(int id) const;

  // --- mapping ----------------------------------------------------------------------
  /// Starts the mapping in the worker: loads the textures (as `surfeltex map` does) and maps
  /// them with the anchors (parameterization needed). End: applyFinished(), and applied()
  /// once the result is stored in the working scene. False while a job runs.
  bool startApply();
  /// Why the last startApply() / startLoadAnchors() did not start or its job failed (empty
  /// after a success).
  const QString& jobError() const { return m_jobError; }
  /// startApply() and waitForWorker(): true once applied, else the reason in `error`.
  bool apply(QString* error);
  bool isApplied() const { return m_applied; }
  /// Colours / uvs of the working scene (after apply(): the mapped ones).
  std::vector<Rgb> colors() const;
  std::vector<QVector2D> textureCoordinates() const;
  /// Writes the working scene as SFL and the project beside it (projectPathFor()).
  bool saveSfl(const QString& path, QString* error);

signals:
  void anchorsReset();
  void anchorInserted(int row);
  void anchorRemoved(int row);
  void anchorChanged(int row);
  void currentAnchorChanged(int row);
  void currentTextureChanged(int id);
  void textureChanged(int id);
  void modelChanged();
  void parameterizationStarted();
  void progressChanged(int percent, const QString& stage);
  void parameterizationFinished(bool ok, const QString& message);
  void applyStarted();
  void applyFinished(bool ok, const QString& message);
  void applied();
  void textureLoadStarted(int id);
  void textureLoadFinished(int id, bool ok, const QString& message);
  /// The end of startLoadAnchors(); `message` names the file (and what is wrong in it).
  void projectLoadFinished(bool ok, const QString& message);
  /// pipelineOptions() / textureOptions() were replaced (a project was loaded).
  void optionsChanged();

private:
  enum class Job { Parameterize, Apply, LoadTexture, LoadProject };
  struct WorkerResult;
  /// Runs `work` in the worker thread as `job`; false if a job runs already.
  bool startJob(Job job, std::function<void(WorkerResult&, ProgressInterrupter*)> work);
  void onWorkerFinished();
  /// Waits for a job that `started`; true if it ended well, else jobError() in `error`.
  bool finishedWithoutError(bool started, QString* error);
  void finishParameterization(WorkerResult& result, bool cancelled);
  void finishApply(WorkerResult& result, bool cancelled);
  void finishLoadTexture(WorkerResult& result, bool cancelled);
  void finishLoadProject(WorkerResult& result, bool cancelled);
  void pollProgress();

  std::shared_ptr<sfl::Scene> m_scene;
  levelset::surfels::SurfelCloud m_cloud; ///< the scene's surfels (surfels::cloud_from_scene)
  std::vector<AnchorItem> m_anchors;
  QUndoStack m_undo;
  int m_currentAnchor = -1;
  int m_currentTexture = 0;
  std::array<QString, kTextureSlots> m_texturePaths;
  std::array<QImage, kTextureSlots> m_textureImages;
  levelset::spheremap::PipelineOptions m_options;
  levelset::texturemap::TextureOptions m_textureOptions;
  std::optional<levelset::spheremap::Parameterization> m_param;
  bool m_reused = false;
  bool m_applied = false;
  std::shared_ptr<ProgressInterrupter> m_interrupter;
  QFutureWatcher<std::shared_ptr<WorkerResult>>* m_watcher = nullptr;
  Job m_job = Job::Parameterize;
  QString m_jobError;
  QTimer m_progressTimer;
};

} // namespace surfeltex::texturemap
