#pragma once
// Answering modal dialogs (QFileDialog, QMessageBox) in the GUI tests.
#include <QApplication>
#include <QTimer>
#include <QWidget>

#include <functional>

/// Runs `answer` on the next modal dialog that opens.
inline void whenModal(std::function<void(QWidget*)> answer) {
  auto* timer = new QTimer;
  timer->setInterval(10);
  QObject::connect(timer, &QTimer::timeout, [timer, answer] {
    if (QWidget* modal = QApplication::activeModalWidget()) {
      timer->stop();
      timer->deleteLater();
      answer(modal);
    }
  });
  timer->start();
}
