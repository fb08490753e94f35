// surfeltex-viewer: interactive viewer for surfel models (SFL, xyzn) with tool plug-ins.
//   surfeltex-viewer [FILE] [--plugin-dir DIR]...
//   surfeltex-viewer FILE --screenshot OUT.png [--size WxH] [--view front|back|left|right|top|bottom]
//   surfeltex-viewer --list-plugins [--plugin-dir DIR]...
//   surfeltex-viewer FILE [--benchmark-frames N] [--benchmark-window [--drag-seconds S]] [--size WxH]
//   surfeltex-viewer --sphere N (--screenshot OUT.png | --benchmark-frames N) ...  (generated model)
//   surfeltex-viewer FILE --screenshot OUT.png --splats blended|exact|fast [--level L]
// Exit codes: 0 success, 1 bad or unreadable input, 2 usage error.
#include "camera.h"
#include "mainwindow.h"
#include "offscreenrenderer.h"
#include "pluginmanager.h"
#include "surfelio.h"
#include "viewerwidget.h"

#include "levelset/base/error.h"
#include "levelset/base/view.h"
#include "levelset/texturemap/textures.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QFile>
#include <QMouseEvent>
#include <QRegularExpression>
#include <QTimer>

#include <algorithm>
#include <array>
#include <cstdio>
#include <exception>
#include <vector>

using namespace surfeltex;

namespace {

int usageError(const QString& message) {
  std::fprintf(stderr, "surfeltex-viewer: error: %s\n", qPrintable(message));
  std::fprintf(stderr, "run 'surfeltex-viewer --help' for usage\n");
  return 2;
}

int inputError(const QString& message) {
  std::fprintf(stderr, "surfeltex-viewer: error: %s\n", qPrintable(message));
  return 1;
}

/// levelset::parse_size within the viewer's 16..8192 pixels a side.
bool parseSize(const QString& text, QSize* size) {
  try {
    const auto [w, h] = levelset::parse_size(text.toStdString());
    *size = QSize(w, h);
  } catch (const levelset::Error&) {
    return false;
  }
  return size->width() >= 16 && size->height() >= 16 && size->width() <= 8192 && size->height() <= 8192;
}

/// The load averages of the machine (1, 5, 15 minutes), "" if unknown.
QString loadAverage() {
  QFile file(QStringLiteral("/proc/loadavg"));
  if (!file.open(QIODevice::ReadOnly)) return {};
  const QList<QByteArray> fields = file.readLine().split(' ');
  return fields.size() >= 3 ? QStringLiteral("%1 %2 %3").arg(QString::fromLatin1(fields[0]),
                                                              QString::fromLatin1(fields[1]),
                                                              QString::fromLatin1(fields[2]))
                            : QString();
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(values.size() / 2), values.end());
  return values[values.size() / 2];
}

