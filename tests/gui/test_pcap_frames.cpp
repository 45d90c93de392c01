// File > Open session on "a .pcap with a folder of 16-bit frames" (docs/session-format.md, core/io
// frame_folder.h), from a simulated campus-loop session re-arranged as a bare pcap + frames:
// - the frame times from nanosecond file names, timestamps.csv (seconds, by file or index) or times.txt;
//   bad input (8-bit frames, names that are no time, a bad CSV row) is an error naming the file and row/field;
// - without a calibration the pcap and frames open for viewing, the warning names the files looked for, and
//   Run is refused with that message; with one (beside the pcap) playback shows the LiDAR overlay and the
//   engine runs it, tracking every frame;
// - a frames folder elsewhere is asked for (the follow-up chooser) and opens;
// - `thermomap-cli run --pcap F --frames DIR` gives the trajectory of the session it was cut from.
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QImage>
#include <QProcess>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTextStream>
#include <functional>

#include "gui_run_util.h"
#include "gui_test_main.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/session_summary_panel.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/io/frame_folder.h"
#include "thermomap/io/session.h"
#include "thermomap/io/thermal_image.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {
void writeText(const QString& path, const QString& text) {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) qFatal("cannot write %s", qPrintable(path));
  f.write(text.toUtf8());
}

// The InputError message of f(), empty when it does not throw.
QString errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return QString::fromStdString(e.what());
  }
  return QString();
}

QString seconds(std::int64_t ns) {
  return QStringLiteral("%1.%2").arg(ns / 1'000'000'000).arg(ns % 1'000'000'000, 9, 10, QChar('0'));
}
}  // namespace

