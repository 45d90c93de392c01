// thermomap: the desktop application. Usage: thermomap [SESSION_FOLDER | FILE.pcap | FILE.bag | map.tmdb]
#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>

#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"

int main(int argc, char** argv) {
  thermomap::gui::prepareApplication();  // before QApplication: VTK's OpenGL surface format
  QApplication app(argc, argv);
  thermomap::gui::configureApplication(app);

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("Thermal + LiDAR SLAM and 3D thermographic mapping"));
  cli.addHelpOption();
  cli.addVersionOption();
  cli.addPositionalArgument(QStringLiteral("path"), QStringLiteral("Session folder, .pcap, .bag or map (.tmdb) to open"));
  QCommandLineOption shot(QStringLiteral("screenshot"),
                          QStringLiteral("Save a screenshot of the window to FILE after DELAY ms, then quit"),
                          QStringLiteral("FILE"));
  QCommandLineOption delay(QStringLiteral("screenshot-delay"), QStringLiteral("Delay for --screenshot (ms)"),
                           QStringLiteral("DELAY"), QStringLiteral("3000"));
  cli.addOption(shot);
  cli.addOption(delay);
  cli.process(app);

  thermomap::gui::MainWindow window;
  window.logDock()->captureQtMessages();
  window.show();
  if (!cli.positionalArguments().isEmpty()) window.openPath(cli.positionalArguments().first());
  if (cli.isSet(shot)) {
    const QString file = cli.value(shot);
    QTimer::singleShot(cli.value(delay).toInt(), &window, [&window, file] {
      window.saveScreenshot(file);
      QApplication::quit();
    });
  }
  return app.exec();
}
