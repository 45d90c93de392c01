// Mesh clean-up for the TSDF mesher; VTK stays in this file.
#include <vtkCellArray.h>
#include <vtkDecimatePro.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <numeric>
#include <unordered_map>

#include "tsdf_internal.h"

namespace thermomap::detail {

std::size_t faceComponents(const std::vector<Eigen::Vector3i>& faces, std::size_t vertex_count,
                           std::vector<int>& label) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  for (const auto& f : faces)
    for (int k = 1; k < 3; ++k) {
      const int a = find(f[0]), b = find(f[k]);
      if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> root_label(vertex_count, -1);
  label.resize(faces.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const int r = find(faces[i][0]);
    if (root_label[std::size_t(r)] < 0) root_label[std::size_t(r)] = int(n++);
    label[i] = root_label[std::size_t(r)];
  }
  return n;
}

namespace {
void compact(Mesh3& m) {
  std::vector<int> remap(m.v.size(), -1);
  std::vector<Eigen::Vector3f> v;
  v.reserve(m.v.size());
  for (auto& f : m.f)
    for (int k = 0; k < 3; ++k) {
      int& r = remap[std::size_t(f[k])];
      if (r < 0) {
        r = int(v.size());
        v.push_back(m.v[std::size_t(f[k])]);
      }
      f[k] = r;
    }
  m.v = std::move(v);
}
}  // namespace

void dropSmallPieces(Mesh3& m, std::size_t min_triangles) {
  if (min_triangles <= 1 || m.f.empty()) return;
  std::vector<int> label;
  const std::size_t n = faceComponents(m.f, m.v.size(), label);
  std::vector<std::size_t> size(n, 0);
  for (int l : label) ++size[std::size_t(l)];
  std::size_t j = 0;
  for (std::size_t i = 0; i < m.f.size(); ++i)
    if (size[std::size_t(label[i])] >= min_triangles) m.f[j++] = m.f[i];
  m.f.resize(j);
  compact(m);
}

void decimate(Mesh3& m, double max_error_m, double feature_deg) {
  if (m.f.size() < 4) return;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(vtkIdType(m.v.size()));
  for (std::size_t i = 0; i < m.v.size(); ++i) pts->SetPoint(vtkIdType(i), m.v[i].x(), m.v[i].y(), m.v[i].z());
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(vtkIdType(m.f.size()), vtkIdType(3 * m.f.size()));
  for (const auto& f : m.f) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    cells->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetPolys(cells);
  vtkNew<vtkDecimatePro> dec;
  dec->SetInputData(poly);
  dec->SetTargetReduction(0.95);  // an upper bound: the error limit decides where it stops
  dec->PreserveTopologyOn();
  dec->SplittingOff();
  dec->BoundaryVertexDeletionOff();
  dec->SetFeatureAngle(feature_deg);
  dec->SetErrorIsAbsolute(1);
  dec->SetAbsoluteError(max_error_m);
  dec->Update();
  vtkPolyData* out = dec->GetOutput();
  Mesh3 r;
  r.v.resize(std::size_t(out->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
    double p[3];
    out->GetPoint(i, p);
    r.v[std::size_t(i)] = Eigen::Vector3f(float(p[0]), float(p[1]), float(p[2]));
  }
  vtkCellArray* polys = out->GetPolys();
  r.f.reserve(std::size_t(polys->GetNumberOfCells()));
  vtkNew<vtkIdList> ids;
  for (polys->InitTraversal(); polys->GetNextCell(ids);)
    if (ids->GetNumberOfIds() == 3) r.f.emplace_back(int(ids->GetId(0)), int(ids->GetId(1)), int(ids->GetId(2)));
  compact(r);
  m = std::move(r);
}

void splitLongEdges(Mesh3& m, double max_edge_m) {
  const float max2 = float(max_edge_m * max_edge_m);
  for (int pass = 0; pass < 12; ++pass) {
    std::unordered_map<std::uint64_t, int> mid;  // edge (lo, hi) -> midpoint vertex
    auto key = [](int a, int b) { return std::uint64_t(std::min(a, b)) << 32 | std::uint32_t(std::max(a, b)); };
    for (const auto& f : m.f)
      for (int k = 0; k < 3; ++k) {
        const int a = f[k], b = f[(k + 1) % 3];
        if ((m.v[std::size_t(a)] - m.v[std::size_t(b)]).squaredNorm() > max2 && !mid.count(key(a, b))) {
          mid.emplace(key(a, b), int(m.v.size()));
          m.v.push_back(0.5f * (m.v[std::size_t(a)] + m.v[std::size_t(b)]));
        }
      }
    if (mid.empty()) return;
    std::vector<Eigen::Vector3i> out;
    out.reserve(m.f.size() * 2);
    for (const auto& f : m.f) {
      int e[3];
      int n = 0;
      for (int k = 0; k < 3; ++k) {
        auto it = mid.find(key(f[k], f[(k + 1) % 3]));
        e[k] = it == mid.end() ? -1 : it->second;
        n += e[k] >= 0;
      }
      if (n == 0) {
        out.push_back(f);
      } else if (n == 3) {
        out.emplace_back(f[0], e[0], e[2]);
        out.emplace_back(e[0], f[1], e[1]);
        out.emplace_back(e[2], e[1], f[2]);
        out.emplace_back(e[0], e[1], e[2]);
      } else if (n == 1) {
        const int k = e[0] >= 0 ? 0 : e[1] >= 0 ? 1 : 2;  // split edge k: f[k] - f[k+1]
        out.emplace_back(f[k], e[k], f[(k + 2) % 3]);
        out.emplace_back(e[k], f[(k + 1) % 3], f[(k + 2) % 3]);
      } else {
        const int k = e[0] < 0 ? 0 : e[1] < 0 ? 1 : 2;  // the edge not split: f[k] - f[k+1]
        const int a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
        const int mbc = e[(k + 1) % 3], mca = e[(k + 2) % 3];
        out.emplace_back(mca, mbc, c);
        out.emplace_back(a, b, mbc);
        out.emplace_back(a, mbc, mca);
      }
    }
    m.f = std::move(out);
  }
}

void vertexNormals(ThermoMesh& mesh) {
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[std::size_t(f[1])] - mesh.vertices[std::size_t(f[0])])
                                  .cross(mesh.vertices[std::size_t(f[2])] - mesh.vertices[std::size_t(f[0])]);
    for (int k = 0; k < 3; ++k) mesh.normals[std::size_t(f[k])] += n;
  }
  for (auto& n : mesh.normals) {
    const float l = n.norm();
    if (l > 0) n /= l;
  }
}

}  // namespace thermomap::detail
