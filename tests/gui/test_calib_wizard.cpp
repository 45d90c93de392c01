// The calibration wizard (Tools > Calibrate rig...) driven as a user would, in a real window under X:
// the shared real chessboard images to a saved calibration.yaml and report (the same result as the engine
// the CLI runs), Calibrate disabled with its reason until the coverage allows, an outlier view removed
// and restored with Undo, and degenerate input (mixed image sizes, no board, Cancel in the middle of a
// solve) giving a clear message and nothing saved. The simulated board sessions: test_calib_wizard_sim.cpp.
#include <QAbstractButton>
#include <QCheckBox>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QProcess>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QDoubleSpinBox>
#include <QTemporaryDir>

#include "calib_wizard_test_util.h"
#include "gui_test_main.h"
#include "thermomap/calib/session_calibration.h"
#include "thermomap/gui/main_window.h"

using namespace thermomap;
using namespace thermomap::gui;
using namespace thermomap::gui::test;

namespace {
QString realFolder() {
  const QString p = QStringLiteral(THERMOMAP_SHARED_DATA "/calibration/thermal_chessboard_6x5_100mm");
  if (!QFileInfo(p).isDir()) qFatal("missing shared test data %s", qPrintable(p));  // fail, never skip
  return p;
}

QStringList realImages() {
  QStringList files = QDir(realFolder()).entryList({"*.jpg", "*.jpeg", "*.png"}, QDir::Files, QDir::Name);
  for (auto& f : files) f = realFolder() + "/" + f;
  return files;
}

BoardSpec realBoard() {
  BoardSpec b;
  b.cols = 6;
  b.rows = 5;
  b.square_m = 0.1;
  return b;
}

// Copies n of the real images into dir (names kept): the first n, or n spread over the set (every k-th).
void copyReal(const QString& dir, int n, bool spread = false) {
  const QStringList files = realImages();
  for (int i = 0; i < n && i < files.size(); ++i) {
    const int k = spread ? int(std::lround(double(i) * (files.size() - 1) / std::max(1, n - 1))) : i;
    QVERIFY(QFile::copy(files[k], dir + "/" + QFileInfo(files[k]).fileName()));
  }
}

QStringList yamlFiles(const QString& dir) { return QDir(dir).entryList({"*.yaml", "*.partial", "*.html", "*.pdf"}, QDir::Files); }
}  // namespace