/// Drags in a shown main window as a user would: mouse moves every 8 ms (a 125 Hz mouse)
/// with the button held for `dragSeconds`, then the release. Prints the frames per second
/// while dragging (median of the frame intervals after the first half second), the
/// splats those frames drew, the time from the release until the full-quality frame is on
/// screen, the longest the event loop was blocked meanwhile, and the load average.
void benchmarkWindow(const SurfelData& data, const QSize& size, double dragSeconds, const levelset::View& preset) {
  const QString loadBefore = loadAverage();
  MainWindow window;
  window.resize(size);
  window.show();
  window.scene()->setData(data, QString());
  ViewerWidget* view = window.view();
  view->setView(preset);
  QElapsedTimer clock;
  clock.start();
  while (!view->fullFrameShown() && clock.elapsed() < 120000)
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  const double firstFull = double(clock.nsecsElapsed()) * 1e-9;

  std::vector<qint64> frameTimes;
  std::vector<double> frameSplats;
  bool full = false;
  QObject::connect(view, &ViewerWidget::frameShown, view, [&] {
    frameTimes.push_back(clock.nsecsElapsed());
    frameSplats.push_back(double(view->lastSplatCount()));
    full = view->fullFrameShown();
  });
  auto send = [view](QEvent::Type type, double x, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent event(type, QPointF(x, view->height() / 2.0), button, buttons, Qt::NoModifier);
    QCoreApplication::sendEvent(view, &event);
  };
  const double x0 = view->width() * 0.25;
  send(QEvent::MouseButtonPress, x0, Qt::LeftButton, Qt::LeftButton);
  clock.restart();
  frameTimes.clear();
  frameSplats.clear();
  int tick = 0;
  QTimer mover;
  mover.setTimerType(Qt::PreciseTimer);
  QObject::connect(&mover, &QTimer::timeout, view, [&] {
    ++tick;
    send(QEvent::MouseMove, x0 + 2.0 * (tick % 200), Qt::NoButton, Qt::LeftButton);
  });
  mover.start(8);
  while (clock.nsecsElapsed() < qint64(dragSeconds * 1e9))
    QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents, 5);
  mover.stop();
  std::vector<double> intervals, splats;
  for (std::size_t k = 1; k < frameTimes.size(); ++k) {
    if (frameTimes[k - 1] < 500000000) continue; // the budget learns the first frames
    intervals.push_back(double(frameTimes[k] - frameTimes[k - 1]) * 1e-9);
    splats.push_back(frameSplats[k]);
  }
  const qint64 releaseTime = clock.nsecsElapsed();
  const std::size_t dragFrames = frameTimes.size();
  send(QEvent::MouseButtonRelease, x0, Qt::LeftButton, Qt::NoButton);
  // Until the full frame: how long the event loop goes between two turns.
  full = false;
  qint64 lastTurn = clock.nsecsElapsed(), longestStall = 0;
  QTimer probe;
  QObject::connect(&probe, &QTimer::timeout, view, [&] {
    const qint64 now = clock.nsecsElapsed();
    longestStall = std::max(longestStall, now - lastTurn);
    lastTurn = now;
  });
  probe.start(5);
  while (!full && clock.nsecsElapsed() - releaseTime < qint64(60e9))
    QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents, 5);
  probe.stop();
  const double toFull = double((frameTimes.empty() ? clock.nsecsElapsed() : frameTimes.back()) - releaseTime) * 1e-9;
  const double fps = median(intervals) > 0.0 ? 1.0 / median(intervals) : 0.0;
  std::printf("  window %dx%d (view %dx%d): first full frame %.2f s; dragging %.1f s: %zu frames, "
              "%.1f fps (median), %.0f splats (median); full frame %.0f ms after the release, "
              "event loop blocked at most %.0f ms; load average %s -> %s\n",
              size.width(), size.height(), view->width(), view->height(), firstFull, dragSeconds,
              dragFrames, fps, median(splats), toFull * 1e3, double(longestStall) * 1e-6,
              qPrintable(loadBefore), qPrintable(loadAverage()));
  // The same for scripts (scripts/viewer-benchmark.sh).
  std::printf("benchmark-window fps=%.1f splats=%.0f full_ms=%.0f stall_ms=%.0f load_before=%s load_after=%s\n",
              fps, median(splats), toFull * 1e3, double(longestStall) * 1e-6,
              qPrintable(loadBefore.section(QLatin1Char(' '), 0, 0)),
              qPrintable(loadAverage().section(QLatin1Char(' '), 0, 0)));
}

} // namespace

