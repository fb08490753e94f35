#include "surfelio.h"

#include "sflbridge.h"

#include <QFile>
#include <QFileInfo>
#include <QSaveFile>
#include <QTextStream>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace surfeltex {

namespace {

[[noreturn]] void fail(const QString& path, const QString& what) {
  throw std::runtime_error((path + ": " + what).toStdString());
}

} // namespace

bool isXyznFile(const QString& path) {
  const QString suffix = QFileInfo(path).suffix().toLower();
  return suffix == QLatin1String("xyzn") || suffix == QLatin1String("txt");
}

SurfelData readXyzn(const QString& path) {
  QFile file(path);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Text)) fail(path, file.errorString());
  SurfelData data;
  data.title = QFileInfo(path).completeBaseName();
  int lineNumber = 0;
  int columns = 0;
  while (!file.atEnd()) {
    const QByteArray raw = file.readLine();
    ++lineNumber;
    const QByteArray line = raw.trimmed();
    if (line.isEmpty() || line.startsWith('#')) continue;
    std::istringstream in(line.toStdString());
    double v[10];
    int count = 0;
    while (count < 10 && (in >> v[count])) ++count;
    std::string rest;
    if (!in.eof() && (in.clear(), in >> rest)) count = -1;
    if (count != 7 && count != 10)
      fail(path, QStringLiteral("line %1: expected 7 or 10 numbers").arg(lineNumber));
    if (columns == 0) columns = count;
    if (count != columns)
      fail(path, QStringLiteral("line %1: expected %2 numbers like the first line")
                     .arg(lineNumber)
                     .arg(columns));
    for (int k = 0; k < count; ++k)
      if (!std::isfinite(v[k])) fail(path, QStringLiteral("line %1: not finite").arg(lineNumber));
    if (!(v[6] > 0)) fail(path, QStringLiteral("line %1: radius must be > 0").arg(lineNumber));
    auto f = [&v](int k) { return static_cast<float>(v[k]); };
    data.positions.emplace_back(f(0), f(1), f(2));
    data.normals.push_back(QVector3D(f(3), f(4), f(5)).normalized());
    data.radii.push_back(f(6));
    Rgb c{200, 200, 200};
    if (count == 10) {
      for (int k = 0; k < 3; ++k) {
        if (v[7 + k] < 0 || v[7 + k] > 255)
          fail(path, QStringLiteral("line %1: colour outside 0..255").arg(lineNumber));
        c[k] = static_cast<std::uint8_t>(std::lround(v[7 + k]));
      }
    }
    data.colors.push_back(c);
  }
  data.hasColors = columns == 10;
  if (data.positions.empty()) fail(path, QStringLiteral("no surfels"));
  return data;
}

void writeXyzn(const QString& path, const SurfelData& data) {
  data.validate();
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly | QIODevice::Text)) fail(path, file.errorString());
  QTextStream out(&file);
  out.setRealNumberNotation(QTextStream::SmartNotation);
  out.setRealNumberPrecision(9);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const QVector3D& p = data.positions[i];
    const QVector3D& n = data.normals[i];
    out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << n.x() << ' ' << n.y() << ' ' << n.z()
        << ' ' << data.radii[i];
    if (data.hasColors)
      out << ' ' << data.colors[i][0] << ' ' << data.colors[i][1] << ' ' << data.colors[i][2];
    out << '\n';
  }
  out.flush();
  if (!file.commit()) fail(path, file.errorString());
}

SurfelData readSurfelFile(const QString& path) {
  if (!QFileInfo::exists(path)) fail(path, QStringLiteral("no such file"));
  if (isXyznFile(path)) return readXyzn(path);
  return readSfl(path);
}

void writeSurfelFile(const QString& path, const SurfelData& data) {
  if (isXyznFile(path)) return writeXyzn(path, data);
  writeSfl(path, data);
}

bool sflSupported() { return sflBridgeAvailable(); }

SurfelData makeSphere(int count) {
  SurfelData data;
  const std::size_t n = std::size_t(std::max(count, 1));
  data.positions.resize(n);
  data.normals.resize(n);
  data.radii.assign(n, float(1.25 * std::sqrt(4.0 * 3.14159265358979 / double(n))));
  data.colors.assign(n, Rgb{200, 200, 200});
  const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * double(i);
    const QVector3D p(float(r * std::cos(a)), float(r * std::sin(a)), float(z));
    data.positions[i] = p;
    data.normals[i] = p.normalized();
  }
  data.title = QStringLiteral("sphere");
  return data;
}

} // namespace surfeltex
