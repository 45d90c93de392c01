#pragma once
// Pieces of the map view (private to gui/src, included by map_view.cpp only): the render thread, the canvas that
// paints its images, mouse input, the line layers (trajectory, keyframes, loops, rig) and colour tables.
#include <QElapsedTimer>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QWidget>
#include <algorithm>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkImageData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>
#include <cstring>
#include <QImage>

#include "thermomap/geometry/se3.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui::mapview {

constexpr double kFrustumDepthM = 0.4;

// The OpenGL renderer, asked once through a throwaway Qt context (VTK's own report needs its context
// current and initialised). Software OpenGL (llvmpipe, softpipe, swrast) keeps the small point budgets; a
// hardware renderer raises them. Unknown: software.
inline bool detectSoftwareGl() {
  static const bool software = [] {
    QOffscreenSurface surface;
    surface.create();
    QOpenGLContext ctx;
    if (!ctx.create() || !ctx.makeCurrent(&surface)) return true;
    const auto* r = reinterpret_cast<const char*>(ctx.functions()->glGetString(GL_RENDERER));
    const std::string renderer = r ? r : "";
    ctx.doneCurrent();
    const bool sw = renderer.empty() || renderer.find("llvmpipe") != std::string::npos ||
                    renderer.find("softpipe") != std::string::npos || renderer.find("swrast") != std::string::npos ||
                    renderer.find("Software") != std::string::npos;
    if (!sw && !qEnvironmentVariableIsSet("THERMOMAP_SOFTWARE_GL_BUDGETS")) setPointBudgets(kHardwareGlBudgets);
    return sw;
  }();
  return software;
}
constexpr qint64 kStreamRenderIntervalMs = 250;  // while a run streams: at most 4 map renders per second

// The thread that owns every VTK object of a threaded map view: jobs run in the order posted.
class RenderThread {
 public:
  RenderThread() : thread_([this] { loop(); }) {}
  ~RenderThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void post(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
  }
  // Waits for the job (tests, benchmarks, screenshots, teardown only: the GUI never waits otherwise).
  void sync(const std::function<void()>& job) {
    std::promise<void> done;
    std::future<void> f = done.get_future();
    post([&] {
      job();
      done.set_value();
    });
    f.wait();
  }

 private:
  void loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;
};

// What a threaded map view shows: the last image its render thread made, painted as a raster image; the
// mouse goes to the render thread's interactor.
class MapCanvas : public QWidget {
 public:
  explicit MapCanvas(QWidget* parent) : QWidget(parent) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setFocusPolicy(Qt::StrongFocus);
  }
  QImage image;
  std::function<void(QEvent*)> input;
  std::function<void()> resized;

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    if (image.isNull()) {
      p.fillRect(rect(), QColor(28, 31, 36));
      return;
    }
    if (image.size() == size()) p.drawImage(0, 0, image);
    else p.drawImage(rect(), image);  // until the render at the new size arrives
    if (image.width() < width()) p.fillRect(image.width(), 0, width() - image.width(), height(), QColor(28, 31, 36));
  }
  void mousePressEvent(QMouseEvent* e) override { if (input) input(e); }
  void mouseReleaseEvent(QMouseEvent* e) override { if (input) input(e); }
  void mouseMoveEvent(QMouseEvent* e) override { if (input) input(e); }
  void wheelEvent(QWheelEvent* e) override { if (input) input(e); }
  void keyPressEvent(QKeyEvent* e) override {
    if (input) input(e);
    if (!e->isAccepted()) QWidget::keyPressEvent(e);
  }
  void leaveEvent(QEvent* e) override { if (input) input(e); }
  void resizeEvent(QResizeEvent* e) override {
    QWidget::resizeEvent(e);
    if (resized) resized();
  }
};

// A mouse event copied for the render thread.
struct MouseInput {
  QEvent::Type type = QEvent::None;
  int x = 0, y = 0;
  Qt::MouseButton button = Qt::NoButton;
  bool ctrl = false, shift = false;
  int wheel = 0;
};

