#pragma once
// A small line plot (QPainter, no chart library): a line tool's temperature profile against the distance
// along it, with axes, ticks in deg C and pixels, and gaps where a sample has no temperature.
#include <QString>
#include <QWidget>
#include <vector>

namespace thermomap::gui {

class ProfilePlot : public QWidget {
  Q_OBJECT
 public:
  explicit ProfilePlot(QWidget* parent = nullptr);
  // x: distance in pixels, y: deg C (NaN: a gap). Empty clears the plot.
  void setProfile(std::vector<double> x, std::vector<double> y_c, const QString& title);
  void clear() { setProfile({}, {}, {}); }
  const std::vector<double>& xs() const { return x_; }
  const std::vector<double>& ys() const { return y_; }
  const QString& title() const { return title_; }
  QSize sizeHint() const override { return {320, 160}; }
  QSize minimumSizeHint() const override { return {160, 90}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::vector<double> x_, y_;
  QString title_;
};

}  // namespace thermomap::gui
