#include "map_mesh_layer.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPlaneCollection.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <cstring>
#include <vector>

#include "thermomap/mapping/texture_atlas.h"

namespace thermomap::gui {

struct MapMeshLayer::Impl {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;
  vtkNew<vtkPolyData> lodPoly;  // the same points, every k-th face
  vtkNew<vtkPolyDataMapper> lodMapper;
  vtkNew<vtkActor> lodActor;
  bool moving = false, hasLod = false;
  vtkNew<vtkTexture> texture;
  vtkNew<vtkImageData> image;
  std::shared_ptr<const TexturedMesh> mesh;

  void paint(const ColorScale& scale) {
    const TexturedMesh& m = *mesh;
    image->SetDimensions(m.width, m.height, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    auto* px = static_cast<unsigned char*>(image->GetScalarPointer());
    std::vector<Rgb8> row(std::size_t(m.width));
    // VTK's image starts at the bottom row (t = 0); atlas row 0 is the top (v = 1).
    for (int y = 0; y < m.height; ++y) {
      scale.map(m.atlas_k.data() + std::size_t(y) * std::size_t(m.width), std::size_t(m.width), row.data());
      std::memcpy(px + std::size_t(m.height - 1 - y) * std::size_t(m.width) * 3, row.data(), std::size_t(m.width) * 3);
    }
    image->Modified();
    texture->Modified();
  }
};

MapMeshLayer::MapMeshLayer(vtkRenderer* renderer) : d_(std::make_unique<Impl>()) {
  static_assert(sizeof(Rgb8) == 3, "packed RGB");
  d_->mapper->SetInputData(d_->poly);
  d_->mapper->ScalarVisibilityOff();
  d_->texture->SetInputData(d_->image);
  d_->texture->InterpolateOn();
  d_->texture->RepeatOff();
  d_->texture->EdgeClampOn();
  d_->actor->SetMapper(d_->mapper);
  d_->actor->SetTexture(d_->texture);
  // Unlit: the texel colours are the palette's, whatever the light.
  d_->actor->GetProperty()->SetAmbient(1.0);
  d_->actor->GetProperty()->SetDiffuse(0.0);
  d_->actor->GetProperty()->SetSpecular(0.0);
  d_->actor->GetProperty()->BackfaceCullingOff();
  d_->actor->SetVisibility(false);
  d_->actor->PickableOff();
  renderer->AddActor(d_->actor);
  d_->lodMapper->SetInputData(d_->lodPoly);
  d_->lodMapper->ScalarVisibilityOff();
  d_->lodActor->SetMapper(d_->lodMapper);
  d_->lodActor->SetTexture(d_->texture);
  d_->lodActor->SetProperty(d_->actor->GetProperty());
  d_->lodActor->SetVisibility(false);
  d_->lodActor->PickableOff();
  renderer->AddActor(d_->lodActor);
}

MapMeshLayer::~MapMeshLayer() = default;

void MapMeshLayer::set(std::shared_ptr<const TexturedMesh> mesh, const ColorScale& scale) {
  d_->mesh = std::move(mesh);
  if (!d_->mesh || d_->mesh->triangles.empty() || d_->mesh->width <= 0 || d_->mesh->height <= 0) {
    d_->mesh.reset();
    d_->poly->Initialize();
    d_->lodPoly->Initialize();
    d_->hasLod = false;
    d_->actor->SetVisibility(false);
    d_->lodActor->SetVisibility(false);
    return;
  }
  const TexturedMesh& m = *d_->mesh;
  const vtkIdType nv = vtkIdType(m.vertices.size());
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(nv);
  vtkNew<vtkFloatArray> tc;
  tc->SetName("atlas_uv");
  tc->SetNumberOfComponents(2);
  tc->SetNumberOfTuples(nv);
  for (vtkIdType i = 0; i < nv; ++i) {
    const auto& v = m.vertices[std::size_t(i)];
    pts->SetPoint(i, v.x(), v.y(), v.z());
    const float uv[2] = {m.uv[std::size_t(i)].x(), m.uv[std::size_t(i)].y()};
    tc->SetTypedTuple(i, uv);
  }
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(vtkIdType(m.triangles.size()), vtkIdType(3 * m.triangles.size()));
  for (const auto& t : m.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  d_->poly->Initialize();
  d_->poly->SetPoints(pts);
  d_->poly->SetPolys(cells);
  d_->poly->GetPointData()->SetTCoords(tc);
  d_->poly->Modified();
  d_->hasLod = m.triangles.size() > kMovingFaceBudget;
  d_->lodPoly->Initialize();
  if (d_->hasLod) {
    const std::size_t stride = (m.triangles.size() + kMovingFaceBudget - 1) / kMovingFaceBudget;
    vtkNew<vtkCellArray> lod;
    lod->AllocateExact(vtkIdType(m.triangles.size() / stride + 1), vtkIdType(3 * (m.triangles.size() / stride + 1)));
    for (std::size_t i = 0; i < m.triangles.size(); i += stride) {
      const vtkIdType ids[3] = {m.triangles[i][0], m.triangles[i][1], m.triangles[i][2]};
      lod->InsertNextCell(3, ids);
    }
    d_->lodPoly->SetPoints(pts);
    d_->lodPoly->SetPolys(lod);
    d_->lodPoly->GetPointData()->SetTCoords(tc);
  }
  d_->lodPoly->Modified();
  d_->paint(scale);
  setMoving(d_->moving);
}

void MapMeshLayer::setMoving(bool moving) {
  d_->moving = moving;
  const bool shown = d_->mesh != nullptr;
  d_->actor->SetVisibility(shown && !(moving && d_->hasLod));
  d_->lodActor->SetVisibility(shown && moving && d_->hasLod);
}

void MapMeshLayer::recolour(const ColorScale& scale) {
  if (d_->mesh) d_->paint(scale);
}

bool MapMeshLayer::shown() const { return d_->mesh != nullptr; }

void MapMeshLayer::setClippingPlanes(vtkPlaneCollection* planes) {
  d_->mapper->SetClippingPlanes(planes);
  d_->lodMapper->SetClippingPlanes(planes);
}

}  // namespace thermomap::gui
