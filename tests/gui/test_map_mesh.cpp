// The textured TSDF mesh in the map view: a store written by `thermomap-cli run` on a short simulated corridor
// opens, View > Textured mesh builds the mesh and its thermal atlas on a worker and the map view shows it;
// the rendered image (read back from the render window) holds surfaces in the palette's colours, many more
// pixels than the point cloud alone covers; the palette follows the thermal panel's choice.
#include <QComboBox>
#include <QProcess>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "cli_map_util.h"
#include "gui_test_main.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/texture_atlas.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {

// Sampled pixels (every 2nd row and column, left of the colour bar): in the colormap's table (within a few levels of an entry; greys
// excluded), and not background (the view's grey-blue gradient, blue above red).
struct Pixels {
  int palette = 0, surface = 0;
};
Pixels countPixels(const QImage& img, Colormap cm) {
  const auto& table = colormapTable(cm);
  Pixels n;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width() * 4 / 5; x += 2) {  // the colour bar stands in the right fifth
      const QRgb p = img.pixel(x, y);
      const int r = qRed(p), g = qGreen(p), b = qBlue(p);
      const bool background = r < 64 && g < 68 && b < 76 && b >= r + 5;
      if (!background) ++n.surface;
      if (std::abs(r - g) < 12 && std::abs(g - b) < 12) continue;  // greys: background, "no temperature"
      for (const Rgb8& c : table)
        if (std::abs(r - c.r) <= 6 && std::abs(g - c.g) <= 6 && std::abs(b - c.b) <= 6) {
          ++n.palette;
          break;
        }
    }
  return n;
}

}  // namespace

class TestMapMesh : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;

 private slots:
  void texturedMeshIsShownInThePalette() {
    const QString session = tmp_.filePath("session"), result = tmp_.filePath("result");
    const QString sim_failed = testing::simulateCorridorAndRun(session, result);
    QVERIFY2(sim_failed.isEmpty(), qPrintable(sim_failed));

    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.mapDocument(), &MapDocument::opened);
    w.openPath(result + "/map.tmdb");
    QVERIFY(QTest::qWaitFor([&] { return opened.count() == 1; }, 60000));
    w.thermalPanel()->paletteBox()->setCurrentText("iron");
    MapView* v = w.mapView();
    QVERIFY(w.actions().showMesh->isEnabled());
    const Pixels cloud_only = countPixels(v->grabImage(), Colormap::Iron);
    v->setDisplayCloud(nullptr);  // trajectory, keyframes and colour bar only
    const Pixels empty = countPixels(v->grabImage(), Colormap::Iron);

    QSignalSpy ready(w.mapDocument(), &MapDocument::meshReady);
    QSignalSpy failed(w.mapDocument(), &MapDocument::failed);
    w.actions().showMesh->setChecked(true);
    QVERIFY(QTest::qWaitFor([&] { return ready.count() + failed.count() > 0; }, 240000));
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.first().at(1).toString()));
    const TexturedMeshPtr mesh = ready.first().first().value<TexturedMeshPtr>();
    QVERIFY(mesh && mesh->triangles.size() > 100);
    QCOMPARE(v->meshTriangleCount(), mesh->triangles.size());
    std::size_t finite = 0;
    for (float t : mesh->atlas_k) finite += std::isfinite(t);
    QVERIFY(finite > mesh->atlas_k.size() / 10);  // the atlas holds temperatures

    const QImage shot = v->grabImage();
    if (qEnvironmentVariableIsSet("TM_SHOT")) shot.save(qEnvironmentVariable("TM_SHOT"));
    const Pixels with_mesh = countPixels(shot, Colormap::Iron);
    qInfo("sampled pixels of %d (not background / in the palette): cloud %d / %d; no cloud %d / %d; textured mesh %d / %d",
          (shot.width() * 2 / 5) * (shot.height() / 2), cloud_only.surface, cloud_only.palette, empty.surface, empty.palette,
          with_mesh.surface, with_mesh.palette);
    // The mesh covers the map's surfaces, in the palette where the camera saw it (the rest in the "no
    // temperature" grey).
    QVERIFY2(with_mesh.surface > empty.surface + 1000, qPrintable(QStringLiteral("%1 vs %2").arg(with_mesh.surface).arg(empty.surface)));
    QVERIFY2(with_mesh.palette > empty.palette + 150, qPrintable(QStringLiteral("%1 vs %2").arg(with_mesh.palette).arg(empty.palette)));

    // Another palette recolours the atlas: turbo's colours now.
    w.thermalPanel()->paletteBox()->setCurrentText("turbo");
    const Pixels turbo = countPixels(v->grabImage(), Colormap::Turbo);
    QVERIFY2(turbo.palette > with_mesh.palette / 2, qPrintable(QStringLiteral("%1 vs %2").arg(turbo.palette).arg(with_mesh.palette)));

    // Off: the cloud again.
    w.actions().showMesh->setChecked(false);
    QCOMPARE(v->meshTriangleCount(), std::size_t(0));
  }
};

THERMOMAP_GUI_TEST_MAIN(TestMapMesh)
#include "test_map_mesh.moc"
