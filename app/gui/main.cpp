// thermomap: the desktop application. Usage: thermomap [SESSION_FOLDER | FILE.pcap | FILE.bag | FLIR FILE | map.tmdb]
//   [--run [--speed S]] [--anomalies] [--follow] [--size WxH] [--screenshot FILE [--screenshot-delay MS]]
//   [--tool spot:X,Y | box:X,Y,W,H | polygon:X1,Y1,... | line:X1,Y1,X2,Y2]... (thermal view measurement tools)
//   a map: [--map-mesh] [--map-camera top|front|side|fit|follow|keyframe:N[:BACK_M[:YAW_DEG]]] [--isotherm MODE:C[:C]]
//   live sensors: --camera ADDRESS [--lidar udp:ADDR:PORT|pcap:IFACE] [--lidar-position-port P] --calibration FILE
//   [--record DIR] [--run-live]
#include <QApplication>
#include <QAction>
#include <QComboBox>
#include <QCommandLineParser>
#include <QPixmap>
#include <QScreen>
#include <QTableWidget>
#include <QTimer>
#include <memory>
#include <optional>

#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/colour_scale_model.h"
#include "thermomap/gui/live_controller.h"
#include "thermomap/gui/live_ui.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/anomalies_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/map_view_options.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/inspect/image_tools.h"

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
  QCommandLineOption camera(QStringLiteral("camera"), QStringLiteral("Connect this GigE Vision camera (address, id or serial) at start"),
                            QStringLiteral("ADDRESS"));
  QCommandLineOption lidar(QStringLiteral("lidar"), QStringLiteral("Live LiDAR: udp, udp:ADDR:PORT, pcap:IFACE[:PORT]"),
                           QStringLiteral("SPEC"));
  QCommandLineOption lidar_pos(QStringLiteral("lidar-position-port"), QStringLiteral("LiDAR position packet port (8308)"),
                               QStringLiteral("PORT"), QStringLiteral("8308"));
  QCommandLineOption calibration(QStringLiteral("calibration"), QStringLiteral("Rig calibration for the live sensors"),
                                 QStringLiteral("FILE"));
  QCommandLineOption record(QStringLiteral("record"), QStringLiteral("Record the live sensors into DIR once connected"),
                            QStringLiteral("DIR"));
  QCommandLineOption run_live(QStringLiteral("run-live"), QStringLiteral("Run live once the sensors are connected"));
  for (const auto& o : {camera, lidar, lidar_pos, calibration, record, run_live}) cli.addOption(o);
  QCommandLineOption tool(QStringLiteral("tool"),
                          QStringLiteral("Place a measurement tool on the thermal view (repeatable; pixel coordinates "
                                         "as `thermomap-cli measure`): spot:X,Y | box:X,Y,W,H | "
                                         "polygon:X1,Y1,X2,Y2,X3,Y3,... | line:X1,Y1,X2,Y2"),
                          QStringLiteral("KIND:COORDS"));
  cli.addOption(tool);
  QCommandLineOption anomalies(QStringLiteral("anomalies"),
                               QStringLiteral("With a map.tmdb: detect its anomalies once it opens and select the "
                                              "strongest (the map flies to it); --screenshot waits for it"));
  cli.addOption(anomalies);
  QCommandLineOption map_mesh(QStringLiteral("map-mesh"),
                              QStringLiteral("Once a map opens, build and show its textured mesh (View > Textured mesh); "
                                             "--screenshot then counts its delay from when the mesh is shown"));
  QCommandLineOption map_camera(QStringLiteral("map-camera"),
                                QStringLiteral("Map camera once a map opens: top, front, side, fit, follow, or "
                                               "keyframe:N[:BACK_M[:YAW_DEG]] (from BACK_M metres behind keyframe N, looking YAW_DEG right of its optical axis)"),
                                QStringLiteral("VIEW"));
  QCommandLineOption isotherm(QStringLiteral("isotherm"),
                              QStringLiteral("Isotherm of the map view: above:C, below:C, between:C1:C2 (deg C) or off"),
                              QStringLiteral("SPEC"));
  for (const auto& o : {map_mesh, map_camera, isotherm}) cli.addOption(o);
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
  for (const QString& spec : cli.values(tool)) {
    using namespace thermomap::inspect;
    const QString kind = spec.section(':', 0, 0).toLower();
    std::optional<ImageToolKind> k;
    for (auto c : {ImageToolKind::Spot, ImageToolKind::Box, ImageToolKind::Polygon, ImageToolKind::Line})
      if (kind == QLatin1String(imageToolKindName(c))) k = c;
    try {
      if (!k) throw thermomap::InputError("--tool '" + spec.toStdString() + "': kind must be spot, box, polygon or line");
      window.thermalView()->selectTool(
          window.thermalView()->addTool(parseImageTool(*k, spec.section(':', 1).toStdString(), "--tool " + kind.toStdString())));
    } catch (const thermomap::InputError& e) {
      qCritical("%s", e.what());
      return 2;
    }
  }
  if (cli.isSet(isotherm)) {
    QString error;
    const auto iso = thermomap::gui::parseIsothermSpec(cli.value(isotherm), &error);
    if (!iso) {
      qCritical("%s", qPrintable(error));
      return 2;
    }
    // Through the one colour model, so the thermal view and the map show the same band.
    window.thermalPanel()->colourModel()->setIsotherm(*iso);
  }
  if (cli.isSet(map_mesh) || cli.isSet(map_camera)) {
    auto applyCamera = [&window, &cli, &map_camera] {
      if (!cli.isSet(map_camera) || !window.mapDocument()->map()) return;
      QString error;
      if (!thermomap::gui::applyMapCameraSpec(window.mapView(), cli.value(map_camera),
                                              window.mapDocument()->map()->outcome->keyframes, &error))
        qWarning("%s", qPrintable(error));
    };
    QObject::connect(window.mapDocument(), &thermomap::gui::MapDocument::opened, &window, [&window, &cli, &map_mesh, applyCamera] {
      if (cli.isSet(map_mesh)) window.actions().showMesh->setChecked(true);
      applyCamera();
    });
    QObject::connect(window.mapDocument(), &thermomap::gui::MapDocument::meshReady, &window, applyCamera);
  }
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
  const bool live = cli.isSet(camera) || cli.isSet(lidar);
  if (live) {
    thermomap::gui::LiveSensorsUi* ui = window.liveSensors();
    QObject::connect(ui->controller(), &thermomap::gui::LiveController::connected, &window,
                     [&window, &cli, &record, &run_live, &shot, grabLater, ui] {
                       if (cli.isSet(record)) {
                         const QString dir = cli.value(record);
                         ui->setRecordFolderChooser([dir] { return dir; });
                         ui->recordAction()->trigger();
                       }
                       if (cli.isSet(run_live)) ui->runLive();
                       if (cli.isSet(shot)) grabLater();
                     });
    QObject::connect(ui->controller(), &thermomap::gui::LiveController::connectFailed, &window, [](const QString& m) {
      qWarning("cannot connect the sensors: %s", qPrintable(m));
    });
    thermomap::gui::LiveConnection c;
    c.camera = cli.value(camera).toStdString();
    c.lidar = cli.value(lidar).toStdString();
    c.lidar_position_port = cli.value(lidar_pos).toInt();
    c.calibration = cli.value(calibration).toStdString();
    QTimer::singleShot(300, &window, [ui, c] { ui->connectWith(c); });
  } else if (cli.isSet(run)) {
    QObject::connect(window.document(), &thermomap::gui::SessionDocument::opened, &window, [&window] {
      QTimer::singleShot(500, &window, [&window] { window.startRun(); });
    });
    if (cli.isSet(shot))
      QObject::connect(window.runController(), &thermomap::gui::RunController::started, &window, grabLater);
  } else if (cli.isSet(anomalies)) {
    thermomap::gui::AnomaliesDock* dock = window.anomaliesDock();
    QObject::connect(window.mapDocument(), &thermomap::gui::MapDocument::opened, dock,
                     [dock] { QTimer::singleShot(300, dock, [dock] { dock->detect(); }); });
    QObject::connect(dock, &thermomap::gui::AnomaliesDock::detected, &window, [&cli, &shot, dock, grabLater](bool ok) {
      if (!ok) {
        qWarning("anomaly detection failed: %s", qPrintable(dock->statusText()));
      } else if (dock->rowCount() > 0) {
        dock->raise();
        dock->table()->sortItems(3, Qt::DescendingOrder);  // dT peak, strongest first
        dock->selectRow(0);
      }
      if (cli.isSet(shot)) grabLater();
    });
  } else if (cli.isSet(shot) && cli.isSet(map_mesh)) {
    QObject::connect(window.mapDocument(), &thermomap::gui::MapDocument::meshReady, &window, grabLater);
    QObject::connect(window.mapDocument(), &thermomap::gui::MapDocument::failed, &window, [](const QString& p, const QString& m) {
      qCritical("cannot mesh %s: %s", qPrintable(p), qPrintable(m));
      QApplication::exit(1);
    });
  } else if (cli.isSet(shot)) {
    grabLater();
  }
  if (!cli.positionalArguments().isEmpty()) window.openPath(cli.positionalArguments().first());
  return app.exec();
}
