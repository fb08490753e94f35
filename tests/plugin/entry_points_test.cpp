// One SFL -> surfels path for every entry point: a model stored scaled and rotated in its set's
// transform reads as the same surfels through the viewer and the library's model loader
// (parameterize, map, quality, render), as the model stored in world coordinates does (up to
// the stored floats), so each builds the same signed distance function; `surfeltex evolve`
// sees the same splat sizes; and parameterize, map and the plug-in compute one map.
#include "surfelio.h"
#include "texturemapmodel.h"

#include "levelset/numerics/surfel_sdf.h"
#include "levelset/surfels/model.h"
#include "levelset/surfels/sfl_bridge.h"
#include "support/test_models.h"

#include <sfl/io.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include <fstream>
#include <random>

using namespace surfeltex;
namespace su = levelset::surfels;
using levelset::Vec3;

namespace {

/// Largest distance between corresponding points.
double largest_gap(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double gap = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) gap = std::max(gap, glm::length(a[i] - b[i]));
  return gap;
}

nlohmann::json read_json(const QString& path) {
  std::ifstream in(path.toStdString());
  return nlohmann::json::parse(in);
}

} // namespace

class EntryPointsTest : public QObject {
  Q_OBJECT
private slots:
  void initTestCase();
  void everyReaderGivesTheSameSurfelsAndSdf();
  void evolveSeesTheSameSurfels();
  void parameterizeAndMapGiveTheSameMap();

private:
  /// Runs the CLI; true on exit code 0.
  bool cli(const QStringList& arguments);
  QString path(const QString& name) const { return m_dir.filePath(name); }

  QTemporaryDir m_dir;
  su::SurfelCloud m_world; ///< the model in world coordinates, as the scaled file's transform puts it
};

bool EntryPointsTest::cli(const QStringList& arguments) {
  QProcess process;
  process.start(QStringLiteral(SURFELTEX_CLI_EXE), arguments);
  if (!process.waitForFinished(300000)) return false;
  if (process.exitCode() != 0) qWarning("%s", process.readAllStandardError().constData());
  return process.exitStatus() == QProcess::NormalExit && process.exitCode() == 0;
}

void EntryPointsTest::initTestCase() {
  // A shape that is not star-shaped, so the parameterization runs the first evolution.
  const su::SurfelCloud object = mapping_test::horseshoe(1.2, 40, 32).surfels;
  // Scale 2, a rotation of 30 degrees about (1, 1, 0), a shift: what the set's transform stores.
  const glm::dmat4 m = glm::translate(glm::dmat4(1.0), Vec3(1, -2, 3)) *
                       glm::rotate(glm::dmat4(1.0), glm::radians(30.0), glm::normalize(Vec3(1, 1, 0))) *
                       glm::scale(glm::dmat4(1.0), Vec3(2.0));
  sfl::Scene scaled = su::scene_from_cloud(object, "horseshoe");
  sfl::Mat4f& t = scaled.sets[0].transform.emplace();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t[std::size_t(r * 4 + c)] = float(m[c][r]);
  sfl::write_file(path(QStringLiteral("scaled.sfl")).toStdString(), scaled);
  // The same surfels stored in world coordinates, read back from the scaled file's scene.
  m_world = su::cloud_from_scene(scaled);
  sfl::write_file(path(QStringLiteral("world.sfl")).toStdString(), su::scene_from_cloud(m_world, "horseshoe"));
  // The transform moved, turned and scaled the model, splats included.
  QVERIFY(glm::length(m_world.positions[0] - object.positions[0]) > 1.0);
  QVERIFY(std::abs(m_world.radii[7] - 2.0 * object.radii[7]) < 1e-6);
}

void EntryPointsTest::everyReaderGivesTheSameSurfelsAndSdf() {
  const su::SurfelCloud viewer = readSurfelFile(path(QStringLiteral("scaled.sfl"))).cloud;
  const su::SurfelCloud tools = su::load_model(path(QStringLiteral("scaled.sfl")).toStdString()).cloud;
  const su::SurfelCloud world = su::load_model(path(QStringLiteral("world.sfl")).toStdString()).cloud;
  QCOMPARE(viewer.size(), m_world.size());
  QCOMPARE(tools.size(), m_world.size());
  QCOMPARE(largest_gap(viewer.positions, tools.positions), 0.0); // one bridge: the same numbers
  QCOMPARE(largest_gap(viewer.normals, tools.normals), 0.0);
  QVERIFY(viewer.radii == tools.radii);
  QVERIFY(largest_gap(viewer.positions, world.positions) < 1e-5); // the world file stores floats
  QVERIFY(largest_gap(viewer.normals, world.normals) < 1e-5);
  for (std::size_t i = 0; i < world.size(); ++i) QVERIFY(std::abs(viewer.radii[i] - world.radii[i]) < 1e-6);

  // The signed distance functions built from them agree.
  const levelset::numerics::SurfelSdf a(viewer.positions, viewer.normals, viewer.radii);
  const levelset::numerics::SurfelSdf b(world.positions, world.normals, world.radii);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  double worst = 0.0;
  for (std::size_t i = 0; i < world.size(); i += 13) {
    const Vec3 p = world.positions[i] + Vec3(jitter(rng), jitter(rng), jitter(rng));
    worst = std::max(worst, std::abs(a.signed_distance(p) - b.signed_distance(p)));
  }
  QVERIFY2(worst < 1e-4, qPrintable(QString::number(worst)));
}

