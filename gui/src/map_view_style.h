#pragma once
// The map view's mouse style (private to gui/src): VTK's trackball camera (orbit about the focal point, pan,
// zoom), or in fly mode a walk through corridors and tunnels: the left drag turns the view about the eye (yaw,
// pitch), the wheel walks forward and back, the middle drag slides sideways and up. Keys (W/S/A/D/Q/E and the
// arrows) walk in both modes (MapView::flyStep).
#include <vtkCamera.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>

namespace thermomap::gui::mapview {

class MapStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static MapStyle* New();
  vtkTypeMacro(MapStyle, vtkInteractorStyleTrackballCamera);

  bool fly = false;
  double stepM = 0.5;  // one wheel notch in fly mode

  void Rotate() override {
    if (!fly) return vtkInteractorStyleTrackballCamera::Rotate();
    if (!CurrentRenderer) return;
    vtkRenderWindowInteractor* rwi = Interactor;
    const int dx = rwi->GetEventPosition()[0] - rwi->GetLastEventPosition()[0];
    const int dy = rwi->GetEventPosition()[1] - rwi->GetLastEventPosition()[1];
    const int* size = CurrentRenderer->GetRenderWindow()->GetSize();
    vtkCamera* cam = CurrentRenderer->GetActiveCamera();
    cam->Yaw(-60.0 * dx / std::max(1, size[0]));
    cam->Pitch(std::clamp(45.0 * dy / std::max(1, size[1]), -30.0, 30.0));
    cam->OrthogonalizeViewUp();
    CurrentRenderer->ResetCameraClippingRange();
  }
  void Dolly() override {
    if (!fly) return vtkInteractorStyleTrackballCamera::Dolly();
    if (!CurrentRenderer) return;
    const int dy = Interactor->GetEventPosition()[1] - Interactor->GetLastEventPosition()[1];
    walk(dy * 0.05 * stepM, 0, 0);
  }
  void OnMouseWheelForward() override {
    if (!fly) return vtkInteractorStyleTrackballCamera::OnMouseWheelForward();
    FindPokedRenderer(Interactor->GetEventPosition()[0], Interactor->GetEventPosition()[1]);
    walk(stepM, 0, 0);
  }
  void OnMouseWheelBackward() override {
    if (!fly) return vtkInteractorStyleTrackballCamera::OnMouseWheelBackward();
    FindPokedRenderer(Interactor->GetEventPosition()[0], Interactor->GetEventPosition()[1]);
    walk(-stepM, 0, 0);
  }

  // Moves the eye and the focal point together: forward along the view, right, up (metres).
  void walk(double forward, double right, double up) {
    if (!CurrentRenderer) return;
    vtkCamera* cam = CurrentRenderer->GetActiveCamera();
    double p[3], f[3], u[3], d[3];
    cam->GetPosition(p);
    cam->GetFocalPoint(f);
    cam->GetViewUp(u);
    cam->GetDirectionOfProjection(d);
    const double r[3] = {d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]};
    for (int i = 0; i < 3; ++i) {
      const double m = forward * d[i] + right * r[i] + up * u[i];
      p[i] += m;
      f[i] += m;
    }
    cam->SetPosition(p);
    cam->SetFocalPoint(f);
    CurrentRenderer->ResetCameraClippingRange();
  }
};

}  // namespace thermomap::gui::mapview
