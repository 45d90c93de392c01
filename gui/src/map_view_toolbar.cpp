// The map view's own toolbar (camera presets, fly mode, point size, eye-dome lighting, the section slab) and
// the hover readout timer. No VTK here: everything goes through MapView's public API.
#include <QAction>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSlider>
#include <QSpinBox>
#include <QToolBar>
#include <QVBoxLayout>

#include "map_view_impl.h"

namespace thermomap::gui {

namespace {
double pathLength(const std::vector<Eigen::Vector3d>& p) {
  double s = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) s += (p[i + 1] - p[i]).norm();
  return s;
}
}  // namespace

void MapView::initInspection() {
  d_->hoverTimer.setObjectName("MapViewHoverTimer");
  d_->hoverTimer.setSingleShot(true);
  connect(&d_->hoverTimer, &QTimer::timeout, this, &MapView::hoverPick);

  auto* tb = new QToolBar(this);
  tb->setObjectName("MapViewToolbar");
  tb->setIconSize(QSize(16, 16));
  tb->setToolButtonStyle(Qt::ToolButtonTextOnly);
  auto preset = [this, tb](const QString& name, const QString& text, const QString& tip, CameraPreset p) {
    QAction* a = tb->addAction(text, this, [this, p] { setCameraPreset(p); });
    a->setObjectName(name);
    a->setToolTip(tip);
  };
  preset("mapTopView", tr("Top"), tr("Look down on the map"), CameraPreset::Top);
  preset("mapFrontView", tr("Front"), tr("Look along the direction of travel at the start"), CameraPreset::Front);
  preset("mapSideView", tr("Side"), tr("Look from the side"), CameraPreset::Side);
  preset("mapFitAll", tr("Fit"), tr("Frame the whole map from the current direction"), CameraPreset::FitAll);
  tb->addSeparator();
  QAction* fly = tb->addAction(tr("Fly"));
  fly->setObjectName("mapFlyMode");
  fly->setCheckable(true);
  fly->setToolTip(tr("Walk through corridors and tunnels: drag turns the view, the wheel and W/S/A/D/Q/E walk"));
  connect(fly, &QAction::toggled, this, &MapView::setFlyMode);
  QAction* edl = tb->addAction(tr("EDL"));
  edl->setObjectName("mapEyeDome");
  edl->setCheckable(true);
  edl->setToolTip(tr("Eye-dome lighting: shade the cloud's depth edges so points read as surfaces"));
  connect(edl, &QAction::toggled, this, &MapView::setEyeDomeLighting);
  auto* size = new QSpinBox(tb);
  size->setObjectName("mapPointSize");
  size->setRange(1, 10);
  size->setValue(2);
  size->setPrefix(tr("pt "));
  size->setToolTip(tr("Point size in pixels"));
  connect(size, qOverload<int>(&QSpinBox::valueChanged), this, &MapView::setPointSize);
  tb->addWidget(size);
  tb->addSeparator();

  QAction* sec = tb->addAction(tr("Section"));
  sec->setObjectName("mapSection");
  sec->setCheckable(true);
  sec->setToolTip(tr("Show only a slab across the rig path (inside a tunnel, a cut through a building); the "
                     "colour range follows the visible points"));
  auto* along = new QSlider(Qt::Horizontal, tb);
  along->setObjectName("mapSectionAlong");
  along->setRange(0, 1000);
  along->setValue(500);
  along->setMaximumWidth(120);
  along->setToolTip(tr("Where along the path"));
  auto* thick = new QDoubleSpinBox(tb);
  thick->setObjectName("mapSectionThickness");
  thick->setRange(0.1, 100.0);
  thick->setValue(2.0);
  thick->setSuffix(tr(" m"));
  thick->setToolTip(tr("Slab thickness along the path"));
  tb->addWidget(along);
  tb->addWidget(thick);
  auto apply = [this, sec, along, thick] {
    if (!sec->isChecked()) {
      if (section()) setSection(std::nullopt);
      return;
    }
    const auto& path = d_->qTrajectory;
    setSection(SectionBox::acrossPath(path, pathLength(path) * along->value() / 1000.0, thick->value()));
  };
  connect(sec, &QAction::toggled, this, apply);
  connect(along, &QSlider::valueChanged, this, apply);
  connect(thick, qOverload<double>(&QDoubleSpinBox::valueChanged), this, apply);

  static_cast<QVBoxLayout*>(layout())->insertWidget(0, tb);
}

}  // namespace thermomap::gui
