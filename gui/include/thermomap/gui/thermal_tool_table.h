#pragma once
// The thermal view's measurement tools as a table (name, min / max / mean in deg C, area in pixels, and the
// editable emissivity and reflected temperature of each), a Delete button, and ΔT between two chosen tools.
// Rows follow the view: a new frame updates the numbers, a selected row selects the tool on the image.
#include <QWidget>

class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;
class QTableWidgetItem;

namespace thermomap::gui {

class ThermalView;

class ThermalToolTable : public QWidget {
  Q_OBJECT
 public:
  enum Column { Name, Min, Max, Mean, Area, Emissivity, Reflected, ColumnCount };
  explicit ThermalToolTable(ThermalView* view, QWidget* parent = nullptr);
  QTableWidget* table() const { return table_; }
  QComboBox* deltaA() const { return delta_a_; }
  QComboBox* deltaB() const { return delta_b_; }
  QLabel* deltaLabel() const { return delta_; }
  QPushButton* deleteButton() const { return delete_; }
  QPushButton* showOnMapButton() const { return on_map_; }
  int rowOf(int tool_id) const;

 private:
  void rebuild();        // tools added / removed
  void refreshValues();  // readings changed
  void onEdited(QTableWidgetItem* item);
  void refreshDelta();

  ThermalView* view_;
  QTableWidget* table_;
  QComboBox* delta_a_;
  QComboBox* delta_b_;
  QLabel* delta_;
  QPushButton* delete_;
  QPushButton* on_map_;
};

}  // namespace thermomap::gui
