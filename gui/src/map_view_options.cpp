#include "thermomap/gui/map_view_options.h"

#include <QStringList>
#include <cmath>

#include "thermomap/gui/map_view.h"

namespace thermomap::gui {

std::optional<Isotherm> parseIsothermSpec(const QString& spec, QString* error) {
  const QStringList f = spec.split(':');
  Isotherm iso;
  const auto mode = isothermModeFromName(f[0].toStdString());
  if (!mode) {
    *error = QStringLiteral("--isotherm %1: the mode '%2' is not off, above, below or between").arg(spec, f[0]);
    return std::nullopt;
  }
  iso.mode = *mode;
  const int want = iso.mode == IsothermMode::Off ? 1 : iso.mode == IsothermMode::Between ? 3 : 2;
  if (f.size() != want) {
    *error = QStringLiteral("--isotherm %1: %2 wants %3 value(s) in degrees Celsius").arg(spec, f[0]).arg(want - 1);
    return std::nullopt;
  }
  std::vector<double> v;
  for (int i = 1; i < f.size(); ++i) {
    bool ok = false;
    v.push_back(f[i].toDouble(&ok) + kZeroCelsiusK);
    if (!ok) {
      *error = QStringLiteral("--isotherm %1: '%2' is not a temperature").arg(spec, f[i]);
      return std::nullopt;
    }
  }
  if (iso.mode == IsothermMode::Above) iso.lo_k = v[0];
  if (iso.mode == IsothermMode::Below) iso.hi_k = v[0];
  if (iso.mode == IsothermMode::Between) {
    iso.lo_k = std::min(v[0], v[1]);
    iso.hi_k = std::max(v[0], v[1]);
  }
  return iso;
}

bool applyMapCameraSpec(MapView* view, const QString& spec, const std::vector<SE3>& keyframes, QString* error) {
  const QStringList f = spec.split(':');
  using P = MapView::CameraPreset;
  if (f.size() == 1) {
    const QString& s = f[0];
    if (s == "top") view->setCameraPreset(P::Top);
    else if (s == "front") view->setCameraPreset(P::Front);
    else if (s == "side") view->setCameraPreset(P::Side);
    else if (s == "fit") view->setCameraPreset(P::FitAll);
    else if (s == "follow") view->setCameraPreset(P::FollowRig);
    else {
      *error = QStringLiteral("--map-camera %1: not top, front, side, fit, follow or keyframe:N[:BACK_M]").arg(spec);
      return false;
    }
    return true;
  }
  bool ok = f[0] == "keyframe" && f.size() <= 4;
  const int n = ok ? f[1].toInt(&ok) : -1;
  double back = 2.0, yaw_deg = 0.0;
  if (ok && f.size() >= 3) back = f[2].toDouble(&ok);
  if (ok && f.size() == 4) yaw_deg = f[3].toDouble(&ok);
  if (!ok || n < 0 || n >= int(keyframes.size())) {
    *error = QStringLiteral("--map-camera %1: want keyframe:N[:BACK_M[:YAW_DEG]] with N in 0..%2").arg(spec).arg(int(keyframes.size()) - 1);
    return false;
  }
  const SE3& T = keyframes[std::size_t(n)];  // camera frame: x right, y down, z forward
  const double a = yaw_deg * 3.14159265358979 / 180.0;
  const Vec3 d(std::sin(a), 0.0, std::cos(a));  // the look direction, turned right by yaw about the camera's up
  view->setCameraPose(T * (-back * d + Vec3(0, -0.2 * back, 0)), T * (8.0 * d), -(T.rotation() * Vec3::UnitY()));
  return true;
}

}  // namespace thermomap::gui
