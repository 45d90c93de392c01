#pragma once
// The log panel. Qt's message handler is routed here, so qInfo()/qWarning() from any thread end up in the
// dock (queued to the GUI thread) as well as on stderr.
#include <QDockWidget>
#include <QString>

class QPlainTextEdit;

namespace thermomap::gui {

class LogDock : public QDockWidget {
  Q_OBJECT
 public:
  explicit LogDock(QWidget* parent = nullptr);
  ~LogDock() override;

  // Routes qDebug/qInfo/qWarning/qCritical into this dock until it is destroyed.
  void captureQtMessages();
  QString text() const;
  int lineCount() const;

 public slots:
  void appendInfo(const QString& line) { append(QtInfoMsg, line); }
  void appendWarning(const QString& line) { append(QtWarningMsg, line); }
  void append(int level, const QString& line);

 private:
  QPlainTextEdit* view_;
  int lines_ = 0;
};

}  // namespace thermomap::gui