class TestCalibWizard : public QObject {
  Q_OBJECT
 private slots:
  void menuOpensTheWizard() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QAction* a = w.findChild<QAction*>("actionCalibrateRig");
    QVERIFY(a);
    QVERIFY(a->isEnabled());
    bool in_tools = false;
    for (QAction* m : w.menuBar()->actions())
      if (m->text().remove('&') == "Tools" && m->menu()) in_tools = m->menu()->actions().contains(a);
    QVERIFY(in_tools);
    a->trigger();
    QTRY_VERIFY(w.calibrationWizard() && w.calibrationWizard()->isVisible());
    QCOMPARE(w.calibrationWizard()->currentId(), int(CalibWizard::kSourcePage));
    w.calibrationWizard()->close();
  }

  void realImagesToSavedYamlLikeTheCli() {
    // The engine's own answer on the same images (what `thermomap-cli calibrate intrinsics --images` runs).
    const BoardSpec board = realBoard();
    const ImageFolderViews ref_views = collectImageFolderViews(realFolder().toStdString(), board);
    const IntrinsicsResult ref = calibrateIntrinsics(ref_views.views, board, ref_views.width, ref_views.height);

    QTemporaryDir out, few;
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    // First four of the images: Calibrate stays disabled, with the reason.
    copyReal(few.path(), 4);
    wiz.setSource(CalibSourceKind::Folder, few.path());
    setBoardWidgets(wiz, board);
    QVERIFY(nextEnabled(wiz));
    WorkSpy work(wiz);
    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kCapturePage));
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 120000));
    QCOMPARE(wiz.state().views.size(), std::size_t(4));
    QVERIFY(!nextEnabled(wiz));
    QVERIFY2(label(wiz, "CalibrateReason").contains("4 views kept, the solver needs at least 6"),
             qPrintable(label(wiz, "CalibrateReason")));
    // All 24: the coverage allows it, the reason goes away.
    wiz.back();
    wiz.setSource(CalibSourceKind::Folder, realFolder());
    wiz.resetStallMeter();
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 300000, 2));
    QVERIFY2(work.ok(CalibWizard::kCapturePage), qPrintable(work.message(CalibWizard::kCapturePage)));
    QCOMPARE(wiz.state().views.size(), std::size_t(24));
    QCOMPARE(wiz.state().detected, std::size_t(24));
    QVERIFY2(nextEnabled(wiz), qPrintable(label(wiz, "CalibrateReason")));
    QVERIFY(label(wiz, "CalibrateReason").isEmpty());
    QCOMPARE(wiz.button(QWizard::NextButton)->text(), QStringLiteral("Calibrate"));
    saveShot(wiz, "calib-wizard-capture.png");
    // The bars and the heat map show what was kept.
    QVERIFY(wiz.findChild<QWidget*>("BarX"));
    QVERIFY(label(wiz, "KeptViews").contains("24"));
    // The frames were shown as they were examined (the last one with its corners).
    QVERIFY(!wiz.findChild<ImageCanvas*>("CaptureView")->image().isNull());

    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kIntrinsicsPage));
    QVERIFY(work.waitFor(CalibWizard::kIntrinsicsPage, 120000));
    QVERIFY2(work.ok(CalibWizard::kIntrinsicsPage), qPrintable(work.message(CalibWizard::kIntrinsicsPage)));
    const IntrinsicsResult& r = *wiz.state().intrinsics;
    QCOMPARE(r.used.size(), ref.used.size());
    QCOMPARE(r.used.size(), std::size_t(24));
    QVERIFY2(std::abs(r.rms_px - ref.rms_px) < 0.01, qPrintable(QString("%1 vs %2").arg(r.rms_px).arg(ref.rms_px)));
    QVERIFY(std::abs(r.camera.fx - ref.camera.fx) < 0.01);
    QVERIFY(label(wiz, "IntrinsicsResult").contains(QString::number(ref.rms_px, 'f', 3)));
    std::printf("real images: wizard %zu/%zu views, RMS %.4f px; engine (CLI) %zu views, RMS %.4f px\n", r.used.size(),
                wiz.state().views.size(), r.rms_px, ref.used.size(), ref.rms_px);

    // A click on a bar shows that view with its residual vectors.
    auto* chart = wiz.findChild<RmsBarChart*>("ViewRmsChart");
    QVERIFY(chart && chart->count() == 24);
    auto* residuals = wiz.findChild<ImageCanvas*>("ResidualView");
    QTest::mouseClick(chart, Qt::LeftButton, {}, chart->barRect(5).center().toPoint());
    QCOMPARE(chart->selected(), 5);
    QVERIFY(!residuals->image().isNull());
    const QImage distorted = residuals->image();
    // The undistorted preview is another image (remapped on a worker).
    wiz.findChild<QCheckBox*>("UndistortPreview")->setChecked(true);
    QTRY_VERIFY_WITH_TIMEOUT(residuals->image() != distorted, 10000);

    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kSavePage));  // a folder has no LiDAR: straight to Save
    const QString yaml = out.path() + "/real.yaml";
    wiz.findChild<QLineEdit*>("SaveYamlPath")->setText(yaml);
    clickButton(wiz, "SaveCalibration");
    QVERIFY(work.waitFor(CalibWizard::kSavePage, 60000));
    QVERIFY2(work.ok(CalibWizard::kSavePage), qPrintable(work.message(CalibWizard::kSavePage)));
    const RigCalibration saved = loadCalibrationYaml(yaml.toStdString());
    QVERIFY(std::abs(saved.camera.fx - r.camera.fx) < 1e-3);
    QCOMPARE(saved.camera.width, 640);
    QCOMPARE(saved.camera.height, 480);
    // The report: HTML with the figures, and a PDF that renders (pdftoppm) to a page with content.
    QFile html(out.path() + "/real-report.html");
    QVERIFY(html.open(QIODevice::ReadOnly));
    const QString text = QString::fromUtf8(html.readAll());
    QVERIFY(text.contains("Intrinsics") && text.contains(QString::number(r.rms_px, 'f', 3)) && text.contains("data:image/png"));
    QVERIFY(pdfHasContent(out.path() + "/real-report.pdf", out.path() + "/page"));
    QVERIFY(nextEnabled(wiz, QWizard::FinishButton));
    std::printf("GUI thread: longest stall %.1f ms over detection, solve, preview and save\n", wiz.maxStallMs());
  }

  void outlierRemovedThenRestoredWithUndo() {
    // The real images, one of them stretched 6 % horizontally on purpose (a view no pinhole model explains).
    QTemporaryDir dir;
    copyReal(dir.path(), 24);
    const QStringList names = QDir(dir.path()).entryList(QDir::Files, QDir::Name);
    const QString victim = dir.path() + "/" + names[7];
    QImage img(victim);
    QVERIFY(!img.isNull());
    img = img.scaled(int(img.width() * 1.06), img.height(), Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
              .copy(int(img.width() * 0.03), 0, img.width(), img.height());
    QVERIFY(QFile::remove(victim));
    QVERIFY(img.save(victim, "JPG", 95));

    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    wiz.setSource(CalibSourceKind::Folder, dir.path());
    setBoardWidgets(wiz, realBoard());
    WorkSpy work(wiz);
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 120000));
    QCOMPARE(wiz.state().views.size(), std::size_t(24));
    QVERIFY2(nextEnabled(wiz), qPrintable(label(wiz, "CalibrateReason")));
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kIntrinsicsPage, 120000));
    saveShot(wiz, "calib-wizard-intrinsics.png");
    const IntrinsicsResult first = *wiz.state().intrinsics;
    QCOMPARE(first.rejected.size(), std::size_t(1));
    QCOMPARE(wiz.state().views[wiz.state().intrinsics_inputs[first.rejected[0]]].frame_index, std::uint64_t(7));
    QVERIFY2(label(wiz, "OutlierNote").contains(QFileInfo(victim).fileName()), qPrintable(label(wiz, "OutlierNote")));
    auto* undo = wiz.findChild<QPushButton*>("UndoIntrinsics");
    QVERIFY(undo->isEnabled());
    undo->click();
    QVERIFY(work.waitFor(CalibWizard::kIntrinsicsPage, 120000, 2));
    const IntrinsicsResult restored = *wiz.state().intrinsics;
    QCOMPARE(restored.used.size(), std::size_t(24));
    QVERIFY(restored.rejected.empty());
    QVERIFY2(restored.rms_px > first.rms_px, qPrintable(QString("%1 vs %2").arg(restored.rms_px).arg(first.rms_px)));
    // Dropped by hand instead: the chart's bar, then Drop, re-solved without it.
    auto* chart = wiz.findChild<RmsBarChart*>("ViewRmsChart");
    QTest::mouseClick(chart, Qt::LeftButton, {}, chart->barRect(7).center().toPoint());
    wiz.findChild<QPushButton*>("DropView")->click();
    QVERIFY(work.waitFor(CalibWizard::kIntrinsicsPage, 120000, 3));
    QCOMPARE(wiz.state().intrinsics->used.size(), std::size_t(23));
    QVERIFY(std::abs(wiz.state().intrinsics->rms_px - first.rms_px) < 1e-6);
    std::printf("outlier: RMS %.3f px with it removed, %.3f px restored\n", first.rms_px, restored.rms_px);
  }

  void mixedImageSizesAreRefusedAndNothingIsSaved() {
    QTemporaryDir dir;
    copyReal(dir.path(), 7);
    QImage small(realImages()[0]);
    QVERIFY(small.scaled(320, 240).save(dir.path() + "/zz_small.png"));
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    wiz.setSource(CalibSourceKind::Folder, dir.path());
    setBoardWidgets(wiz, realBoard());
    WorkSpy work(wiz);
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 60000));
    QVERIFY(!work.ok(CalibWizard::kCapturePage));
    const QString msg = label(wiz, "CaptureStatus");
    QVERIFY2(msg.contains("zz_small.png") && msg.contains("320x240") && msg.contains("expected 640x480"), qPrintable(msg));
    QVERIFY(!nextEnabled(wiz));
    QVERIFY(yamlFiles(dir.path()).isEmpty());
  }

  void noBoardFoundSaysSo() {
    QTemporaryDir dir;
    const QString raw = QStringLiteral(THERMOMAP_SHARED_DATA "/thermal/flirpy_duo_pro_r_raw.tiff");
    for (int i = 0; i < 3; ++i) QVERIFY(QFile::copy(raw, dir.path() + QString("/scene%1.tiff").arg(i)));
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    wiz.setSource(CalibSourceKind::Folder, dir.path());
    setBoardWidgets(wiz, realBoard());
    WorkSpy work(wiz);
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 120000));
    QVERIFY(!nextEnabled(wiz));
    const QString reason = label(wiz, "CalibrateReason");
    QVERIFY2(reason.contains("no board found in any of the 3 images") && reason.contains("6 x 5 inner corners"),
             qPrintable(reason));
    QVERIFY(label(wiz, "CaptureStatus").contains("scene0.tiff"));
  }

  void cancelInTheMiddleOfASolveKeepsNothing() {
    QTemporaryDir dir;
    copyReal(dir.path(), 24);
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    wiz.setSource(CalibSourceKind::Folder, dir.path());
    setBoardWidgets(wiz, realBoard());
    WorkSpy work(wiz);
    // Cancel during the detection pass: nothing kept, Calibrate disabled.
    clickNext(wiz);
    clickButton(wiz, "CancelWork");
    QVERIFY(label(wiz, "CaptureStatus").contains("Cancelled"));
    QVERIFY(wiz.state().views.empty());
    QVERIFY(!nextEnabled(wiz));
    // Run again to the end, then Cancel in the middle of the solve.
    clickButton(wiz, "CancelWork");  // now "Run again"
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 120000));
    QVERIFY2(nextEnabled(wiz), qPrintable(label(wiz, "CalibrateReason")));
    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kIntrinsicsPage));
    auto* cancel = wiz.currentPage()->findChild<QPushButton*>("CancelWork");
    QVERIFY(cancel->isEnabled());
    cancel->click();
    QVERIFY(label(wiz, "IntrinsicsStatus").contains("cancelled"));
    QVERIFY(!wiz.state().intrinsics);
    QVERIFY(!nextEnabled(wiz));
    // The cancelled solve never delivers: wait past its natural end and check again.
    QTest::qWait(3000);
    QVERIFY(!wiz.state().intrinsics);
    QVERIFY(!nextEnabled(wiz));
    QVERIFY(yamlFiles(dir.path()).isEmpty());
  }
};

THERMOMAP_GUI_TEST_MAIN(TestCalibWizard)
#include "test_calib_wizard.moc"
