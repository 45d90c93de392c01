// Intrinsics result: RMS, fx fy cx cy and the distortion with their 1-sigma; the per-view RMS bar chart (a
// click shows the view with its residual vectors, scaled); outliers removed automatically with Undo; a view
// dropped by hand and re-solved; an undistorted preview. The solve is the CLI's: calibrateIntrinsics() with
// the same options, on a worker, with Cancel.
#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPointer>
#include <QPushButton>
#include <QVBoxLayout>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "calib_pages.h"

namespace thermomap::gui {

namespace {
constexpr double kArrowScale = 20.0;

QString viewName(const CalibState& st, std::size_t i) {
  const BoardView& v = st.views[i];
  if (st.kind == CalibSourceKind::Folder && v.frame_index < st.files.size())
    return QString::fromStdString(std::filesystem::path(st.files[v.frame_index]).filename().string());
  return QObject::tr("frame %1").arg(v.frame_index);
}
}  // namespace

CalibIntrinsicsPage::CalibIntrinsicsPage(QWidget* parent) : QWizardPage(parent), job_(this), preview_job_(this) {
  setObjectName("CalibIntrinsicsPage");
  setTitle(tr("Intrinsics: result"));
  setSubTitle(tr("Click a bar to see that view with its residuals; drop views that are wrong and re-solve."));
  auto* lay = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  result_ = new QLabel(this);
  result_->setObjectName("IntrinsicsResult");
  result_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  result_->setStyleSheet("font-family: monospace;");
  top->addWidget(result_, 1);
  auto* buttons = new QVBoxLayout;
  auto_ = new QCheckBox(tr("Remove outlier views automatically"), this);
  auto_->setObjectName("AutoOutliers");
  auto_->setChecked(true);
  drop_ = new QPushButton(tr("Drop selected view and re-solve"), this);
  drop_->setObjectName("DropView");
  undo_ = new QPushButton(tr("Undo"), this);
  undo_->setObjectName("UndoIntrinsics");
  cancel_ = new QPushButton(tr("Cancel solve"), this);
  cancel_->setObjectName("CancelWork");
  undistort_ = new QCheckBox(tr("Undistorted preview"), this);
  undistort_->setObjectName("UndistortPreview");
  for (QWidget* w : std::initializer_list<QWidget*>{auto_, drop_, undo_, cancel_, undistort_}) buttons->addWidget(w);
  buttons->addStretch(1);
  top->addLayout(buttons);
  lay->addLayout(top);
  outliers_ = new QLabel(this);
  outliers_->setObjectName("OutlierNote");
  outliers_->setWordWrap(true);
  lay->addWidget(outliers_);
  chart_ = new RmsBarChart(this);
  chart_->setObjectName("ViewRmsChart");
  lay->addWidget(chart_);
  residuals_ = new ImageCanvas(this);
  residuals_->setObjectName("ResidualView");
  lay->addWidget(residuals_, 1);
  arrow_scale_ = new QLabel(tr("Residual vectors drawn %1x longer (red: detected -> reprojected).").arg(kArrowScale), this);
  lay->addWidget(arrow_scale_);
  status_ = new QLabel(this);
  status_->setObjectName("IntrinsicsStatus");
  status_->setWordWrap(true);
  lay->addWidget(status_);

  connect(chart_, &RmsBarChart::clicked, this, &CalibIntrinsicsPage::showView);
  connect(drop_, &QPushButton::clicked, this, &CalibIntrinsicsPage::dropSelected);
  connect(undo_, &QPushButton::clicked, this, &CalibIntrinsicsPage::undo);
  connect(auto_, &QCheckBox::toggled, this, &CalibIntrinsicsPage::setAuto);
  connect(cancel_, &QPushButton::clicked, this, [this] {
    job_.cancel();
    status_->setText(tr("Solve cancelled: nothing changed."));
    cancel_->setEnabled(false);
    emit completeChanged();
    emit calibWizard(this)->workFinished(CalibWizard::kIntrinsicsPage, false, status_->text());
  });
  connect(undistort_, &QCheckBox::toggled, this, [this] {
    if (shown_ >= 0) showView(shown_);
  });
}

void CalibIntrinsicsPage::initializePage() {
  settings_ = {};
  history_.clear();
  auto_->blockSignals(true);
  auto_->setChecked(true);
  auto_->blockSignals(false);
  shown_ = -1;
  solve();
}

void CalibIntrinsicsPage::cleanupPage() {
  job_.cancel();
  preview_job_.cancel();
  calibState(this).intrinsics.reset();
}

bool CalibIntrinsicsPage::isComplete() const {
  return !job_.busy() && static_cast<const CalibWizard*>(wizard())->state().intrinsics.has_value();
}

int CalibIntrinsicsPage::nextId() const {
  const CalibState& st = static_cast<const CalibWizard*>(wizard())->state();
  return st.kind == CalibSourceKind::Session ? CalibWizard::kExtrinsicsPage : CalibWizard::kSavePage;
}

void CalibIntrinsicsPage::solve() {
  CalibState& st = calibState(this);
  std::vector<std::size_t> inputs;
  std::vector<BoardView> views;
  for (std::size_t i = 0; i < st.views.size(); ++i)
    if (!settings_.dropped.count(i)) {
      inputs.push_back(i);
      views.push_back(st.views[i]);
    }
  std::vector<std::pair<std::size_t, BoardView>> dropped;
  for (std::size_t i : settings_.dropped) dropped.emplace_back(i, st.views[i]);
  IntrinsicsOptions io;
  io.max_outlier_rounds = settings_.auto_outliers ? io.max_outlier_rounds : 0;
  const BoardSpec board = st.board;
  const int w = st.width, h = st.height;
  error_ = false;
  status_->setStyleSheet(QString());
  status_->setText(tr("Solving with %1 views...").arg(views.size()));
  cancel_->setEnabled(true);
  drop_->setEnabled(false);
  undo_->setEnabled(false);
  QPointer<CalibIntrinsicsPage> self(this);
  job_.start(
      [=](const CalibJob::Token&) -> CalibJob::Continuation {
        const IntrinsicsResult r = calibrateIntrinsics(views, board, w, h, io);
        // The dropped views measured against the new model (their PnP residual), for the chart.
        std::vector<std::tuple<std::size_t, double, std::optional<SE3>>> extra;
        for (const auto& [i, v] : dropped) {
          SE3 T;
          double rms = 0;
          if (boardPoseFromCorners(v.corners, board, r.camera, T, &rms)) extra.emplace_back(i, rms, T);
          else extra.emplace_back(i, 0.0, std::nullopt);
        }
        return [self, r, inputs, extra] {
          if (!self) return;
          self->rms_.assign(calibState(self).views.size(), 0.0);
          self->poses_.assign(calibState(self).views.size(), std::nullopt);
          for (const auto& [i, rms, T] : extra) {
            self->rms_[i] = rms;
            self->poses_[i] = T;
          }
          self->solved(r, inputs);
        };
      },
      [self](const QString& msg) {
        if (!self) return;
        self->error_ = true;
        calibState(self).intrinsics.reset();
        self->status_->setText(tr("Cannot solve: %1").arg(msg));
        self->status_->setStyleSheet("color: #b00;");
        self->cancel_->setEnabled(false);
        self->undo_->setEnabled(!self->history_.empty());
        emit self->completeChanged();
        emit calibWizard(self)->workFinished(CalibWizard::kIntrinsicsPage, false, msg);
      });
  emit completeChanged();
}

void CalibIntrinsicsPage::solved(const IntrinsicsResult& r, const std::vector<std::size_t>& inputs) {
  CalibState& st = calibState(this);
  st.intrinsics = r;
  st.intrinsics_inputs = inputs;
  std::vector<RmsBarChart::State> states(st.views.size(), RmsBarChart::State::Dropped);
  for (std::size_t j = 0; j < inputs.size(); ++j) {
    rms_[inputs[j]] = r.view_rms_px[j];
    poses_[inputs[j]] = r.T_cam_board[j];
    states[inputs[j]] = RmsBarChart::State::Used;
  }
  QStringList removed;
  for (std::size_t j : r.rejected) {
    states[inputs[j]] = RmsBarChart::State::Outlier;
    removed << tr("%1 (%2 px)").arg(viewName(st, inputs[j])).arg(r.view_rms_px[j], 0, 'f', 2);
  }
  chart_->setBars(rms_, states, r.rms_px);
  const auto& c = r.camera;
  auto sd = [&](std::size_t k) { return k < r.std_dist.size() ? r.std_dist[k] : 0.0; };
  result_->setText(tr("views used %1 of %2   reprojection RMS %3 px\n"
                      "fx %4 +- %5   fy %6 +- %7\ncx %8 +- %9   cy %10 +- %11\n"
                      "k1 %12 +- %13   k2 %14 +- %15\np1 %16 +- %17   p2 %18 +- %19   k3 %20")
                       .arg(r.used.size())
                       .arg(st.views.size())
                       .arg(r.rms_px, 0, 'f', 3)
                       .arg(c.fx, 0, 'f', 2).arg(r.std_fx, 0, 'f', 2)
                       .arg(c.fy, 0, 'f', 2).arg(r.std_fy, 0, 'f', 2)
                       .arg(c.cx, 0, 'f', 2).arg(r.std_cx, 0, 'f', 2)
                       .arg(c.cy, 0, 'f', 2).arg(r.std_cy, 0, 'f', 2)
                       .arg(c.k1, 0, 'f', 5).arg(sd(0), 0, 'f', 5)
                       .arg(c.k2, 0, 'f', 5).arg(sd(1), 0, 'f', 5)
                       .arg(c.p1, 0, 'f', 5).arg(sd(2), 0, 'f', 5)
                       .arg(c.p2, 0, 'f', 5).arg(sd(3), 0, 'f', 5)
                       .arg(c.k3, 0, 'f', 5));
  QString note;
  if (!removed.isEmpty())
    note = tr("Removed automatically as outliers (RMS above max(1 px, 3 x median)): %1. Undo restores them.")
               .arg(removed.join(", "));
  if (!settings_.dropped.empty()) {
    QStringList d;
    for (std::size_t i : settings_.dropped) d << viewName(st, i);
    note += (note.isEmpty() ? "" : " ") + tr("Dropped by hand: %1.").arg(d.join(", "));
  }
  outliers_->setText(note);
  cancel_->setEnabled(false);
  drop_->setEnabled(true);
  undo_->setEnabled(!history_.empty() || (settings_.auto_outliers && !r.rejected.empty()));
  status_->setText(tr("Solved: %1 views, RMS %2 px.").arg(r.used.size()).arg(r.rms_px, 0, 'f', 3));
  showView(shown_ >= 0 && shown_ < int(st.views.size()) ? shown_ : (r.rejected.empty() ? 0 : int(inputs[r.rejected[0]])));
  emit completeChanged();
  emit calibWizard(this)->workFinished(CalibWizard::kIntrinsicsPage, true, status_->text());
}

void CalibIntrinsicsPage::showView(int i) {
  const CalibState& st = calibState(this);
  if (i < 0 || i >= int(st.views.size()) || !st.intrinsics) return;
  shown_ = i;
  chart_->setSelected(i);
  const PinholeRadTan cam = st.intrinsics->camera;
  const QImage img = std::size_t(i) < st.view_images.size() ? st.view_images[std::size_t(i)] : QImage();
  const BoardView& v = st.views[std::size_t(i)];
  ImageCanvas::Points det{{}, QColor(255, 210, 0), 2.0};
  ImageCanvas::Lines res{{}, QColor(255, 40, 40), 1.6};
  const auto obj = st.board.objectPoints();
  for (std::size_t k = 0; k < v.corners.size(); ++k) {
    const QPointF d(v.corners[k].x(), v.corners[k].y());
    det.pts.push_back(d);
    if (poses_[std::size_t(i)]) {
      if (auto p = cam.project(*poses_[std::size_t(i)] * obj[k]))
        res.lines.emplace_back(d, d + kArrowScale * (QPointF(p->x(), p->y()) - d));
    }
  }
  residuals_->setCaption(tr("%1: RMS %2 px").arg(viewName(st, std::size_t(i))).arg(rms_[std::size_t(i)], 0, 'f', 3));
  if (!undistort_->isChecked()) {
    residuals_->setImage(img.convertToFormat(QImage::Format_RGB32));
    residuals_->setOverlays({det}, {res}, {});
    return;
  }
  // Undistorted preview: remapped on a worker through the model's undistortion maps.
  residuals_->setOverlays({}, {}, {});
  QPointer<CalibIntrinsicsPage> self(this);
  preview_job_.start(
      [cam, img, self](const CalibJob::Token&) -> CalibJob::Continuation {
        std::vector<float> mx, my;
        cam.undistortMaps(mx, my);
        const QImage src = img.convertToFormat(QImage::Format_Grayscale8);
        QImage out(src.size(), QImage::Format_Grayscale8);
        for (int y = 0; y < out.height(); ++y) {
          uchar* row = out.scanLine(y);
          for (int x = 0; x < out.width(); ++x) {
            const std::size_t k = std::size_t(y) * out.width() + x;
            const float sx = k < mx.size() ? mx[k] : -1, sy = k < my.size() ? my[k] : -1;
            const int x0 = int(std::floor(sx)), y0 = int(std::floor(sy));
            if (x0 < 0 || y0 < 0 || x0 + 1 >= src.width() || y0 + 1 >= src.height()) {
              row[x] = 0;
              continue;
            }
            const float fx = sx - x0, fy = sy - y0;
            const uchar* r0 = src.constScanLine(y0);
            const uchar* r1 = src.constScanLine(y0 + 1);
            row[x] = uchar(std::lround((1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
                                       fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1])));
          }
        }
        const QImage rgb = out.convertToFormat(QImage::Format_RGB32);
        return [self, rgb] {
          if (self) self->residuals_->setImage(rgb);
        };
      },
      [](const QString&) {});
}

void CalibIntrinsicsPage::dropSelected() {
  const int i = chart_->selected();
  if (i < 0 || job_.busy()) return;
  history_.push_back(settings_);
  if (settings_.dropped.count(std::size_t(i))) settings_.dropped.erase(std::size_t(i));  // a second drop restores
  else settings_.dropped.insert(std::size_t(i));
  solve();
}

void CalibIntrinsicsPage::undo() {
  if (job_.busy()) return;
  if (!history_.empty()) {
    settings_ = history_.back();
    history_.pop_back();
  } else if (settings_.auto_outliers) {
    settings_.auto_outliers = false;  // undo the automatic removal: every view back in
  } else {
    return;
  }
  auto_->blockSignals(true);
  auto_->setChecked(settings_.auto_outliers);
  auto_->blockSignals(false);
  solve();
}

void CalibIntrinsicsPage::setAuto(bool on) {
  if (job_.busy()) return;
  history_.push_back(settings_);
  settings_.auto_outliers = on;
  solve();
}

}  // namespace thermomap::gui