int main(int argc, char** argv) {
  setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  QCoreApplication::setOrganizationName(QStringLiteral("surfeltex"));
  QCoreApplication::setApplicationName(QStringLiteral("surfeltex-viewer"));
  QCoreApplication::setApplicationVersion(QStringLiteral("0.1.0"));

  QCommandLineParser parser;
  parser.setApplicationDescription(
      QStringLiteral("Viewer for surfel models (SFL, xyzn) with tool plug-ins such as texture "
                     "mapping."));
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument(QStringLiteral("FILE"), QStringLiteral("SFL or xyzn file to open"),
                               QStringLiteral("[FILE]"));
  const QCommandLineOption screenshotOption(
      QStringLiteral("screenshot"), QStringLiteral("Render one frame of FILE to OUT (PNG) and exit."),
      QStringLiteral("OUT"));
  const QCommandLineOption sizeOption(QStringLiteral("size"),
                                      QStringLiteral("Image / window size (default 800x600)."),
                                      QStringLiteral("WxH"), QStringLiteral("800x600"));
  const QCommandLineOption viewOption(
      QStringLiteral("view"), QStringLiteral("Initial view: front, back, left, right, top, bottom."),
      QStringLiteral("VIEW"), QStringLiteral("front"));
  const QCommandLineOption pluginDirOption(
      QStringLiteral("plugin-dir"), QStringLiteral("Also load plug-ins from DIR (repeatable)."),
      QStringLiteral("DIR"));
  const QCommandLineOption listOption(QStringLiteral("list-plugins"),
                                      QStringLiteral("Print the plug-ins found and exit."));
  const QCommandLineOption benchOption(
      QStringLiteral("benchmark-frames"),
      QStringLiteral("Render N frames of FILE off screen, print frames per second and exit."),
      QStringLiteral("N"));
  const QCommandLineOption sphereOption(
      QStringLiteral("sphere"),
      QStringLiteral("Instead of FILE, a generated unit sphere of N surfels (benchmarks)."),
      QStringLiteral("N"));
  const QCommandLineOption splatsOption(
      QStringLiteral("splats"),
      QStringLiteral("Splats of --screenshot: blended (default), exact, fast or textured (the "
                     "images of --texture at their resolution)."),
      QStringLiteral("MODE"), QStringLiteral("blended"));
  const QCommandLineOption benchWindowOption(
      QStringLiteral("benchmark-window"),
      QStringLiteral("Drag in a real window of --size for --drag-seconds and print its frames per "
                     "second, the time to the full frame after the release and the load average."));
  const QCommandLineOption dragSecondsOption(
      QStringLiteral("drag-seconds"),
      QStringLiteral("How long --benchmark-window drags (default 4)."), QStringLiteral("S"),
      QStringLiteral("4"));
  const QCommandLineOption levelOption(
      QStringLiteral("level"),
      QStringLiteral("Level of detail of --screenshot: 0 is the coarsest (default: all surfels)."),
      QStringLiteral("L"), QStringLiteral("-1"));
  const QCommandLineOption textureOption(
      QStringLiteral("texture"),
      QStringLiteral("Image of texture ID for the textured splats of --screenshot and "
                     "--benchmark-frames, as ID=IMAGE (repeatable)."),
      QStringLiteral("ID=IMAGE"));
  parser.addOptions({screenshotOption, sizeOption, viewOption, pluginDirOption, listOption,
                     benchOption, sphereOption, splatsOption, levelOption, benchWindowOption,
                     dragSecondsOption, textureOption});
  if (!parser.parse(QCoreApplication::arguments())) return usageError(parser.errorText());
  if (parser.isSet(QStringLiteral("help"))) {
    std::printf("%s", qPrintable(parser.helpText()));
    return 0;
  }
  if (parser.isSet(QStringLiteral("version"))) {
    std::printf("surfeltex-viewer 0.1.0\n");
    return 0;
  }

  const QStringList positional = parser.positionalArguments();
  if (positional.size() > 1) return usageError(QStringLiteral("more than one FILE given"));
  const QString file = positional.value(0);
  int sphere = 0;
  if (parser.isSet(sphereOption)) {
    bool ok = false;
    sphere = parser.value(sphereOption).toInt(&ok);
    if (!ok || sphere < 1 || sphere > 50000000)
      return usageError(QStringLiteral("--sphere wants N in 1..50000000"));
    if (!file.isEmpty()) return usageError(QStringLiteral("--sphere and FILE exclude each other"));
  }
  const QString splats = parser.value(splatsOption);
  if (splats != QLatin1String("blended") && splats != QLatin1String("exact") &&
      splats != QLatin1String("fast") && splats != QLatin1String("textured"))
    return usageError(QStringLiteral("unknown --splats '%1'").arg(splats));
  std::array<QString, 8> textureImages;
  for (const QString& argument : parser.values(textureOption)) {
    try {
      const auto [id, image] = levelset::texturemap::parse_texture_argument(argument.toStdString());
      textureImages[std::size_t(id)] = QString::fromStdString(image);
    } catch (const levelset::Error& e) {
      return usageError(QString::fromUtf8(e.what()));
    }
  }
  bool levelOk = false;
  const int level = parser.value(levelOption).toInt(&levelOk);
  if (!levelOk || level < -1) return usageError(QStringLiteral("--level wants L >= 0"));
  const SplatMode splatMode = splats == QLatin1String("fast")       ? SplatMode::Fast
                              : splats == QLatin1String("exact")    ? SplatMode::Exact
                              : splats == QLatin1String("textured") ? SplatMode::Textured
                                                                    : SplatMode::Blended;
  QSize size;
  if (!parseSize(parser.value(sizeOption), &size))
    return usageError(QStringLiteral("--size wants WxH with 16..8192 pixels each, got '%1'")
                          .arg(parser.value(sizeOption)));
  std::optional<levelset::View> preset;
  try {
    preset = levelset::parse_view(parser.value(viewOption).toStdString());
  } catch (const levelset::Error& e) {
    return usageError(QString::fromUtf8(e.what()));
  }
  QStringList pluginDirs = PluginManager::defaultPluginDirs();
  pluginDirs << parser.values(pluginDirOption);

  if (parser.isSet(listOption)) {
    PluginManager manager;
    manager.loadFrom(pluginDirs);
    std::printf("plug-in folders: %s\n", qPrintable(pluginDirs.join(QStringLiteral(", "))));
    for (const QString& line : manager.report()) std::printf("%s\n", qPrintable(line));
    if (manager.records().empty()) std::printf("no plug-ins found\n");
    return 0;
  }

  const bool screenshot = parser.isSet(screenshotOption);
  const bool bench = parser.isSet(benchOption);
  const bool benchWindow = parser.isSet(benchWindowOption);
  bool dragOk = false;
  const double dragSeconds = parser.value(dragSecondsOption).toDouble(&dragOk);
  if (!dragOk || dragSeconds < 1.0 || dragSeconds > 600.0)
    return usageError(QStringLiteral("--drag-seconds wants S in 1..600"));
  if (screenshot || bench || benchWindow) {
    if (file.isEmpty() && sphere == 0)
      return usageError(
          QStringLiteral("--screenshot / --benchmark-frames / --benchmark-window need FILE or --sphere"));
    int frames = 0;
    if (bench) {
      bool ok = false;
      frames = parser.value(benchOption).toInt(&ok);
      if (!ok || frames < 1) return usageError(QStringLiteral("--benchmark-frames wants N >= 1"));
    }
    SurfelData data;
    try {
      data = sphere > 0 ? makeSphere(sphere) : readSurfelFile(file);
    } catch (const std::exception& e) {
      return inputError(QString::fromUtf8(e.what()));
    }
    data.textureImages = textureImages;
    OffscreenRenderer renderer;
    QString error;
    if (!renderer.initialize(&error)) return inputError(QStringLiteral("OpenGL: ") + error);
    renderer.setScene(data);
    SurfelScene scene;
    scene.setData(data, file);
    Camera camera;
    camera.setViewportSize(size);
    camera.setView(*preset);
    camera.fit(scene.boundsMin(), scene.boundsMax());
    if (bench) {
      std::printf("%d surfels, %dx%d, %d frames, median frames per second (%s):\n",
                  scene.surfelCount(), size.width(), size.height(), frames,
                  qPrintable(renderer.glInfo()));
      const std::pair<const char*, SplatMode> modes[] = {{"blended", SplatMode::Blended},
                                                         {"exact", SplatMode::Exact},
                                                         {"fast", SplatMode::Fast},
                                                         {"textured", SplatMode::Textured}};
      for (const auto& [name, mode] : modes) {
        if (mode == SplatMode::Textured && !renderer.hasTexturing()) continue;
        const auto r = renderer.benchmark(camera, size, frames, mode);
        std::printf("  %-8s %9d splats  %7.2f fps\n", name, r.splats, r.medianFps);
      }
      const std::vector<int>& ends = renderer.levels().ends;
      for (std::size_t l = 0; l + 1 < ends.size(); ++l) {
        const auto r = renderer.benchmark(camera, size, frames, SplatMode::Fast, int(l));
        std::printf("  fast LOD %d %7d splats  %7.2f fps\n", int(l), r.splats, r.medianFps);
      }
      FrameBudget budget(ViewerWidget::kFrameBudget);
      // Dragging: the first frames learn the cost, the median is the steady state.
      const auto drag = renderer.benchmark(camera, size, std::max(frames, 10), SplatMode::Fast, -1,
                                           &budget);
      std::printf("  dragging (budget %.0f ms): %d splats  %7.2f fps\n",
                  1e3 * ViewerWidget::kFrameBudget, drag.splats, drag.medianFps);
    }
    if (benchWindow) {
      std::printf("%d surfels, %s\n", scene.surfelCount(), qPrintable(renderer.glInfo()));
      benchmarkWindow(data, size, dragSeconds, *preset);
    }
    if (screenshot) {
      const QString out = parser.value(screenshotOption);
      const QImage image = renderer.render(camera, size, splatMode, level);
      if (!image.save(out, "PNG")) return inputError(QStringLiteral("%1: cannot write").arg(out));
    }
    return 0;
  }

  MainWindow window;
  window.loadPlugins(pluginDirs);
  window.resize(size);
  window.show();
  if (!file.isEmpty() && !window.openFile(file, true)) return inputError(window.lastError());
  if (sphere > 0) window.scene()->setData(makeSphere(sphere), QString());
  window.view()->setView(*preset);
  return app.exec();
}
