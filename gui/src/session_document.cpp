#include "thermomap/gui/session_document.h"

#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <exception>

namespace thermomap::gui {

namespace {
struct OpenResult {
  std::shared_ptr<SessionSource> source;
  QString error;
};
}  // namespace

SessionDocument::SessionDocument(QObject* parent) : QObject(parent) {
  qRegisterMetaType<std::shared_ptr<thermomap::gui::SessionSource>>("std::shared_ptr<thermomap::gui::SessionSource>");
}

SessionDocument::~SessionDocument() = default;

void SessionDocument::open(const QString& path, const QString& frames_dir) {
  const quint64 id = ++generation_;
  ++pending_;
  emit opening(path);
  auto* watcher = new QFutureWatcher<OpenResult>(this);
  connect(watcher, &QFutureWatcher<OpenResult>::finished, this, [this, watcher, id, path] {
    watcher->deleteLater();
    --pending_;
    const OpenResult r = watcher->result();
    if (id != generation_) return;  // superseded by a newer open()
    if (!r.source) {
      emit failed(path, r.error);
      return;
    }
    source_ = r.source;
    emit opened(source_);
  });
  const std::string p = path.toStdString(), f = frames_dir.toStdString();
  watcher->setFuture(QtConcurrent::run([p, f]() -> OpenResult {
    try {
      return {SessionSource::open(p, f), {}};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

void SessionDocument::close() {
  ++generation_;
  if (!source_) return;
  source_.reset();
  emit closed();
}

}  // namespace thermomap::gui
