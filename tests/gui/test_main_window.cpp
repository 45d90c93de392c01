// The main window opens under a real X server, has its actions, and shows the summary of a real VLP-16
// capture; bad input shows an error in the window; drag and drop opens; playback delivers scans; FLIR
// files open with their own radiometry.
#include <QAction>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QMenuBar>
#include <QMimeData>
#include <QMessageBox>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTimer>
#include <QUrl>

#include "gui_test_main.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/recent_files.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/session_summary_panel.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/buildinfo/build_info.h"
#include "thermomap/io/flir_fff.h"

#include <cmath>
#include <fstream>

using namespace thermomap::gui;

namespace {
QString sharedFile(const char* rel) {
  const QString p = QStringLiteral(THERMOMAP_SHARED_DATA "/") + QLatin1String(rel);
  if (!QFileInfo::exists(p)) qFatal("missing shared test data %s", qPrintable(p));  // fail, never skip
  return p;
}
}  // namespace

class TestMainWindow : public QObject {
  Q_OBJECT
 private slots:
  void windowOpensWithActions() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.isVisible());
    for (const char* name : {"actionOpenSession", "actionOpenFolder", "actionOpenMap", "actionPlay",
                             "actionStepForward", "actionStepBack", "actionRunPipeline", "actionCancelRun",
                             "actionExport", "actionPreferences", "actionFollowCamera", "actionQuit"}) {
      auto* a = w.findChild<QAction*>(QString::fromLatin1(name));
      QVERIFY2(a, name);
      QVERIFY2(!a->text().isEmpty(), name);
    }
    QVERIFY(w.actions().openSession->isEnabled());
    QVERIFY(!w.actions().play->isEnabled());  // nothing to play yet
    QStringList menus;
    for (QAction* a : w.menuBar()->actions()) menus << a->text().remove('&');
    QVERIFY2(menus.contains("File") && menus.contains("View") && menus.contains("Run"), qPrintable(menus.join(",")));
    QVERIFY(w.findChild<QDockWidget*>("SessionDock"));
    QVERIFY(w.findChild<QDockWidget*>("LogDock"));
    QVERIFY(w.acceptDrops());
  }

  void opensRealPcapAndShowsSummary() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    const QString pcap = sharedFile("velodyne/mrpt_vlp16_gps.pcap");
    w.openPath(pcap);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 30000);
    SessionSummaryPanel* s = w.summaryPanel();
    QCOMPARE(s->value("Kind"), QStringLiteral("pcap"));
    QCOMPARE(s->value("LiDAR"), QStringLiteral("VLP-16"));
    QCOMPARE(s->value("Return mode"), QStringLiteral("strongest"));
    QCOMPARE(s->value("Scans"), QStringLiteral("4"));
    QCOMPARE(s->value("Data packets"), QStringLiteral("293"));
    QCOMPARE(s->value("Position packets"), QStringLiteral("57"));
    QVERIFY(s->value("GPS fixes").toInt() >= 1);
    QVERIFY(s->value("Points").toULongLong() > 10000);
    QVERIFY(w.windowTitle().contains("mrpt_vlp16_gps.pcap"));
    QVERIFY(w.recentFiles()->paths().contains(QFileInfo(pcap).absoluteFilePath()));
    QVERIFY(w.logDock()->text().contains("opened"));
    // No frames folder beside it: a modeless question offers to choose one (the test goes on: nothing waits).
    QTRY_VERIFY_WITH_TIMEOUT(w.findChild<QMessageBox*>("FramesFolderQuestion"), 10000);
    QMessageBox* ask = w.findChild<QMessageBox*>("FramesFolderQuestion");
    QVERIFY2(ask->text().contains("/thermal/") && ask->text().contains("/frames/"), qPrintable(ask->text()));
    ask->reject();

    // The first scan is shown in the map view, coloured by height.
    QTRY_VERIFY_WITH_TIMEOUT(w.mapView()->pointCount() > 1000, 20000);
    QCOMPARE(w.mapView()->colourMode(), MapView::ColourMode::Height);
    QVERIFY(w.actions().play->isEnabled());
    const std::size_t first = w.mapView()->pointCount();

    // Step through all scans: each arrives, in order.
    QSignalSpy steps(w.playback(), &PlaybackController::stepReady);
    w.actions().stepForward->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(w.playback()->position(), 1, 20000);
    QVERIFY(w.mapView()->pointCount() > 1000);
    Q_UNUSED(first);
    w.playback()->setSpeed(PlaybackController::kMaxSpeed);
    w.actions().play->trigger();
    QSignalSpy finished(w.playback(), &PlaybackController::finished);
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 30000);
    QCOMPARE(w.playback()->position(), 3);
    QVERIFY(!w.playback()->isPlaying());
    QVERIFY(!w.actions().play->isChecked());

    // The map view really renders something: its framebuffer is not one flat colour.
    const QImage img = w.mapView()->grabImage();
    QVERIFY(!img.isNull());
    QSet<QRgb> colours;
    for (int y = 0; y < img.height(); y += 4)
      for (int x = 0; x < img.width(); x += 4) colours.insert(img.pixel(x, y));
    QVERIFY2(colours.size() > 50, qPrintable(QString::number(colours.size())));
  }

  void badInputShowsAnErrorInTheWindow() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QTemporaryDir dir;
    const QString empty = dir.filePath("empty.pcap");
    QFile f(empty);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.close();
    QSignalSpy failed(w.document(), &SessionDocument::failed);
    w.openPath(empty);
    QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 10000);
    const QString msg = failed.first().at(1).toString();
    QVERIFY2(msg.contains("empty.pcap"), qPrintable(msg));
    QVERIFY(w.logDock()->text().contains("empty.pcap"));
    QCOMPARE(w.summaryPanel()->rowCount(), 0);

    // A folder that is not a session: the reader's message names what is missing.
    failed.clear();
    w.openPath(dir.path());
    QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 10000);
    QVERIFY(!failed.first().at(1).toString().isEmpty());
    QVERIFY(!w.document()->source());
  }

  void dropOpensSession() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    auto* mime = new QMimeData;
    mime->setUrls({QUrl::fromLocalFile(sharedFile("velodyne/mrpt_hdl32.pcap"))});
    const QPoint at = w.rect().center();
    QDragEnterEvent enter(at, Qt::CopyAction, mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(at, Qt::CopyAction, mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &drop);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 30000);
    QCOMPARE(w.summaryPanel()->value("LiDAR"), QStringLiteral("HDL-32E"));
    QCOMPARE(w.summaryPanel()->value("Scans"), QStringLiteral("3"));
    delete mime;
  }

  // A FLIR file opens in the thermal view with the file's own radiometry: the temperature under a pixel is
  // the Planck formula with the file's constants (flirpy_duo_pro_r_frame_exif.txt), evaluated here by hand.
  // A .csq plays frame by frame; Run says that a FLIR file needs `convert` with its LiDAR capture.
  void opensFlirFilesWithTheirRadiometry() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(sharedFile("thermal/flirpy_duo_pro_r_frame.fff"));
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 30000);
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("FLIR file"));
    QVERIFY2(w.summaryPanel()->value("Thermal camera").contains("Duo Pro R"),
             qPrintable(w.summaryPanel()->value("Thermal camera")));
    QCOMPARE(w.summaryPanel()->value("Image size"), QStringLiteral("640 x 512"));
    QTRY_VERIFY_WITH_TIMEOUT(w.thermalView()->frame() != nullptr, 20000);
    const auto& f = *w.thermalView()->frame();
    const int x = 320, y = 256;
    const double S = f.at(x, y), R1 = 364058, B = 1428, F = 1, O = -228, R2 = 1, e = 0.94, Tr = 293.15;
    const double Sr = R1 / (R2 * (std::exp(B / Tr) - F)) - O;
    const double So = (S - (1 - e) * Sr) / e;
    const double expect_c = B / std::log(R1 / (R2 * (So + O)) + F) - 273.15;
    const auto got = w.thermalView()->temperatureCAt(x, y);
    QVERIFY(got.has_value());
    QVERIFY2(std::abs(*got - expect_c) < 0.01, qPrintable(QString("%1 vs %2").arg(*got).arg(expect_c)));
    QVERIFY(expect_c > 5 && expect_c < 20);  // an outdoor scene in November

    // A three-frame .csq (JPEG-LS) written here: every frame plays, each its own counts.
    QTemporaryDir dir;
    const QString csq = dir.filePath("walk.csq");
    {
      std::ofstream out(csq.toStdString(), std::ios::binary);
      for (int i = 0; i < 3; ++i) {
        thermomap::FlirFrame ff;
        ff.raw.width = 64;
        ff.raw.height = 48;
        ff.raw.counts.assign(64 * 48, std::uint16_t(3000 + 100 * i));
        ff.camera.planck = {364058, 1428, 1, -228, 1};
        ff.camera.has_datetime = true;
        ff.camera.datetime_utc_ns = 1765000000000000000LL + i * 33000000LL;
        const auto rec = thermomap::encodeFlirFff(ff, true, false, thermomap::FlirRawCoding::JpegLs);
        out.write(reinterpret_cast<const char*>(rec.data()), std::streamsize(rec.size()));
      }
    }
    w.openPath(csq);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 2, 30000);
    QCOMPARE(w.summaryPanel()->value("Thermal frames"), QStringLiteral("3"));
    QTRY_VERIFY_WITH_TIMEOUT(w.thermalView()->frame() && w.thermalView()->frame()->width == 64, 20000);
    QCOMPARE(int(w.thermalView()->frame()->at(5, 5)), 3000);
    w.actions().stepForward->trigger();
    w.actions().stepForward->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(w.thermalView()->frame()->at(5, 5) == 3200, 20000);
    QVERIFY(w.document()->source()->runPath().empty());
    QVERIFY2(QString::fromStdString(w.document()->source()->runBlocker()).contains("thermomap-cli convert"),
             w.document()->source()->runBlocker().c_str());
  }

  // Help > About names the version, the git revision and the libraries in use.
  void aboutNamesVersionRevisionAndLibraries() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QString text;
    QTimer::singleShot(200, &w, [&] {
      if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
        text = box->text();
        box->accept();
      }
    });
    auto* about = w.findChild<QAction*>(QStringLiteral("actionAbout"));
    QVERIFY(about);
    about->trigger();  // modal: returns when the timer has closed it
    QVERIFY2(text.contains(QString::fromLatin1(thermomap::versionString())), qPrintable(text));
    QVERIFY2(text.contains(QStringLiteral("git ") + QString::fromLatin1(thermomap::gitRevision())), qPrintable(text));
    for (const char* lib : {"Qt", "VTK", "PCL", "OpenCV", "Ceres", "Embree", "Aravis"})
      QVERIFY2(text.contains(QString::fromLatin1(lib)), lib);
  }

  void screenshotOfTheWindow() {
    MainWindow w;
    w.resize(1400, 860);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(sharedFile("velodyne/mrpt_vlp16_gps.pcap"));
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 30000);
    QTRY_VERIFY_WITH_TIMEOUT(w.mapView()->pointCount() > 1000, 20000);
    QTest::qWait(300);
    QTemporaryDir dir;
    const QString png = dir.filePath("window.png");
    QVERIFY(w.saveScreenshot(png));
    QImage img(png);
    QCOMPARE(img.size(), w.size() * w.devicePixelRatioF());
    if (qEnvironmentVariableIsSet("THERMOMAP_SCREENSHOT_DIR"))
      img.save(qEnvironmentVariable("THERMOMAP_SCREENSHOT_DIR") + "/main-window-pcap.png");
  }
};

THERMOMAP_GUI_TEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
