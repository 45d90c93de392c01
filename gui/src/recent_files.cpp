#include "thermomap/gui/recent_files.h"

#include <QAction>
#include <QDir>
#include <QFileInfo>
#include <QMenu>
#include <QSettings>

namespace thermomap::gui {

namespace {
const char* kKey = "recent/files";
}

RecentFiles::RecentFiles(QMenu* menu, QObject* parent) : QObject(parent), menu_(menu) { rebuild(); }

QStringList RecentFiles::paths() const { return QSettings().value(kKey).toStringList(); }

void RecentFiles::add(const QString& path) {
  const QString abs = QFileInfo(path).absoluteFilePath();
  QStringList list = paths();
  list.removeAll(abs);
  list.prepend(abs);
  while (list.size() > kMax) list.removeLast();
  QSettings().setValue(kKey, list);
  rebuild();
}

void RecentFiles::clear() {
  QSettings().remove(kKey);
  rebuild();
}

void RecentFiles::rebuild() {
  menu_->clear();
  const QStringList list = paths();
  int n = 0;
  for (const QString& p : list) {
    ++n;
    const QString label = QStringLiteral("&%1 %2").arg(n % 10).arg(QDir::toNativeSeparators(p));
    QAction* a = menu_->addAction(label);
    a->setData(p);
    a->setEnabled(QFileInfo::exists(p));
    connect(a, &QAction::triggered, this, [this, p] { emit openRequested(p); });
  }
  if (list.isEmpty()) menu_->addAction(tr("(none)"))->setEnabled(false);
  menu_->addSeparator();
  QAction* clearAction = menu_->addAction(tr("Clear recent files"));
  clearAction->setEnabled(!list.isEmpty());
  connect(clearAction, &QAction::triggered, this, &RecentFiles::clear);
}

}  // namespace thermomap::gui
