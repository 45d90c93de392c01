#include "thermomap/gui/session_summary_panel.h"

#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QTreeWidget>
#include <QVBoxLayout>

namespace thermomap::gui {

SessionSummaryPanel::SessionSummaryPanel(QWidget* parent)
    : QWidget(parent), status_(new QLabel(this)), table_(new QTreeWidget(this)) {
  setObjectName("SessionSummaryPanel");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  table_->setColumnCount(2);
  table_->setHeaderLabels({tr("Field"), tr("Value")});
  table_->setRootIsDecorated(false);
  table_->setAlternatingRowColors(true);
  table_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  table_->setWordWrap(true);
  layout->addWidget(status_);
  layout->addWidget(table_, 1);
  clear();
}

void SessionSummaryPanel::clear() {
  table_->clear();
  status_->setText(tr("No session open. Use File > Open session, or drop a session folder, .pcap or .bag here."));
}

void SessionSummaryPanel::showOpening(const QString& path) {
  table_->clear();
  status_->setText(tr("Opening %1 ...").arg(QFileInfo(path).fileName()));
}

void SessionSummaryPanel::showError(const QString& path, const QString& message) {
  table_->clear();
  status_->setText(QStringLiteral("<b style='color:#e04040'>%1</b><br>%2")
                       .arg(tr("Cannot open %1").arg(QFileInfo(path).fileName()).toHtmlEscaped(),
                            message.toHtmlEscaped()));
}

void SessionSummaryPanel::showSummary(const SessionSummary& s) { showRows(QString::fromStdString(s.name), s.rows()); }

void SessionSummaryPanel::showRows(const QString& title, const std::vector<std::pair<std::string, std::string>>& rows) {
  table_->clear();
  status_->setText(QStringLiteral("<b>%1</b>").arg(title.toHtmlEscaped()));
  for (const auto& [k, v] : rows) {
    auto* item = new QTreeWidgetItem(table_, {QString::fromStdString(k), QString::fromStdString(v)});
    item->setToolTip(1, QString::fromStdString(v));
    if (k == "Warning") item->setForeground(1, QColor(208, 128, 0));
  }
}

QString SessionSummaryPanel::value(const QString& field) const {
  for (int i = 0; i < table_->topLevelItemCount(); ++i) {
    const QTreeWidgetItem* it = table_->topLevelItem(i);
    if (it->text(0) == field) return it->text(1);
  }
  return {};
}

int SessionSummaryPanel::rowCount() const { return table_->topLevelItemCount(); }

}  // namespace thermomap::gui
