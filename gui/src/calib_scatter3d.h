#pragma once
// The extrinsics page's 3D view of one pose: the LiDAR board points in the LiDAR frame, coloured by their
// distance to the plane fitted to them, with that plane drawn as the plate (its outline from the camera's
// board pose, put on the LiDAR plane) and the LiDAR's axes. QPainter, orthographic; drag to turn it.
#include <QPoint>
#include <QString>
#include <QWidget>
#include <array>
#include <vector>

namespace thermomap::gui {

class BoardScatter3D : public QWidget {
  Q_OBJECT
 public:
  explicit BoardScatter3D(QWidget* parent = nullptr);
  // points: LiDAR frame (m); plane: normal (unit) and d with n.p + d = 0; plate: 4 corners (LiDAR frame).
  void setScene(std::vector<std::array<double, 3>> points, std::array<double, 4> plane,
                std::vector<std::array<double, 3>> plate, const QString& caption);
  std::size_t pointCount() const { return pts_.size(); }
  QSize sizeHint() const override { return {300, 240}; }

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;

 private:
  std::vector<std::array<double, 3>> pts_, plate_;
  std::array<double, 4> plane_{0, 0, 1, 0};
  QString caption_;
  double azimuth_deg_ = -60, elevation_deg_ = 25;
  QPoint drag_;
  bool turned_ = false;
};

}  // namespace thermomap::gui
