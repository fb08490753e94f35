#pragma once
/// @file pluginmanager.h
/// @brief Finds and loads tool plug-ins with QPluginLoader. A file that is no Qt plug-in,
/// a plug-in of another interface or one whose instance cannot be created is recorded
/// with the reason, never fatal.

#include <QObject>
#include <QString>
#include <QStringList>

#include <vector>

namespace surfeltex {

class ToolPlugin;

struct PluginRecord {
  QString filePath;
  QString name;              ///< the plug-in's name() when loaded, else the file name
  bool loaded = false;
  QString error;             ///< why it was not loaded
  ToolPlugin* tool = nullptr; ///< owned by Qt's plug-in loader (root component)
};

class PluginManager {
public:
  /// `<executable dir>/plugins` and, if it exists, `<executable dir>/../lib/surfeltex/plugins`.
  static QStringList defaultPluginDirs();

  /// Loads every shared library in each folder (sorted by name, duplicates by file name
  /// skipped). Folders that do not exist are ignored.
  void loadFrom(const QStringList& dirs);
  /// Loads one file; returns its record.
  const PluginRecord& loadFile(const QString& filePath);

  const std::vector<PluginRecord>& records() const { return m_records; }
  std::vector<ToolPlugin*> tools() const;
  /// "loaded NAME (FILE)" / "failed FILE: WHY" lines, one per record.
  QStringList report() const;

private:
  std::vector<PluginRecord> m_records;
};

} // namespace surfeltex