void EntryPointsTest::evolveSeesTheSameSurfels() {
  for (const QString& name : {QStringLiteral("scaled"), QStringLiteral("world")})
    QVERIFY(cli({QStringLiteral("evolve"), path(name + ".sfl"), QStringLiteral("-o"), path(name + ".evolved.sfl"),
                 QStringLiteral("--steps"), QStringLiteral("2"), QStringLiteral("--stats"), path(name + ".evolve.json"),
                 QStringLiteral("--quiet")}));
  const nlohmann::json scaled = read_json(path(QStringLiteral("scaled.evolve.json")));
  const nlohmann::json world = read_json(path(QStringLiteral("world.evolve.json")));
  // The grid spacing comes from the splat radii: the same grid means the same radii.
  QCOMPARE(scaled["grid"]["dims"], world["grid"]["dims"]);
  QVERIFY(std::abs(scaled["grid"]["spacing"].get<double>() - world["grid"]["spacing"].get<double>()) < 1e-9);
  QCOMPARE(scaled["grid"]["spacing_source"], world["grid"]["spacing_source"]);
  const su::SurfelCloud a = su::load_model(path(QStringLiteral("scaled.evolved.sfl")).toStdString()).cloud;
  const su::SurfelCloud b = su::load_model(path(QStringLiteral("world.evolved.sfl")).toStdString()).cloud;
  const double h = world["grid"]["spacing"].get<double>();
  QVERIFY2(largest_gap(a.positions, b.positions) < 1e-3 * h, qPrintable(QString::number(largest_gap(a.positions, b.positions) / h)));
}

// The map of the scaled file is one map whichever entry computes it: `surfeltex parameterize`,
// `surfeltex map` (which parameterizes a model that has no stored map) and the viewer's
// plug-in give the same directions, and map and plug-in the same file.
void EntryPointsTest::parameterizeAndMapGiveTheSameMap() {
  const QString scaled = path(QStringLiteral("scaled.sfl"));
  const QString texture = QStringLiteral(SURFELTEX_DATA_DIR) + QStringLiteral("/textures/earth.jpg");
  QVERIFY(cli({QStringLiteral("parameterize"), scaled, QStringLiteral("-o"), path(QStringLiteral("cli.param.sfl")),
               QStringLiteral("--max-steps"), QStringLiteral("30"), QStringLiteral("--stats"),
               path(QStringLiteral("cli.param.json")), QStringLiteral("--quiet")}));
  QVERIFY(cli({QStringLiteral("map"), scaled, QStringLiteral("--texture"), QStringLiteral("0=") + texture,
               QStringLiteral("--max-steps"), QStringLiteral("30"), QStringLiteral("-o"), path(QStringLiteral("cli.map.sfl")),
               QStringLiteral("--quiet")}));
  const nlohmann::json stats = read_json(path(QStringLiteral("cli.param.json")))["inputs"][0]["parameterization"];
  QCOMPARE(stats["first_evolution"], std::string("star")); // not star-shaped: the flow ran
  QVERIFY(stats["steps"].get<int>() > 0);

  texturemap::TextureMapModel plugin;
  plugin.pipelineOptions().max_steps = 30;
  plugin.setSurfels(readSurfelFile(scaled));
  QString error;
  QVERIFY2(plugin.loadTexture(0, texture, &error), qPrintable(error));
  QVERIFY(plugin.startParameterization());
  plugin.waitForWorker();
  QVERIFY(plugin.hasParameterization());
  QVERIFY(!plugin.parameterizationReused());
  QVERIFY2(plugin.apply(&error), qPrintable(error));
  const QString pluginOut = path(QStringLiteral("plugin.map.sfl"));
  QVERIFY2(plugin.saveSfl(pluginOut, &error), qPrintable(error));

  const std::vector<Vec3> parameterized = su::stored_directions(sfl::read_file(path(QStringLiteral("cli.param.sfl")).toStdString()));
  const std::vector<Vec3> mapped = su::stored_directions(sfl::read_file(path(QStringLiteral("cli.map.sfl")).toStdString()));
  QVERIFY(parameterized == mapped);
  QVERIFY(plugin.parameterization()->directions == parameterized);
  QFile a(path(QStringLiteral("cli.map.sfl"))), b(pluginOut);
  QVERIFY(a.open(QIODevice::ReadOnly) && b.open(QIODevice::ReadOnly));
  QVERIFY2(a.readAll() == b.readAll(), "surfeltex map and the plug-in wrote different files");
}

QTEST_MAIN(EntryPointsTest)
#include "entry_points_test.moc"