inline void fillLookupTable(vtkLookupTable* lut, Colormap cm, const Rgb8& nan) {
  const ColormapTable& t = colormapTable(cm);
  lut->SetNumberOfTableValues(256);
  for (int i = 0; i < 256; ++i) lut->SetTableValue(i, t[i].r / 255.0, t[i].g / 255.0, t[i].b / 255.0, 1.0);
  lut->SetNanColor(nan.r / 255.0, nan.g / 255.0, nan.b / 255.0, 1.0);
  lut->SetUseBelowRangeColor(false);
  lut->SetUseAboveRangeColor(false);
  lut->Build();
}

struct LineLayer {
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;
  std::size_t points = 0;
  // Set by the GUI's per-frame updates; turned into VTK data only when a render happens (coalesced).
  std::optional<std::pair<std::vector<Eigen::Vector3d>, bool>> pending;

  void defer(std::vector<Eigen::Vector3d> pts, bool strip) {
    points = pts.size();
    pending.emplace(std::move(pts), strip);
  }
  void apply() {
    if (!pending) return;
    auto [pts, strip] = std::move(*pending);
    pending.reset();
    set(pts, strip);
  }

  void init(vtkRenderer* r, double red, double green, double blue, double width) {
    mapper->SetInputData(data);
    mapper->ScalarVisibilityOff();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(red, green, blue);
    actor->GetProperty()->SetLineWidth(float(width));
    actor->GetProperty()->LightingOff();
    actor->VisibilityOff();
    r->AddActor(actor);
  }
  // Segments given as consecutive point pairs, or a polyline when `strip`.
  void set(const std::vector<Eigen::Vector3d>& pts, bool strip) {
    vtkNew<vtkPoints> p;
    p->SetDataTypeToDouble();
    p->SetNumberOfPoints(vtkIdType(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) p->SetPoint(vtkIdType(i), pts[i].data());
    vtkNew<vtkCellArray> lines;
    if (strip && pts.size() >= 2) {
      lines->InsertNextCell(vtkIdType(pts.size()));
      for (std::size_t i = 0; i < pts.size(); ++i) lines->InsertCellPoint(vtkIdType(i));
    } else if (!strip) {
      for (std::size_t i = 0; i + 1 < pts.size(); i += 2) {
        const vtkIdType ids[2] = {vtkIdType(i), vtkIdType(i + 1)};
        lines->InsertNextCell(2, ids);
      }
    }
    data->SetPoints(p);
    data->SetLines(lines);
    data->Modified();
    actor->SetVisibility(!pts.empty());
  }
};

// The 8 edges of a camera frustum (apex + image-plane rectangle at kFrustumDepthM) as point pairs.
inline void appendFrustum(const SE3& T_world_cam, double scale, std::vector<Eigen::Vector3d>& out) {
  const double z = kFrustumDepthM * scale, x = 0.5 * z, y = 0.4 * z;
  const Eigen::Vector3d c = T_world_cam.translation();
  const Eigen::Vector3d k[4] = {T_world_cam * Eigen::Vector3d(-x, -y, z), T_world_cam * Eigen::Vector3d(x, -y, z),
                                T_world_cam * Eigen::Vector3d(x, y, z), T_world_cam * Eigen::Vector3d(-x, y, z)};
  for (int i = 0; i < 4; ++i) {
    out.push_back(c);
    out.push_back(k[i]);
    out.push_back(k[i]);
    out.push_back(k[(i + 1) % 4]);
  }
}

// Render side: the image of the window's last render (RGB32, top row first).
inline QImage readRenderWindow(vtkRenderWindow* window) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  if (dims[0] <= 0 || dims[1] <= 0) return {};
  auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  for (int y = 0; y < dims[1]; ++y)  // VTK images start at the bottom row
    std::memcpy(out.scanLine(dims[1] - 1 - y), px + std::size_t(y) * dims[0] * 3, std::size_t(dims[0]) * 3);
  // Converted here, not in every paint: RGB32 is what the window's backing store holds.
  return out.convertToFormat(QImage::Format_RGB32);
}

}  // namespace thermomap::gui::mapview
