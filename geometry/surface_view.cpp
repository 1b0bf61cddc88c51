#include "geometry/surface_view.hpp"

#include <cmath>

namespace demvof::geometry {

SurfaceView surface_view(const std::vector<const Mesh*>& meshes) {
  SurfaceView out;
  for (const Mesh* m : meshes) {
    // num_vertices() counts removed vertices too, so the map covers every index
    std::vector<int> id(m->num_vertices(), -1);
    for (const auto v : m->vertices()) {
      const Point& p = m->point(v);
      id[v.idx()] = static_cast<int>(out.points.size() / 3);
      out.points.insert(out.points.end(), {p.x(), p.y(), p.z()});
    }
    for (const auto f : m->faces())
      for (const auto v : CGAL::vertices_around_face(m->halfedge(f), *m)) out.triangles.push_back(id[v.idx()]);
  }
  return out;
}

SurfaceView rotated(const SurfaceView& s, double angle_rad, double axis_x, double axis_y) {
  SurfaceView out = s;
  const double c = std::cos(angle_rad), sn = std::sin(angle_rad);
  for (std::size_t i = 0; i + 2 < out.points.size(); i += 3) {
    const double dx = s.points[i] - axis_x, dy = s.points[i + 1] - axis_y;
    out.points[i] = axis_x + c * dx - sn * dy;
    out.points[i + 1] = axis_y + sn * dx + c * dy;
  }
  return out;
}

}  // namespace demvof::geometry
