#pragma once
// Sensors, duration, frames, scans and calibration of the open session, shown before anything runs.
#include <QWidget>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/gui/session_source.h"

class QTreeWidget;
class QLabel;

namespace thermomap::gui {

class SessionSummaryPanel : public QWidget {
  Q_OBJECT
 public:
  explicit SessionSummaryPanel(QWidget* parent = nullptr);

  // The displayed value of a field ("Scans", "LiDAR", ...); empty if absent.
  QString value(const QString& field) const;
  int rowCount() const;

 public slots:
  void showSummary(const thermomap::gui::SessionSummary& summary);
  void showRows(const QString& title, const std::vector<std::pair<std::string, std::string>>& rows);
  void showOpening(const QString& path);
  void showError(const QString& path, const QString& message);
  void clear();

 private:
  QLabel* status_;
  QTreeWidget* table_;
};

}  // namespace thermomap::gui