class TestPcapFrames : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  QString session_;                     // the simulated session folder
  std::vector<FrameIndexEntry> index_;  // its frames
  QString cli_ = QStringLiteral(THERMOMAP_BINARY_DIR "/app/thermomap-cli");

  // A frames folder: each of the session's frames copied as name(i).
  QString copyFrames(const QString& dir, const std::function<QString(std::size_t)>& name) {
    QDir().mkpath(dir);
    for (std::size_t i = 0; i < index_.size(); ++i)
      if (!QFile::copy(session_ + "/thermal/" + QString::fromStdString(index_[i].file), dir + "/" + name(i)))
        qFatal("cannot copy frame %zu", i);
    return dir;
  }
  QString nsName(std::size_t i) const { return QString::number(index_[i].stamp_ns) + ".png"; }

  std::shared_ptr<SessionSource> openIn(MainWindow& w, const QString& path, QString* error = nullptr) {
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    QSignalSpy failed(w.document(), &SessionDocument::failed);
    w.openPath(path);
    if (!QTest::qWaitFor([&] { return opened.count() + failed.count() > 0; }, 60000)) return nullptr;
    if (!failed.isEmpty() && error) *error = failed.first().at(1).toString();
    return opened.isEmpty() ? nullptr : w.document()->source();
  }

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    session_ = tmp_.filePath("session");
    sim::SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;
    o.duration_s = 4.0;
    o.seed = 5;
    QVERIFY(sim::simulateSession(o, session_.toStdString()).frames > 100);
    index_ = SessionReader(session_.toStdString()).frames();
    QVERIFY(index_.size() > 100);
  }

  void frameTimesFromNamesAndTimestampFiles() {
    // (b) nanosecond file names.
    const QString a = copyFrames(tmp_.filePath("times/ns"), [&](std::size_t i) { return nsName(i); });
    {
      FrameFolder f(a.toStdString());
      QCOMPARE(f.frames().size(), index_.size());
      for (std::size_t i = 0; i < index_.size(); ++i) QCOMPARE(f.frames()[i].stamp_ns, index_[i].stamp_ns);
      QCOMPARE(f.width(), 320);
      QCOMPARE(f.height(), 256);
      const ThermalFrame fr = f.readFrame(7);
      QCOMPARE(fr.stamp_ns, index_[7].stamp_ns);
      QCOMPARE(fr.counts, readThermalImage((session_ + "/thermal/" + QString::fromStdString(index_[7].file)).toStdString()).counts);
    }
    // (a) timestamps.csv: a header, file names and seconds (written in reverse order: sorted by time).
    const QString b = copyFrames(tmp_.filePath("times/csv"), [](std::size_t i) { return QStringLiteral("img_%1.png").arg(i); });
    QString csv = "file,time_s\n";
    for (std::size_t i = index_.size(); i-- > 0;) csv += QStringLiteral("img_%1.png,%2\n").arg(i).arg(seconds(index_[i].stamp_ns));
    writeText(b + "/timestamps.csv", csv);
    {
      FrameFolder f(b.toStdString());
      QCOMPARE(QString::fromStdString(f.timeSource()), b + "/timestamps.csv");
      for (std::size_t i = 0; i < index_.size(); ++i) {
        QCOMPARE(f.frames()[i].stamp_ns, index_[i].stamp_ns);
        QCOMPARE(QString::fromStdString(f.frames()[i].file), QStringLiteral("img_%1.png").arg(i));  // natural order
      }
    }
    // (a) times.txt: one time per line (seconds), the k-th line for the k-th image in name order, a comment.
    const QString c = copyFrames(tmp_.filePath("times/txt"), [](std::size_t i) { return QStringLiteral("%1.png").arg(i); });
    QString txt = "# camera clock, seconds\n";
    for (const auto& e : index_) txt += seconds(e.stamp_ns) + "\n";
    writeText(c + "/times.txt", txt);
    {
      FrameFolder f(c.toStdString());
      QCOMPARE(f.frames().back().stamp_ns, index_.back().stamp_ns);
      QCOMPARE(QString::fromStdString(f.frames()[10].file), QStringLiteral("10.png"));
    }
    // Index,nanoseconds without a header; 16-bit TIFF frames.
    const QString d = tmp_.filePath("times/tiff");
    QDir().mkpath(d);
    QString rows;
    for (std::size_t i = 0; i < 5; ++i) {
      ThermalFrame fr = readThermalImage((session_ + "/thermal/" + QString::fromStdString(index_[i].file)).toStdString());
      writeThermalTiff((d + QStringLiteral("/f%1.tiff").arg(i)).toStdString(), fr);
      rows += QStringLiteral("%1 %2\n").arg(i).arg(index_[i].stamp_ns);
    }
    writeText(d + "/timestamps.csv", rows);
    {
      FrameFolder f(d.toStdString());
      QCOMPARE(f.frames().size(), std::size_t(5));
      QCOMPARE(f.frames()[4].stamp_ns, index_[4].stamp_ns);
      QCOMPARE(f.readFrame(2).width, 320);
    }
  }

  void badFramesFoldersNameTheFileAndField() {
    // 8-bit frames (what an image viewer exports): the file and its bit depth.
    const QString eight = tmp_.filePath("bad/eight");
    QDir().mkpath(eight);
    QImage img(32, 24, QImage::Format_Grayscale8);
    img.fill(128);
    QVERIFY(img.save(eight + "/1765536123249999872.png"));
    QString e = errorOf([&] { FrameFolder f(eight.toStdString()); });
    QVERIFY2(e.contains(eight + "/1765536123249999872.png") && e.contains("8-bit") && e.contains("16-bit"), qPrintable(e));
    // Names that are no time, and no timestamp file.
    const QString names = copyFrames(tmp_.filePath("bad/names"), [](std::size_t i) { return QStringLiteral("frame_%1.png").arg(i); });
    e = errorOf([&] { FrameFolder f(names.toStdString()); });
    QVERIFY2(e.contains(names + "/frame_0.png") && e.contains("nanoseconds") && e.contains("timestamps.csv"), qPrintable(e));
    // A CSV with a bad time on its third line.
    QString csv = "file,stamp_ns\n";
    for (std::size_t i = 0; i < index_.size(); ++i)
      csv += QStringLiteral("frame_%1.png,%2\n").arg(i).arg(i == 1 ? QStringLiteral("12:30:01") : QString::number(index_[i].stamp_ns));
    writeText(names + "/timestamps.csv", csv);
    e = errorOf([&] { FrameFolder f(names.toStdString()); });
    QVERIFY2(e.contains(names + "/timestamps.csv:3") && e.contains("field 2") && e.contains("'12:30:01'") &&
                 e.contains("nanoseconds"),
             qPrintable(e));
    // A row naming a file the folder does not have; a frame without a row.
    csv.replace("12:30:01", QString::number(index_[1].stamp_ns)).replace("frame_4.png", "frame_x.png");
    writeText(names + "/timestamps.csv", csv);
    e = errorOf([&] { FrameFolder f(names.toStdString()); });
    QVERIFY2(e.contains("timestamps.csv:6") && e.contains("'frame_x.png'") && e.contains("no such image file"), qPrintable(e));
    csv.replace("frame_x.png,", "frame_3.png,");
    writeText(names + "/timestamps.csv", csv);
    e = errorOf([&] { FrameFolder f(names.toStdString()); });
    QVERIFY2(e.contains("timestamps.csv:6") && e.contains("frame_3.png already has a time (line 5)"), qPrintable(e));
    // The window shows the error with the file (nothing opened).
    const QString bare = tmp_.filePath("bad/bare");
    QDir().mkpath(bare);
    QVERIFY(QFile::copy(session_ + "/lidar.pcap", bare + "/rec.pcap"));
    QVERIFY(QDir().rename(eight, bare + "/thermal"));
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QString err;
    QVERIFY(!openIn(w, bare + "/rec.pcap", &err));
    QVERIFY2(err.contains(bare + "/thermal/1765536123249999872.png") && err.contains("8-bit"), qPrintable(err));
    QVERIFY(w.logDock()->text().contains("8-bit"));
  }

  void pcapWithFramesOpensPlaysAndRunsWithACalibration() {
    const QString bare = tmp_.filePath("bare");
    QDir().mkpath(bare);
    QVERIFY(QFile::copy(session_ + "/lidar.pcap", bare + "/campus.pcap"));
    copyFrames(bare + "/campus", [&](std::size_t i) { return nsName(i); });  // a folder named like the pcap
    MainWindow w;
    int asked = 0;
    w.setFramesFolderChooser([&](const QString&, const QString&) { ++asked; return QString(); });
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    // No calibration: opened for viewing, the warning names the files looked for, Run is refused.
    auto src = openIn(w, bare + "/campus.pcap");
    QVERIFY(src);
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("pcap"));
    QCOMPARE(w.summaryPanel()->value("Thermal frames"), QString::number(index_.size()));
    QCOMPARE(w.summaryPanel()->value("Frames folder"), bare + "/campus");
    QCOMPARE(w.summaryPanel()->value("Frame times"), QStringLiteral("file names (nanoseconds)"));
    QCOMPARE(w.summaryPanel()->value("Calibration"), QStringLiteral("none"));
    const QString blocker = QString::fromStdString(src->runBlocker());
    for (const QString& f : {bare + "/campus/calibration.yaml", bare + "/campus.pcap.calibration.yaml",
                             bare + "/campus.calibration.yaml", bare + "/calibration.yaml"})
      QVERIFY2(blocker.contains(f), qPrintable(blocker));
    QVERIFY(w.logDock()->text().contains(blocker));
    w.playback()->seek(30);
    ThermalView* v = w.thermalView();
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 30 && v->frame(), 30000);
    QCOMPARE(v->frame()->stamp_ns, index_[30].stamp_ns);
    QVERIFY(v->overlayPoints().empty());  // no calibration, no projection
    QSignalSpy started(w.runController(), &RunController::started);
    QVERIFY(w.actions().runPipeline->isEnabled());  // enabled to say why it cannot run
    w.actions().runPipeline->trigger();
    QVERIFY(w.logDock()->text().contains("cannot run: " + blocker));
    QCOMPARE(started.count(), 0);
    QVERIFY(!w.runController()->isRunning());
    QCOMPARE(asked, 0);  // the frames folder was found

    // The calibration beside the pcap: overlay in playback, and the engine tracks every frame.
    QVERIFY(QFile::copy(session_ + "/calibration.yaml", bare + "/campus.calibration.yaml"));
    src = openIn(w, bare + "/campus.pcap");
    QVERIFY(src);
    QCOMPARE(w.summaryPanel()->value("Calibration"), bare + "/campus.calibration.yaml");
    QVERIFY(src->runBlocker().empty());
    w.playback()->seek(40);
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 40 && v->frame() && !v->overlayPoints().empty(), 30000);
    QCOMPARE(v->frame()->stamp_ns, index_[40].stamp_ns);
    const RunOutcomePtr out = thermomap::gui::testing::runToEnd(w, 300000);
    QVERIFY2(out && !out->failed, out ? out->message.c_str() : "no outcome");
    QCOMPARE(out->stats.frames, index_.size());
    QVERIFY(out->stats.keyframes >= 2);
    QVERIFY(w.mapView()->trajectoryPointCount() > 100);
    QVERIFY(w.mapView()->pointCount() > 1000);
  }

  void framesElsewhereAreAskedFor() {
    const QString dir = tmp_.filePath("alone");
    QDir().mkpath(dir);
    QVERIFY(QFile::copy(session_ + "/lidar.pcap", dir + "/rec.pcap"));
    const QString frames = tmp_.filePath("camera-card/DCIM");
    copyFrames(frames, [](std::size_t i) { return QStringLiteral("%1.png").arg(i, 5, 10, QChar('0')); });
    QString txt;
    for (const auto& e : index_) txt += QString::number(e.stamp_ns) + "\n";
    writeText(frames + "/times.txt", txt);
    QVERIFY(QFile::copy(session_ + "/calibration.yaml", frames + "/calibration.yaml"));
    MainWindow w;
    QString message;
    w.setFramesFolderChooser([&](const QString&, const QString& msg) {
      message = msg;
      return frames;
    });
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(dir + "/rec.pcap");
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 2, 60000);  // LiDAR only, then with the chosen frames
    QVERIFY2(message.contains(dir + "/rec/") && message.contains(dir + "/thermal/") && message.contains(dir + "/frames/"),
             qPrintable(message));
    const auto src = w.document()->source();
    QCOMPARE(QString::fromStdString(src->framesDir()), frames);
    QCOMPARE(src->stepCount(), index_.size());
    QCOMPARE(w.summaryPanel()->value("Calibration"), frames + "/calibration.yaml");
    QVERIFY(src->runBlocker().empty() && !src->runPath().empty());
  }

  void cliRunsAPcapWithFrames() {
    const QString bare = tmp_.filePath("cli");
    QDir().mkpath(bare);
    QVERIFY(QFile::copy(session_ + "/lidar.pcap", bare + "/rec.pcap"));
    const QString frames = copyFrames(bare + "/thermal", [&](std::size_t i) { return nsName(i); });
    auto run = [&](const QStringList& args, QString* err = nullptr) {
      QProcess p;
      p.start(cli_, args);
      if (!p.waitForFinished(300000)) return -1;
      if (err) *err = QString::fromUtf8(p.readAllStandardError());
      return p.exitCode();
    };
    QString err;
    QCOMPARE(run({"run", "--pcap", bare + "/rec.pcap", "--out", bare + "/out-nocalib", "--no-loop", "--quiet"}, &err), 3);
    QVERIFY2(err.contains(bare + "/rec.pcap.calibration.yaml") && err.contains("--calib"), qPrintable(err));
    QCOMPARE(run({"run", "--pcap", bare + "/rec.pcap", "--frames", frames, "--calib", session_ + "/calibration.yaml",
                  "--out", bare + "/out", "--no-loop", "--quiet"}, &err), 0);
    QCOMPARE(run({"run", session_, "--out", bare + "/out-session", "--no-loop", "--quiet"}, &err), 0);
    QFile a(bare + "/out/trajectory.tum"), b(bare + "/out-session/trajectory.tum");
    QVERIFY(a.open(QIODevice::ReadOnly) && b.open(QIODevice::ReadOnly));
    const QByteArray ta = a.readAll(), tb = b.readAll();
    QVERIFY(ta.count('\n') > 100);
    QCOMPARE(ta, tb);  // the same frames and sweeps in the same order: the same trajectory
  }
};

THERMOMAP_GUI_TEST_MAIN(TestPcapFrames)
#include "test_pcap_frames.moc"
