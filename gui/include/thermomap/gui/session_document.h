#pragma once
// The open session: opening runs on a worker (indexing a pcap reads the whole file), the result arrives
// as a signal on the GUI thread. A newer open() supersedes an older one still running.
#include <QObject>
#include <QString>
#include <memory>

#include "thermomap/gui/session_source.h"

namespace thermomap::gui {

class SessionDocument : public QObject {
  Q_OBJECT
 public:
  explicit SessionDocument(QObject* parent = nullptr);
  ~SessionDocument() override;

  const std::shared_ptr<SessionSource>& source() const { return source_; }
  bool isOpening() const { return pending_ != 0; }

 public slots:
  // frames_dir: a .pcap's folder of 16-bit frames (empty: looked for beside it).
  void open(const QString& path, const QString& frames_dir = QString());
  void close();

 signals:
  void opening(const QString& path);
  void opened(std::shared_ptr<thermomap::gui::SessionSource> source);
  void failed(const QString& path, const QString& message);
  void closed();

 private:
  std::shared_ptr<SessionSource> source_;
  quint64 generation_ = 0;  // id of the newest open request
  int pending_ = 0;
};

}  // namespace thermomap::gui
