#pragma once
// Most-recently-opened paths kept in QSettings ("recent/files"), newest first, shown as a menu.
#include <QObject>
#include <QStringList>

class QMenu;

namespace thermomap::gui {

class RecentFiles : public QObject {
  Q_OBJECT
 public:
  explicit RecentFiles(QMenu* menu, QObject* parent = nullptr);
  static constexpr int kMax = 10;

  QStringList paths() const;
  void add(const QString& path);
  void clear();

 signals:
  void openRequested(const QString& path);

 private:
  void rebuild();
  QMenu* menu_;
};

}  // namespace thermomap::gui
