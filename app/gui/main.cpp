// thermomap: the desktop application. Usage: thermomap [SESSION_FOLDER | FILE.pcap | FILE.bag | FLIR FILE | map.tmdb]
//   [--run [--speed S]] [--follow] [--size WxH] [--screenshot FILE [--screenshot-delay MS]]
#include <QApplication>
#include <QAction>
#include <QComboBox>
#include <QCommandLineParser>
#include <QPixmap>
#include <QScreen>
#include <QTimer>
#include <memory>

#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/session_document.h"

int main(int argc, char** argv) {
  thermomap::gui::prepareApplication();  // before QApplication: VTK's OpenGL surface format
  QApplication app(argc, argv);
  thermomap::gui::configureApplication(app);

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("Thermal + LiDAR SLAM and 3D thermographic mapping"));
  cli.addHelpOption();
  cli.addVersionOption();
  cli.addPositionalArgument(QStringLiteral("path"), QStringLiteral("Session folder, .pcap, .bag, FLIR .seq/.csq/.fff/.jpg or map (.tmdb) to open"));
  QCommandLineOption shot(QStringLiteral("screenshot"),
                          QStringLiteral("Grab the window from the window system (what is on screen) into FILE after "
                                         "DELAY ms (counted from the start of the run with --run), then quit"),
                          QStringLiteral("FILE"));
  QCommandLineOption delay(QStringLiteral("screenshot-delay"), QStringLiteral("Delay for --screenshot (ms)"),
                           QStringLiteral("DELAY"), QStringLiteral("3000"));
  QCommandLineOption run(QStringLiteral("run"), QStringLiteral("Run the pipeline as soon as the session is open"));
  QCommandLineOption size(QStringLiteral("size"), QStringLiteral("Window size WxH"), QStringLiteral("WxH"));
  QCommandLineOption speed(QStringLiteral("speed"), QStringLiteral("Player speed for --run: 0.25, 0.5, 1, 2, 4 or max"),
                           QStringLiteral("SPEED"));
  cli.addOption(shot);
  cli.addOption(delay);
  cli.addOption(run);
  cli.addOption(size);
  cli.addOption(speed);
  QCommandLineOption follow(QStringLiteral("follow"), QStringLiteral("Map camera follows the rig"));
  cli.addOption(follow);
  cli.process(app);

  thermomap::gui::MainWindow window;
  window.logDock()->captureQtMessages();
  if (cli.isSet(size)) {
    const QStringList wh = cli.value(size).split('x');
    if (wh.size() == 2) window.resize(wh[0].toInt(), wh[1].toInt());
  }
  if (cli.isSet(speed)) {
    QComboBox* box = window.playerBar()->speedBox();
    const QString want = cli.value(speed) == QLatin1String("max") ? QStringLiteral("max") : cli.value(speed) + "x";
    const int i = box->findText(want);
    if (i >= 0) box->setCurrentIndex(i);
    else qWarning("unknown --speed %s", qPrintable(cli.value(speed)));
  }
  if (cli.isSet(follow)) window.actions().followCamera->setChecked(true);
  window.show();
  auto grabLater = [&window, &cli, &shot, &delay] {
    const QString file = cli.value(shot);
    QTimer::singleShot(cli.value(delay).toInt(), &window, [&window, file] {
      // The window as the X server shows it (not a re-paint of the widgets).
      const QPixmap px = window.screen()->grabWindow(window.winId());
      const bool ok = !px.isNull() && px.save(file, "PNG");
      if (!ok) qWarning("cannot save screenshot %s", qPrintable(file));
      QApplication::exit(ok ? 0 : 1);
    });
  };
  if (cli.isSet(run)) {
    QObject::connect(window.document(), &thermomap::gui::SessionDocument::opened, &window, [&window] {
      QTimer::singleShot(500, &window, [&window] { window.startRun(); });
    });
    if (cli.isSet(shot))
      QObject::connect(window.runController(), &thermomap::gui::RunController::started, &window, grabLater);
  } else if (cli.isSet(shot)) {
    grabLater();
  }
  if (!cli.positionalArguments().isEmpty()) window.openPath(cli.positionalArguments().first());
  return app.exec();
}
