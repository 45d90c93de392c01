#pragma once
// Helpers for driving the calibration wizard in the GUI tests (real widgets, found by object name).
#include <QAbstractButton>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QImage>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QSpinBox>
#include <QtTest>
#include <map>

#include "calib_widgets.h"
#include "thermomap/gui/calib_wizard.h"

namespace thermomap::gui::test {

inline void setBoardWidgets(QWizard& w, const BoardSpec& b) {
  w.findChild<QSpinBox*>("BoardCols")->setValue(b.cols);
  w.findChild<QSpinBox*>("BoardRows")->setValue(b.rows);
  w.findChild<QDoubleSpinBox*>("BoardSquareMm")->setValue(b.square_m * 1000);
  w.findChild<QDoubleSpinBox*>("PlateWidth")->setValue(b.board_width_m);
  w.findChild<QDoubleSpinBox*>("PlateHeight")->setValue(b.board_height_m);
}

inline bool nextEnabled(QWizard& w, QWizard::WizardButton which = QWizard::NextButton) {
  QAbstractButton* b = w.button(which);
  return b && b->isEnabled() && b->isVisible();
}

inline void clickNext(QWizard& w) { QTest::mouseClick(w.button(QWizard::NextButton), Qt::LeftButton); }

inline void clickButton(QWizard& w, const char* name) {
  auto* b = w.currentPage()->findChild<QPushButton*>(name);
  QVERIFY2(b, name);
  QVERIFY2(b->isEnabled(), name);
  QTest::mouseClick(b, Qt::LeftButton);
}

inline QString label(QWizard& w, const char* name) {
  auto* l = w.findChild<QLabel*>(name);
  return l ? l->text() : QStringLiteral("<no label %1>").arg(name);
}

// Counts the wizard's workFinished per page.
class WorkSpy {
 public:
  explicit WorkSpy(CalibWizard& w) : w_(w) {
    QObject::connect(&w, &CalibWizard::workFinished, [this](int page, bool ok, const QString& msg) {
      ++count_[page];
      ok_[page] = ok;
      msg_[page] = msg;
    });
  }
  // Waits until the page has finished `n` jobs in all.
  bool waitFor(int page, int timeout_ms, int n = 1) {
    QElapsedTimer t;
    t.start();
    while (count_[page] < n) {
      if (t.elapsed() > timeout_ms) return false;
      QTest::qWait(20);
    }
    return true;
  }
  bool ok(int page) { return ok_[page]; }
  QString message(int page) { return msg_[page]; }

 private:
  CalibWizard& w_;
  std::map<int, int> count_;
  std::map<int, bool> ok_;
  std::map<int, QString> msg_;
};

// THERMOMAP_SCREENSHOT_DIR: the wizard's window as it is on screen (docs/screenshots).
inline void saveShot(QWidget& w, const char* name) {
  const QString dir = qEnvironmentVariable("THERMOMAP_SCREENSHOT_DIR");
  if (dir.isEmpty()) return;
  QTest::qWait(400);
  w.grab().save(dir + "/" + name);
}

// Renders the PDF's first page with pdftoppm and checks it is not blank.
inline bool pdfHasContent(const QString& pdf, const QString& png_prefix) {
  if (!QFileInfo(pdf).isFile()) return false;
  QProcess p;
  p.start("pdftoppm", {"-png", "-r", "40", "-f", "1", "-l", "1", "-singlefile", pdf, png_prefix});
  if (!p.waitForFinished(60000) || p.exitCode() != 0) {
    qWarning("pdftoppm failed: %s", p.readAllStandardError().constData());
    return false;
  }
  const QImage img(png_prefix + ".png");
  if (img.isNull()) return false;
  int dark = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) dark += qGray(img.pixel(x, y)) < 128;
  return dark > 200;
}

}  // namespace thermomap::gui::test
