#include "thermomap/gui/thermal_tool_table.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>

#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

namespace {
QString celsius(double k) { return std::isfinite(k) ? QString::number(k - kZeroCelsiusK, 'f', 2) : QStringLiteral("-"); }
}  // namespace

ThermalToolTable::ThermalToolTable(ThermalView* view, QWidget* parent)
    : QWidget(parent),
      view_(view),
      table_(new QTableWidget(0, ColumnCount, this)),
      delta_a_(new QComboBox(this)),
      delta_b_(new QComboBox(this)),
      delta_(new QLabel(this)),
      delete_(new QPushButton(tr("Delete"), this)),
      on_map_(new QPushButton(tr("Show on map"), this)) {
  setObjectName("ThermalToolTable");
  table_->setObjectName("ThermalToolRows");
  table_->setHorizontalHeaderLabels({tr("Tool"), tr("Min \u00b0C"), tr("Max \u00b0C"), tr("Mean \u00b0C"), tr("Area px"),
                                     tr("\u03b5"), tr("T refl \u00b0C")});
  table_->horizontalHeaderItem(Emissivity)->setToolTip(tr("Emissivity of this tool's surface (empty: the camera's)"));
  table_->horizontalHeaderItem(Reflected)->setToolTip(
      tr("Reflected apparent temperature for this tool (empty: the camera's)"));
  table_->verticalHeader()->hide();
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  delta_a_->setObjectName("ThermalDeltaA");
  delta_b_->setObjectName("ThermalDeltaB");
  delta_->setObjectName("ThermalDeltaT");
  delete_->setObjectName("ThermalToolDelete");
  delete_->setToolTip(tr("Delete the selected tool (or select it and press Delete on the image)"));

  auto* top = new QVBoxLayout(this);
  top->setContentsMargins(0, 0, 0, 0);
  top->addWidget(table_, 1);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(QStringLiteral("\u0394T"), this));
  row->addWidget(delta_a_);
  row->addWidget(new QLabel(QStringLiteral("\u2212"), this));
  row->addWidget(delta_b_);
  row->addWidget(delta_, 1);
  row->addWidget(on_map_);
  row->addWidget(delete_);
  top->addLayout(row);

  connect(view_, &ThermalView::toolsChanged, this, &ThermalToolTable::rebuild);
  connect(view_, &ThermalView::regionsChanged, this, &ThermalToolTable::refreshValues);
  connect(table_, &QTableWidget::itemChanged, this, &ThermalToolTable::onEdited);
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    if (!rows.isEmpty()) view_->selectTool(table_->item(rows.first().row(), Name)->data(Qt::UserRole).toInt());
  });
  connect(view_, &ThermalView::toolSelected, this, [this](int id) {
    const int r = rowOf(id);
    QSignalBlocker b(table_);
    if (r >= 0) table_->selectRow(r);
    else table_->clearSelection();
  });
  connect(delete_, &QPushButton::clicked, this, [this] {
    if (view_->selectedTool()) view_->removeTool(view_->selectedTool());
  });
  on_map_->setObjectName("ThermalToolOnMap");
  on_map_->setToolTip(tr("Show the selected tool as the patch of surface it covers in the 3D view"));
  connect(on_map_, &QPushButton::clicked, this, [this] {
    if (view_->selectedTool()) emit view_->toolOnMapRequested(view_->selectedTool());
  });
  connect(delta_a_, qOverload<int>(&QComboBox::currentIndexChanged), this, &ThermalToolTable::refreshDelta);
  connect(delta_b_, qOverload<int>(&QComboBox::currentIndexChanged), this, &ThermalToolTable::refreshDelta);
  rebuild();
}

int ThermalToolTable::rowOf(int id) const {
  for (int r = 0; r < table_->rowCount(); ++r)
    if (table_->item(r, Name)->data(Qt::UserRole).toInt() == id) return r;
  return -1;
}

