#include "catalyst/state_to_vtk.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>

#include <algorithm>

namespace demvof::catalyst {

namespace {
vtkSmartPointer<vtkDoubleArray> make_array(const std::string& name, int components, const std::vector<double>& v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size() / static_cast<std::size_t>(components)));
  std::copy(v.begin(), v.end(), a->GetPointer(0));
  return a;
}
/// n points in double precision (the solver's own), to be set one by one.
vtkSmartPointer<vtkPoints> double_points(vtkIdType n) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n);
  return pts;
}
}  // namespace

std::vector<double> cell_to_point(const Grid& g, const std::vector<double>& c) {
  const int nx = g.nx(), ny = g.ny(), nz = g.nz();
  const long px = nx + 1, py = ny + 1, pz = nz + 1;
  std::vector<double> p(static_cast<std::size_t>(px * py * pz));
#pragma omp parallel for schedule(static)
  for (long k = 0; k < pz; ++k)
    for (long j = 0; j < py; ++j)
      for (long i = 0; i < px; ++i) {
        double sum = 0.0;
        int n = 0;
        for (long kk = std::max(0L, k - 1); kk <= std::min<long>(nz - 1, k); ++kk)
          for (long jj = std::max(0L, j - 1); jj <= std::min<long>(ny - 1, j); ++jj)
            for (long ii = std::max(0L, i - 1); ii <= std::min<long>(nx - 1, i); ++ii, ++n)
              sum += c[static_cast<std::size_t>(ii + nx * (jj + ny * kk))];
        p[static_cast<std::size_t>(i + px * (j + py * k))] = sum / n;
      }
  return p;
}

vtkSmartPointer<vtkImageData> fluid_grid(const State& state) {
  const Grid& g = state.grid;
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(g.nx() + 1, g.ny() + 1, g.nz() + 1);  // points
  img->SetSpacing(g.h(), g.h(), g.h());
  img->SetOrigin(g.origin()[0], g.origin()[1], g.origin()[2]);
  std::vector<double> buf;
  for (const auto& q : state.outputs) {
    q.compute(buf);
    img->GetCellData()->AddArray(make_array(q.name, q.components, buf));
    if (q.name == "alpha") img->GetPointData()->AddArray(make_array("alpha", 1, cell_to_point(g, buf)));
  }
  return img;
}

vtkSmartPointer<vtkPolyData> particle_points(const ParticleView& p) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto pts = double_points(static_cast<vtkIdType>(p.count));
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  for (std::size_t i = 0; i < p.count; ++i) {
    pts->SetPoint(static_cast<vtkIdType>(i), &p.position[3 * i]);
    const vtkIdType id = static_cast<vtkIdType>(i);
    verts->InsertNextCell(1, &id);
  }
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  for (const auto& [name, v] : p.scalars) poly->GetPointData()->AddArray(make_array(name, 1, v));
  for (const auto& [name, v] : p.vectors) poly->GetPointData()->AddArray(make_array(name, 3, v));
  return poly;
}

vtkSmartPointer<vtkPolyData> surface_polydata(const SurfaceView& s) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  const auto n = static_cast<vtkIdType>(s.points.size() / 3);
  auto pts = double_points(n);
  for (vtkIdType i = 0; i < n; ++i) pts->SetPoint(i, &s.points[static_cast<std::size_t>(3 * i)]);
  auto tris = vtkSmartPointer<vtkCellArray>::New();
  for (std::size_t t = 0; t + 2 < s.triangles.size(); t += 3) {
    const vtkIdType ids[3] = {s.triangles[t], s.triangles[t + 1], s.triangles[t + 2]};
    tris->InsertNextCell(3, ids);
  }
  poly->SetPoints(pts);
  poly->SetPolys(tris);
  return poly;
}

vtkSmartPointer<vtkPolyData> history_polydata(const std::vector<double>& times,
                                              const std::map<std::string, std::vector<double>>& series) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto pts = double_points(static_cast<vtkIdType>(times.size()));
  auto line = vtkSmartPointer<vtkCellArray>::New();
  line->InsertNextCell(static_cast<int>(times.size()));
  for (std::size_t i = 0; i < times.size(); ++i) {
    pts->SetPoint(static_cast<vtkIdType>(i), times[i], 0.0, 0.0);
    line->InsertCellPoint(static_cast<vtkIdType>(i));
  }
  poly->SetPoints(pts);
  if (!times.empty()) poly->SetLines(line);
  poly->GetPointData()->AddArray(make_array("time", 1, times));
  for (const auto& [name, v] : series)
    if (v.size() == times.size()) poly->GetPointData()->AddArray(make_array(name, 1, v));
  return poly;
}

}  // namespace demvof::catalyst
