#include "thermomap/gui/log_dock.h"

#include <QDateTime>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QPointer>
#include <QTextCursor>

namespace thermomap::gui {

namespace {
QPointer<LogDock>& captureTarget() {
  static QPointer<LogDock> target;
  return target;
}
QtMessageHandler g_previous = nullptr;

void routeMessage(QtMsgType type, const QMessageLogContext& ctx, const QString& msg) {
  if (g_previous) g_previous(type, ctx, msg);
  // QPointer reads are racy from other threads only against the dock's destruction, which the GUI does
  // after uninstalling the handler (see ~LogDock).
  if (LogDock* dock = captureTarget().data())
    QMetaObject::invokeMethod(dock, "append", Qt::QueuedConnection, Q_ARG(int, int(type)), Q_ARG(QString, msg));
}
}  // namespace

LogDock::LogDock(QWidget* parent) : QDockWidget(tr("Log"), parent), view_(new QPlainTextEdit(this)) {
  setObjectName("LogDock");
  view_->setReadOnly(true);
  view_->setMaximumBlockCount(5000);  // a long run must not grow the widget without bound
  view_->setObjectName("LogText");
  setWidget(view_);
}

LogDock::~LogDock() {
  if (captureTarget() == this) {
    qInstallMessageHandler(g_previous);
    captureTarget() = nullptr;
  }
}

void LogDock::captureQtMessages() {
  if (!captureTarget()) g_previous = qInstallMessageHandler(routeMessage);
  captureTarget() = this;
}

void LogDock::append(int level, const QString& line) {
  const char* tag = "info";
  switch (level) {
    case QtDebugMsg: tag = "debug"; break;
    case QtWarningMsg: tag = "warning"; break;
    case QtCriticalMsg:
    case QtFatalMsg: tag = "error"; break;
    default: break;
  }
  const QString stamp = QDateTime::currentDateTime().toString("HH:mm:ss.zzz");
  QString html = QStringLiteral("<span style='color:#888'>%1</span> ").arg(stamp);
  const QString esc = line.toHtmlEscaped();
  if (level == QtWarningMsg)
    html += QStringLiteral("<span style='color:#d08000'>[%1] %2</span>").arg(tag, esc);
  else if (level == QtCriticalMsg || level == QtFatalMsg)
    html += QStringLiteral("<span style='color:#e04040'>[%1] %2</span>").arg(tag, esc);
  else
    html += QStringLiteral("[%1] %2").arg(tag, esc);
  view_->appendHtml(html);
  ++lines_;
}

QString LogDock::text() const { return view_->toPlainText(); }
int LogDock::lineCount() const { return lines_; }

}  // namespace thermomap::gui