void ThermalToolTable::rebuild() {
  {
    QSignalBlocker b(table_);
    const auto& tools = view_->tools();
    table_->setRowCount(int(tools.size()));
    for (int r = 0; r < int(tools.size()); ++r) {
      const ViewTool& t = tools[std::size_t(r)];
      for (int c = 0; c < ColumnCount; ++c) {
        auto* item = new QTableWidgetItem;
        if (c != Emissivity && c != Reflected) item->setFlags(item->flags() & ~Qt::ItemIsEditable);
        table_->setItem(r, c, item);
      }
      table_->item(r, Name)->setText(t.name);
      table_->item(r, Name)->setData(Qt::UserRole, t.id);
      const auto& o = t.tool.object;
      table_->item(r, Emissivity)->setText(o.emissivity ? QString::number(*o.emissivity, 'f', 2) : QString());
      table_->item(r, Reflected)->setText(o.reflected_temp_k ? QString::number(*o.reflected_temp_k - kZeroCelsiusK, 'f', 1)
                                                              : QString());
    }
    const int sel = rowOf(view_->selectedTool());
    if (sel >= 0) table_->selectRow(sel);
  }
  for (QComboBox* box : {delta_a_, delta_b_}) {
    const int keep = box->currentData().toInt();
    QSignalBlocker b(box);
    box->clear();
    for (const ViewTool& t : view_->tools()) box->addItem(t.name, t.id);
    const int i = box->findData(keep);
    if (i >= 0) box->setCurrentIndex(i);
  }
  // A fresh pair: the last two tools.
  const auto& tools = view_->tools();
  if (tools.size() >= 2 && (delta_a_->currentData() == delta_b_->currentData())) {
    QSignalBlocker a(delta_a_), b(delta_b_);
    delta_a_->setCurrentIndex(int(tools.size()) - 1);
    delta_b_->setCurrentIndex(int(tools.size()) - 2);
  }
  refreshValues();
}

void ThermalToolTable::refreshValues() {
  QSignalBlocker b(table_);
  for (const ViewTool& t : view_->tools()) {
    const int r = rowOf(t.id);
    if (r < 0) continue;
    const auto& s = t.reading.stats;
    const bool ok = t.measured && s.pixels > 0;
    table_->item(r, Min)->setText(ok ? celsius(s.min_k) : QStringLiteral("-"));
    table_->item(r, Max)->setText(ok ? celsius(s.max_k) : QStringLiteral("-"));
    table_->item(r, Mean)->setText(ok ? celsius(s.mean_k) : QStringLiteral("-"));
    table_->item(r, Area)->setText(t.measured ? QString::number(s.pixels) : QStringLiteral("-"));
  }
  refreshDelta();
}

void ThermalToolTable::onEdited(QTableWidgetItem* item) {
  const int c = item->column();
  if (c != Emissivity && c != Reflected) return;
  const int id = table_->item(item->row(), Name)->data(Qt::UserRole).toInt();
  const ViewTool* t = view_->tool(id);
  if (!t) return;
  inspect::ToolObject o = t->tool.object;
  const QString text = item->text().trimmed();
  bool ok = true;
  const double v = text.isEmpty() ? 0.0 : text.toDouble(&ok);
  if (ok) {
    if (c == Emissivity) o.emissivity = text.isEmpty() ? std::nullopt : std::optional<double>(v);
    else o.reflected_temp_k = text.isEmpty() ? std::nullopt : std::optional<double>(v + kZeroCelsiusK);
  }
  if (!ok || !view_->setToolObject(id, o)) {
    QSignalBlocker b(table_);  // not a number, or an emissivity outside (0, 1]: back to what the tool has
    const auto& cur = t->tool.object;
    if (c == Emissivity) item->setText(cur.emissivity ? QString::number(*cur.emissivity, 'f', 2) : QString());
    else item->setText(cur.reflected_temp_k ? QString::number(*cur.reflected_temp_k - kZeroCelsiusK, 'f', 1) : QString());
    item->setToolTip(tr("'%1' rejected: emissivity in (0, 1], temperatures in \u00b0C").arg(text));
  }
}

void ThermalToolTable::refreshDelta() {
  const auto d = view_->deltaTK(delta_a_->currentData().toInt(), delta_b_->currentData().toInt());
  delta_->setText(d ? QStringLiteral("= %1 K").arg(*d, 0, 'f', 2) : QStringLiteral("= -"));
}

}  // namespace thermomap::gui
