#include "pluginmanager.h"

#include "toolplugin.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QJsonObject>
#include <QLibrary>
#include <QPluginLoader>

#include <exception>

namespace surfeltex {

QStringList PluginManager::defaultPluginDirs() {
  const QString appDir = QCoreApplication::applicationDirPath();
  QStringList dirs{appDir + QStringLiteral("/plugins")};
  const QString installed = appDir + QStringLiteral("/../lib/surfeltex/plugins");
  if (QFileInfo(installed).isDir()) dirs << QDir::cleanPath(installed);
  return dirs;
}

void PluginManager::loadFrom(const QStringList& dirs) {
  for (const QString& dirPath : dirs) {
    QDir dir(dirPath);
    if (!dir.exists()) continue;
    const QFileInfoList files = dir.entryInfoList(QDir::Files | QDir::NoDotAndDotDot, QDir::Name);
    for (const QFileInfo& info : files) {
      if (!QLibrary::isLibrary(info.fileName())) continue;
      bool seen = false;
      for (const PluginRecord& record : m_records)
        seen = seen || QFileInfo(record.filePath).fileName() == info.fileName();
      if (!seen) loadFile(info.absoluteFilePath());
    }
  }
}

const PluginRecord& PluginManager::loadFile(const QString& filePath) {
  PluginRecord record;
  record.filePath = filePath;
  record.name = QFileInfo(filePath).fileName();
  QPluginLoader loader(filePath);
  const QJsonObject meta = loader.metaData();
  if (meta.isEmpty()) {
    // Not a Qt plug-in at all (or unreadable): load() gives the precise reason.
    if (!loader.load())
      record.error = loader.errorString();
    else
      record.error = QStringLiteral("not a Qt plug-in (no plug-in metadata)");
  } else if (meta.value(QStringLiteral("IID")).toString() !=
             QLatin1String(SurfeltexToolPlugin_iid)) {
    record.error = QStringLiteral("implements %1, not %2")
                       .arg(meta.value(QStringLiteral("IID")).toString(),
                            QStringLiteral(SurfeltexToolPlugin_iid));
  } else {
    QObject* instance = nullptr;
    try {
      instance = loader.instance();
    } catch (const std::exception& e) {
      record.error = QStringLiteral("plug-in threw: %1").arg(QString::fromUtf8(e.what()));
    }
    if (instance == nullptr && record.error.isEmpty()) record.error = loader.errorString();
    if (instance != nullptr) {
      record.tool = qobject_cast<ToolPlugin*>(instance);
      if (record.tool == nullptr) {
        record.error = QStringLiteral("the plug-in object does not implement %1")
                           .arg(QStringLiteral(SurfeltexToolPlugin_iid));
      } else {
        record.loaded = true;
        record.name = record.tool->name();
      }
    }
  }
  m_records.push_back(record);
  return m_records.back();
}

std::vector<ToolPlugin*> PluginManager::tools() const {
  std::vector<ToolPlugin*> result;
  for (const PluginRecord& record : m_records)
    if (record.loaded) result.push_back(record.tool);
  return result;
}

QStringList PluginManager::report() const {
  QStringList lines;
  for (const PluginRecord& record : m_records) {
    if (record.loaded)
      lines << QStringLiteral("loaded  %1  (%2)").arg(record.name, record.filePath);
    else
      lines << QStringLiteral("failed  %1  (%2): %3")
                   .arg(record.name, record.filePath, record.error);
  }
  return lines;
}

} // namespace surfeltex
