#pragma once
// The calibration report (HTML, and PDF through Qt's own printing: QTextDocument + QPdfWriter), built from a
// copy of the wizard's state on a worker.
#include <QString>

#include "thermomap/gui/calib_wizard.h"

class QTextDocument;

namespace thermomap::gui {

// The report as HTML. embed_images: images as data: URIs (the .html file); otherwise as resource names
// registered on `doc` (for printing).
QString calibReportHtml(const CalibState& st, bool embed_images, QTextDocument* doc = nullptr);
// Writes html_path and pdf_path (either may be empty). Throws std::runtime_error naming the file on failure.
void writeCalibReport(const CalibState& st, const QString& html_path, const QString& pdf_path);

}  // namespace thermomap::gui
