#pragma once
// The wizard's drawing widgets (GUI thread, paint only): an image with overlays in image coordinates, the
// coverage heat map, the per-view RMS bar chart (click selects a view), the condition gauge and the LiDAR
// board-point plot of one pose.
#include <QColor>
#include <QImage>
#include <QPolygonF>
#include <QString>
#include <QWidget>
#include <vector>

#include "thermomap/calib/chessboard.h"
#include "thermomap/calib/guidance.h"

namespace thermomap::gui {

// A grey 8-bit image of a raw frame (1..99 % stretch), made on a worker.
QImage calibGrayImage(const GrayImage& image);

// An image scaled to fit (aspect kept) with overlays given in image pixels.
class ImageCanvas : public QWidget {
  Q_OBJECT
 public:
  struct Points {
    std::vector<QPointF> pts;
    QColor colour;
    double radius_px = 2.5;  // screen pixels
  };
  struct Lines {
    std::vector<QLineF> lines;
    QColor colour;
    double width = 1.5;
  };
  struct Polygon {
    QPolygonF poly;
    QColor colour;
    bool dashed = false;
  };
  explicit ImageCanvas(QWidget* parent = nullptr);
  void setImage(const QImage& image);
  void setOverlays(std::vector<Points> points, std::vector<Lines> lines, std::vector<Polygon> polygons);
  void setCaption(const QString& text);
  void setHeatMap(const CoverageGrid* grid);  // drawn translucent over the image (null: none)
  const QImage& image() const { return image_; }
  QSize sizeHint() const override { return {480, 384}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QImage image_;
  std::vector<Points> points_;
  std::vector<Lines> lines_;
  std::vector<Polygon> polygons_;
  QString caption_;
  CoverageGrid heat_;
  bool show_heat_ = false;
};

// Heat map of kept corners over the image (cells coloured by count, empty cells dark).
class HeatMapWidget : public QWidget {
  Q_OBJECT
 public:
  explicit HeatMapWidget(QWidget* parent = nullptr);
  void setGrid(const CoverageGrid& g);
  QSize sizeHint() const override { return {200, 150}; }
  static QImage render(const CoverageGrid& g, QSize size);

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  CoverageGrid grid_;
};

// Per-view RMS bars: used (blue), removed as outliers (red), dropped by hand (grey); the selected one outlined.
class RmsBarChart : public QWidget {
  Q_OBJECT
 public:
  enum class State { Used, Outlier, Dropped };
  explicit RmsBarChart(QWidget* parent = nullptr);
  void setBars(std::vector<double> rms, std::vector<State> states, double overall_rms);
  void setSelected(int i);
  int selected() const { return selected_; }
  int count() const { return int(rms_.size()); }
  QRectF barRect(int i) const;  // widget coordinates (tests click there)
  QSize sizeHint() const override { return {480, 160}; }
  static QImage render(const std::vector<double>& rms, const std::vector<State>& states, double overall, QSize size);

 signals:
  void clicked(int view);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;

 private:
  std::vector<double> rms_;
  std::vector<State> states_;
  double overall_ = 0;
  int selected_ = -1;
};

// The normal-matrix condition number on a log scale: green below warn, amber to fail, red beyond.
class ConditionGauge : public QWidget {
  Q_OBJECT
 public:
  explicit ConditionGauge(QWidget* parent = nullptr);
  void setCondition(double condition, double warn, double fail);
  QSize sizeHint() const override { return {300, 40}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  double c_ = 0, warn_ = 8, fail_ = 40;
};

// The LiDAR board points of one pose in the board plane (u, v in metres, coloured by ring) with the plate.
class PlanePointsView : public QWidget {
  Q_OBJECT
 public:
  explicit PlanePointsView(QWidget* parent = nullptr);
  // points: (u, v, ring, residual_m) in the board frame.
  void setPoints(std::vector<std::array<double, 4>> points, double plate_w, double plate_h, const QString& caption);
  QSize sizeHint() const override { return {300, 220}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::vector<std::array<double, 4>> pts_;
  double w_ = 1, h_ = 1;
  QString caption_;
};

}  // namespace thermomap::gui
