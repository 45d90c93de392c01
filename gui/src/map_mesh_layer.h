#pragma once
// The textured mesh in the map view (private to gui/src): the TSDF mesh's triangles with their atlas texture
// coordinates, the thermal atlas through the view's colour scale as a VTK texture, drawn unlit so the
// colours are the palette's. VTK stays in map_mesh_layer.cpp.
#include <cstddef>
#include <memory>

#include "thermomap/mapping/colormap.h"

class vtkPlaneCollection;
class vtkRenderer;

namespace thermomap {
struct TexturedMesh;
}

namespace thermomap::gui {

class MapMeshLayer {
 public:
  explicit MapMeshLayer(vtkRenderer* renderer);
  ~MapMeshLayer();
  MapMeshLayer(const MapMeshLayer&) = delete;
  MapMeshLayer& operator=(const MapMeshLayer&) = delete;

  // Where the VTK objects live (the render thread). Null clears.
  void set(std::shared_ptr<const TexturedMesh> mesh, const ColorScale& scale);
  void recolour(const ColorScale& scale);  // the atlas again through another palette / range
  bool shown() const;
  // While the camera moves, a strided subset of the faces (at most `budget`) is drawn instead: software OpenGL
  // draws ~3.5 M triangles per second (bench_gui_map3d), so a 1 M-face mesh would orbit at 3 fps.
  void setMoving(bool moving);
  static constexpr std::size_t kMovingFaceBudget = 120000;
  void setClippingPlanes(vtkPlaneCollection* planes);  // a section box; null: none

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace thermomap::gui
