#include "geometry/voxelize.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "common/error.hpp"
#include "geometry/exact_volume.hpp"

namespace demvof::geometry {

namespace {

using Point2 = Kernel::Point_2;
using Triangle = Kernel::Triangle_3;
using TriangleList = std::vector<Triangle>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleList::const_iterator>;
using TreeTraits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<TreeTraits>;
using TreeNode = CGAL::AABB_node<TreeTraits>;

[[noreturn]] void bad_input(const std::string& what) { throw InputError("", 0, "geometry", what); }

/// The triangles of a mesh and the AABB tree over them. The tree holds iterators into
/// `triangles`, so the object is built in place and never copied or moved.
class PreparedMesh {
 public:
  explicit PreparedMesh(const Mesh& mesh) {
    triangles_.reserve(mesh.number_of_faces());
    for (const auto f : mesh.faces()) {
      const auto h = mesh.halfedge(f);
      triangles_.emplace_back(mesh.point(mesh.source(h)), mesh.point(mesh.target(h)),
                              mesh.point(mesh.target(mesh.next(h))));
    }
    tree_.insert(triangles_.cbegin(), triangles_.cend());
    // Build now, outside any parallel region: the lazy build on first query is a race.
    tree_.build();
  }
  PreparedMesh(const PreparedMesh&) = delete;
  PreparedMesh& operator=(const PreparedMesh&) = delete;

  const Tree& tree() const { return tree_; }
  const TriangleList& triangles() const { return triangles_; }
  /// The KD-tree behind closest-point queries, also built lazily otherwise.
  void prepare_distance_queries() { tree_.accelerate_distance_queries(); }

 private:
  TriangleList triangles_;
  Tree tree_;
};

/// Enclosed volume by the divergence theorem; negative for an inward-oriented mesh.
double signed_volume(const Mesh& mesh) {
  const auto ref = mesh.point(*mesh.vertices().begin());  // relative coordinates: less cancellation
  double six_v = 0.0;
  for (const auto f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    const auto a = mesh.point(mesh.source(h)) - ref;
    const auto b = mesh.point(mesh.target(h)) - ref;
    const auto c = mesh.point(mesh.target(mesh.next(h))) - ref;
    six_v += a * CGAL::cross_product(b, c);
  }
  return six_v / 6.0;
}

/// Winding-number line scans are only meaningful for closed, outward triangle meshes.
void require_closed_outward(const Mesh& mesh, const char* role) {
  const std::string who = std::string(role) + " mesh";
  if (mesh.number_of_faces() == 0) bad_input(who + " has no faces");
  if (!CGAL::is_triangle_mesh(mesh)) bad_input(who + " is not a triangle mesh (triangulate it first)");
  if (!CGAL::is_closed(mesh))
    bad_input(who + " is not closed (it has border edges; stitch or repair it first)");
  if (!(signed_volume(mesh) > 0.0))
    bad_input(who + " encloses a non-positive volume: faces point inward (reverse their orientation)");
}

void require_options(const VoxelOptions& o) {
  if (o.subsamples < 1 || o.subsamples > 64)
    bad_input("voxelize: subsamples must be in [1, 64], got " + std::to_string(o.subsamples));
}

void require_same_layout(const VoxelFractions& a, const VoxelFractions& b) {
  bool same = a.solid.size() == b.solid.size();
  for (int d = 0; d < 3; ++d) same = same && a.open_face[d].size() == b.open_face[d].size();
  if (!same) bad_input("accumulate: the two voxelisations were made on different grids");
}

// ---------------------------------------------------------------------------------------
// One line parallel to axis d through (qa, qb) in the two transverse axes (d+1)%3, (d+2)%3.
// The order (a, b, d) is cyclic, so a triangle that runs counter-clockwise in the (a, b)
// projection has a normal with positive d-component.

struct Line {
  int d;
  Point2 q;  ///< position in the (a, b) plane
};

struct Crossing {
  double t;     ///< coordinate along d
  int winding;  ///< +1 entering the solid (normal against d), -1 leaving it
};

struct Interval {
  double lo, hi;
};

/// Whether the line, shifted by an infinitesimal (-eps, -eps^2) in (a, b), passes on the
/// inner side of the directed edge p -> r of a counter-clockwise triangle. The shift is a
/// symbolic perturbation of the QUERY, the same for every triangle: a line exactly through
/// a shared edge or vertex is then claimed by exactly one of the triangles there, so no
/// crossing is lost or counted twice (the fill rule of watertight rasterisers).
bool edge_admits(const Point2& p, const Point2& r, const Point2& q) {
  switch (CGAL::orientation(p, r, q)) {  // exact predicate
    case CGAL::LEFT_TURN: return true;
    case CGAL::RIGHT_TURN: return false;
    default: {
      // On the edge's line: d/d(eps) of the edge function is dy, then -dx.
      const double dx = r.x() - p.x(), dy = r.y() - p.y();
      return dy > 0.0 || (dy == 0.0 && dx < 0.0);
    }
  }
}

/// Signed area (x2) of the triangle (p, r, q): a barycentric weight, rounding allowed.
double area2(const Point2& p, const Point2& r, const Point2& q) {
  return (r.x() - p.x()) * (q.y() - p.y()) - (r.y() - p.y()) * (q.x() - p.x());
}

std::optional<Crossing> line_crossing(const Triangle& tri, const Line& line) {
  const int a = (line.d + 1) % 3, b = (line.d + 2) % 3;
  std::array<Point2, 3> p;
  std::array<double, 3> along;
  for (int i = 0; i < 3; ++i) {
    p[i] = Point2(tri[i][a], tri[i][b]);
    along[i] = tri[i][line.d];
  }
  const auto turn = CGAL::orientation(p[0], p[1], p[2]);
  if (turn == CGAL::COLLINEAR) return std::nullopt;  // parallel to the line: no crossing
  const int winding = turn == CGAL::LEFT_TURN ? -1 : +1;
  if (turn == CGAL::RIGHT_TURN) {  // make it counter-clockwise for the edge rule
    std::swap(p[1], p[2]);
    std::swap(along[1], along[2]);
  }
  for (int i = 0; i < 3; ++i)
    if (!edge_admits(p[i], p[(i + 1) % 3], line.q)) return std::nullopt;

  // Where the line meets the triangle's plane, from barycentric weights; the clamp keeps
  // the point inside the triangle when the weights round slightly negative.
  std::array<double, 3> w{};
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    w[i] = std::max(0.0, area2(p[(i + 1) % 3], p[(i + 2) % 3], line.q));
    sum += w[i];
  }
  if (!(sum > 0.0)) return Crossing{(along[0] + along[1] + along[2]) / 3.0, winding};
  return Crossing{(w[0] * along[0] + w[1] * along[1] + w[2] * along[2]) / sum, winding};
}

/// AABB traversal that visits the boxes whose (a, b) projection holds the line's point
/// (closed comparison: a crossing on a box's boundary is kept) and lists the crossings.
class CrossingCollector {
 public:
  explicit CrossingCollector(std::vector<Crossing>& out) : out_(out) {}
  bool go_further() const { return true; }
  bool do_intersect(const Line& line, const TreeNode& node) const {
    const auto& box = node.bbox();
    const int a = (line.d + 1) % 3, b = (line.d + 2) % 3;
    return box.min(a) <= line.q.x() && line.q.x() <= box.max(a) && box.min(b) <= line.q.y() &&
           line.q.y() <= box.max(b);
  }
  void intersection(const Line& line, const Primitive& primitive) {
    if (const auto c = line_crossing(*primitive.id(), line)) out_.push_back(*c);
  }

 private:
  std::vector<Crossing>& out_;
};

/// Solid intervals of the line within [lo, hi], by the winding number: inside where it is
/// positive (union of overlapping components), or where it is <= 0 if `outside`.
/// Returns false when the winding does not return to 0 (not a closed surface).
bool solid_intervals(const Tree& tree, const Line& line, bool outside, double lo, double hi,
                     std::vector<Crossing>& crossings, std::vector<Interval>& out) {
  crossings.clear();
  out.clear();
  CrossingCollector collect(crossings);
  tree.traversal(line, collect);
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& x, const Crossing& y) { return x.t < y.t; });

  const auto is_solid = [outside](int w) { return outside ? w <= 0 : w > 0; };
  int winding = 0;
  bool in_solid = is_solid(winding);
  double start = lo;
  const auto close_at = [&](double end) {
    const double s = std::max(start, lo), e = std::min(end, hi);
    if (e > s) out.push_back({s, e});
  };
  for (const auto& c : crossings) {
    winding += c.winding;
    const bool now = is_solid(winding);
    if (now && !in_solid) start = c.t;
    if (!now && in_solid) close_at(c.t);
    in_solid = now;
  }
  if (in_solid) close_at(hi);
  return winding == 0;
}

// ---------------------------------------------------------------------------------------
// Scan of one direction: every padded transverse cell, s x s sub-lines each.

/// Per-thread buffers along one column of cells (padded range of the scan axis).
struct ColumnScratch {
  std::vector<Crossing> crossings;
  std::vector<Interval> intervals;
  std::vector<int> blocked_lines;    ///< sub-lines meeting solid, per face
  std::vector<int> centre_blocked;   ///< the centre line meets solid (seal_centre_line)
};

/// Coordinate along the scan axis in cells from the origin, clamped to just beyond the
/// padded range: cell c covers [c, c+1], face f joins the centres c-1/2 -> c+1/2.
struct AxisMap {
  double origin, h;
  int first, count;  ///< padded range of cells (and faces) along the axis
  double u(double t) const { return std::clamp((t - origin) / h, first - 1.0, first + count + 1.0); }
};

/// Counts, per face, whether this line meets solid on the face's centre-to-centre segment
/// (f - 1/2 < u1 and f + 1/2 > u0 for some interval): at most once per line.
void add_blocked_faces(const std::vector<Interval>& intervals, const AxisMap& m, std::vector<int>& blocked) {
  int last_blocked = m.first - 1;  // intervals are sorted, so blocked faces only move forward
  for (const auto& iv : intervals) {
    const double u0 = m.u(iv.lo), u1 = m.u(iv.hi);
    const int f_lo = std::max({m.first, last_blocked + 1, static_cast<int>(std::floor(u0 - 0.5)) + 1});
    const int f_hi = std::min(m.first + m.count - 1, static_cast<int>(std::ceil(u1 + 0.5)) - 1);
    for (int f = f_lo; f <= f_hi; ++f) ++blocked[static_cast<std::size_t>(f - m.first)];
    last_blocked = std::max(last_blocked, f_hi);
  }
}

/// Line scan in direction d: sets open_face[d]. Returns false if some line's winding did
/// not close.
bool scan_direction(const Tree& tree, const Grid& g, int d, const VoxelOptions& o, bool outside, VoxelFractions& out) {
  const int a = (d + 1) % 3, b = (d + 2) % 3, G = g.ghost(), s = o.subsamples;
  const int na = g.n(a) + 2 * G, nb = g.n(b) + 2 * G;
  const double h = g.h();
  const AxisMap axis{g.origin()[d], h, -G, g.n(d) + 2 * G};
  // The line runs to infinity; only this padded range (plus a face's reach) is recorded.
  const double lo = axis.origin - (G + 1) * h, hi = axis.origin + (g.n(d) + G + 1) * h;
  const double lines = double(s) * s;
  const long columns = long(na) * nb;
  const auto count = static_cast<std::size_t>(axis.count);
  bool closed = true;

#pragma omp parallel reduction(&& : closed)
  {
    ColumnScratch col;
    col.blocked_lines.resize(count);
    col.centre_blocked.resize(count);
#pragma omp for schedule(dynamic, 8)
    for (long column = 0; column < columns; ++column) {
      Index3 cell{};
      cell[a] = static_cast<int>(column % na) - G;
      cell[b] = static_cast<int>(column / na) - G;
      cell[d] = 0;
      std::fill(col.blocked_lines.begin(), col.blocked_lines.end(), 0);
      std::fill(col.centre_blocked.begin(), col.centre_blocked.end(), 0);
      const auto scan_line = [&](double fa, double fb) {  // fa, fb: position within the cell, [0,1]
        const Point2 q(g.origin()[a] + (cell[a] + fa) * h, g.origin()[b] + (cell[b] + fb) * h);
        closed = solid_intervals(tree, Line{d, q}, outside, lo, hi, col.crossings, col.intervals) && closed;
      };
      for (int sb = 0; sb < s; ++sb)
        for (int sa = 0; sa < s; ++sa) {
          scan_line((sa + 0.5) / s, (sb + 0.5) / s);  // centres of the s x s sub-squares
          add_blocked_faces(col.intervals, axis, col.blocked_lines);
        }
      if (o.seal_centre_line) {
        scan_line(0.5, 0.5);
        add_blocked_faces(col.intervals, axis, col.centre_blocked);
      }
      const long base = g.index(cell[0], cell[1], cell[2]);
      for (std::size_t c = 0; c < count; ++c) {
        const auto at = static_cast<std::size_t>(base + (long(c) - G) * g.stride(d));
        out.open_face[d][at] = col.centre_blocked[c] ? 0.0 : 1.0 - col.blocked_lines[c] / lines;
      }
    }
  }
  return closed;
}

VoxelFractions voxelize_impl(const Mesh& mesh, const Grid& g, const VoxelOptions& o, bool outside) {
  require_options(o);
  require_closed_outward(mesh, outside ? "vessel interior" : "solid");
  const PreparedMesh prepared(mesh);
  VoxelFractions f;
  for (auto& face : f.open_face) face = g.make_field(1.0);
  for (int d = 0; d < 3; ++d)
    if (!scan_direction(prepared.tree(), g, d, o, outside, f))
      throw NumericalError("voxelize: a line's winding number did not return to 0 (mesh not watertight?)");
  f.solid = exact_inside_fraction(mesh, g);
  if (outside)
    for (auto& v : f.solid) v = 1.0 - v;
  return f;
}

// ---------------------------------------------------------------------------------------
// Signed distance.

/// Inside flags at the cell centres: one z-line per (i, j) through the centres, so the
/// sign follows the same winding (union) rule as the fractions.
std::vector<char> inside_at_centres(const Tree& tree, const Grid& g, bool& closed) {
  const int G = g.ghost(), nx = g.nx() + 2 * G, ny = g.ny() + 2 * G, nz = g.nz() + 2 * G;
  std::vector<char> inside(g.padded_size(), 0);
  const double lo = g.origin()[2] - (G + 1) * g.h(), hi = g.origin()[2] + (g.nz() + G + 1) * g.h();
  bool ok = true;
#pragma omp parallel reduction(&& : ok)
  {
    std::vector<Crossing> crossings;
    std::vector<Interval> intervals;
#pragma omp for schedule(dynamic, 8)
    for (long column = 0; column < long(nx) * ny; ++column) {
      const int i = static_cast<int>(column % nx) - G, j = static_cast<int>(column / nx) - G;
      const Vec3 c = g.cell_centre(i, j, 0);
      ok = solid_intervals(tree, Line{2, Point2(c.x(), c.y())}, false, lo, hi, crossings, intervals) && ok;
      std::size_t next = 0;  // centres rise with k, intervals are sorted
      for (int k = -G; k < nz - G; ++k) {
        const double z = g.cell_centre(i, j, k).z();
        while (next < intervals.size() && intervals[next].hi < z) ++next;
        inside[static_cast<std::size_t>(g.index(i, j, k))] =
            next < intervals.size() && intervals[next].lo <= z ? 1 : 0;
      }
    }
  }
  closed = ok;
  return inside;
}

/// Blocks of B^3 cells over the padded box, marked where some cell centre may lie within
/// the band of some triangle. Marking by each triangle's bounding box grown by the band is
/// conservative and costs a few block writes per triangle, where a distance query at a
/// block far inside a round body would visit most of the tree.
class BlockMarks {
 public:
  static constexpr int B = 4;
  BlockMarks(const Grid& g, bool all) : g_(g) {
    for (int d = 0; d < 3; ++d) blocks_[d] = (g.n(d) + 2 * g.ghost() + B - 1) / B;
    marks_.assign(static_cast<std::size_t>(count()), all ? 1 : 0);
  }
  long count() const { return long(blocks_[0]) * blocks_[1] * blocks_[2]; }
  bool marked(long blk) const { return marks_[static_cast<std::size_t>(blk)] != 0; }
  /// Mark the blocks holding cell centres within [lo, hi] (world coordinates).
  void mark_box(const Vec3& lo, const Vec3& hi) {
    Index3 b0{}, b1{};
    for (int d = 0; d < 3; ++d) {
      const double u0 = (lo[d] - g_.origin()[d]) / g_.h() - 0.5, u1 = (hi[d] - g_.origin()[d]) / g_.h() - 0.5;
      const int c0 = std::max(-g_.ghost(), static_cast<int>(std::ceil(std::max(u0, -1e9))));
      const int c1 = std::min(g_.n(d) + g_.ghost() - 1, static_cast<int>(std::floor(std::min(u1, 1e9))));
      if (c0 > c1) return;  // no centre in range along d
      b0[d] = (c0 + g_.ghost()) / B;
      b1[d] = (c1 + g_.ghost()) / B;
    }
    for (int k = b0[2]; k <= b1[2]; ++k)
      for (int j = b0[1]; j <= b1[1]; ++j)
        for (int i = b0[0]; i <= b1[0]; ++i) marks_[static_cast<std::size_t>(i + blocks_[0] * (j + long(blocks_[1]) * k))] = 1;
  }
  /// First and last cell of block blk.
  void cells_of(long blk, Index3& first, Index3& last) const {
    for (int d = 0; d < 3; ++d) {
      first[d] = -g_.ghost() + static_cast<int>(blk % blocks_[d]) * B;
      last[d] = std::min(g_.n(d) + g_.ghost(), first[d] + B) - 1;
      blk /= blocks_[d];
    }
  }

 private:
  const Grid& g_;
  Index3 blocks_{};
  std::vector<char> marks_;
};

BlockMarks blocks_near_surface(const TriangleList& triangles, const Grid& g, double band) {
  BlockMarks marks(g, false);
  for (const auto& t : triangles) {
    const auto box = t.bbox();
    marks.mark_box(Vec3(box.xmin(), box.ymin(), box.zmin()) - Vec3::Constant(band),
                   Vec3(box.xmax(), box.ymax(), box.zmax()) + Vec3::Constant(band));
  }
  return marks;
}

}  // namespace

VoxelFractions empty_fractions(const Grid& g) {
  VoxelFractions f;
  f.solid = g.make_field(0.0);
  for (auto& face : f.open_face) face = g.make_field(1.0);
  return f;
}

VoxelFractions voxelize(const Mesh& solid, const Grid& g, const VoxelOptions& o) {
  return voxelize_impl(solid, g, o, false);
}

VoxelFractions voxelize_outside(const Mesh& interior, const Grid& g, const VoxelOptions& o) {
  return voxelize_impl(interior, g, o, true);
}

void accumulate(VoxelFractions& into, const VoxelFractions& part) {
  require_same_layout(into, part);
  for (std::size_t n = 0; n < into.solid.size(); ++n) into.solid[n] = std::min(1.0, into.solid[n] + part.solid[n]);
  for (int d = 0; d < 3; ++d)
    for (std::size_t n = 0; n < into.open_face[d].size(); ++n)
      into.open_face[d][n] = std::min(into.open_face[d][n], part.open_face[d][n]);
}

std::vector<double> signed_distance(const Mesh& solid, const Grid& g, double band_cells) {
  if (!(band_cells > 0.0)) bad_input("signed_distance: band_cells must be positive");
  require_closed_outward(solid, "solid");
  PreparedMesh prepared(solid);
  prepared.prepare_distance_queries();
  bool closed = true;
  const auto inside = inside_at_centres(prepared.tree(), g, closed);
  if (!closed) throw NumericalError("signed_distance: a line's winding number did not return to 0");

  const double h = g.h(), band = band_cells * h;
  const bool clamp = std::isfinite(band);
  const auto near = clamp ? blocks_near_surface(prepared.triangles(), g, band) : BlockMarks(g, true);
  std::vector<double> phi = g.make_field(0.0);

#pragma omp parallel for schedule(dynamic, 4)
  for (long blk = 0; blk < near.count(); ++blk) {
    Index3 first{}, last{};
    near.cells_of(blk, first, last);
    for (int k = first[2]; k <= last[2]; ++k)
      for (int j = first[1]; j <= last[1]; ++j)
        for (int i = first[0]; i <= last[0]; ++i) {
          const auto at = static_cast<std::size_t>(g.index(i, j, k));
          double dist = band;  // no triangle within the band of this block
          if (near.marked(blk)) {
            const Vec3 p = g.cell_centre(i, j, k);
            dist = std::min(band, std::sqrt(prepared.tree().squared_distance(Point(p.x(), p.y(), p.z()))));
          }
          phi[at] = inside[at] ? -dist : dist;
        }
  }
  return phi;
}

dem::DistanceField particle_distance_field(const Mesh& mesh, double spacing, double band, bool outside) {
  if (!(spacing > 0.0) || !(band > spacing))
    bad_input("particle_distance_field: the band must exceed the spacing, and both be positive");
  require_closed_outward(mesh, outside ? "vessel" : "solid");
  PreparedMesh prepared(mesh);
  prepared.prepare_distance_queries();
  const auto bb = prepared.tree().bbox();
  // the lattice covers the mesh and the band around it
  const double pad = band + 2.0 * spacing;
  const Vec3 lo = Vec3(bb.xmin(), bb.ymin(), bb.zmin()) - Vec3::Constant(pad);
  const Vec3 hi = Vec3(bb.xmax(), bb.ymax(), bb.zmax()) + Vec3::Constant(pad);
  Index3 n{};
  for (int d = 0; d < 3; ++d) n[d] = static_cast<int>(std::ceil((hi[d] - lo[d]) / spacing)) + 1;
  dem::DistanceField field(lo, spacing, n, band);
  constexpr int B = dem::DistanceField::B;
  // Store the blocks that a triangle's box, grown by the band and a lattice cell, touches:
  // every sample within the band of the surface, and every trilinear cell that can
  // interpolate below the band, lies in one.
  const double grow = band + std::sqrt(3.0) * spacing;
  for (const auto& t : prepared.triangles()) {
    const auto box = t.bbox();
    Index3 b0{}, b1{};
    for (int d = 0; d < 3; ++d) {
      const int i0 = std::max(0, static_cast<int>(std::floor((box.min(d) - grow - lo[d]) / spacing)));
      const int i1 = std::min(n[d] - 1, static_cast<int>(std::ceil((box.max(d) + grow - lo[d]) / spacing)));
      b0[d] = i0 / B;
      b1[d] = i1 / B;
    }
    for (int k = b0[2]; k <= b1[2]; ++k)
      for (int j = b0[1]; j <= b1[1]; ++j)
        for (int i = b0[0]; i <= b1[0]; ++i) field.allocate(i, j, k);
  }
  // Per block column, one vertical line per sample column gives the sign (the winding
  // rule of the fractions); the distance is CGAL's closest point, clamped to the band.
  const Index3 nb = field.blocks();
  const double zlo = lo[2] - spacing, zhi = hi[2] + spacing;
  bool closed = true;
#pragma omp parallel reduction(&& : closed)
  {
    std::vector<Crossing> crossings;
    std::vector<Interval> intervals;
#pragma omp for schedule(dynamic, 1)
    for (long column = 0; column < long(nb[0]) * nb[1]; ++column) {
      const int bi = static_cast<int>(column % nb[0]), bj = static_cast<int>(column / nb[0]);
      // the far blocks' side, from one line through the column's middle
      {
        const Vec3 c = field.position(std::min(n[0] - 1, bi * B + B / 2), std::min(n[1] - 1, bj * B + B / 2), 0);
        closed = solid_intervals(prepared.tree(), Line{2, Point2(c.x(), c.y())}, outside, zlo, zhi, crossings,
                                 intervals) && closed;
        for (int bk = 0; bk < nb[2]; ++bk) {
          if (field.allocated(bi, bj, bk)) continue;
          const double z = field.position(0, 0, std::min(n[2] - 1, bk * B + B / 2)).z();
          for (const auto& iv : intervals)
            if (iv.lo <= z && z <= iv.hi) field.set_far_inside(bi, bj, bk);
        }
      }
      bool any = false;
      for (int bk = 0; bk < nb[2] && !any; ++bk) any = field.allocated(bi, bj, bk);
      if (!any) continue;
      for (int j = bj * B; j < std::min(n[1], (bj + 1) * B); ++j)
        for (int i = bi * B; i < std::min(n[0], (bi + 1) * B); ++i) {
          const Vec3 c = field.position(i, j, 0);
          closed = solid_intervals(prepared.tree(), Line{2, Point2(c.x(), c.y())}, outside, zlo, zhi, crossings,
                                   intervals) && closed;
          std::size_t next = 0;  // samples rise with k, intervals are sorted
          for (int bk = 0; bk < nb[2]; ++bk) {
            if (!field.allocated(bi, bj, bk)) continue;
            for (int k = bk * B; k < std::min(n[2], (bk + 1) * B); ++k) {
              const Vec3 p = field.position(i, j, k);
              while (next < intervals.size() && intervals[next].hi < p.z()) ++next;
              const bool inside = next < intervals.size() && intervals[next].lo <= p.z();
              // exact inside (a buried centre is pushed out along the gradient), clamped outside
              const double dist = std::sqrt(prepared.tree().squared_distance(Point(p.x(), p.y(), p.z())));
              field.set(i, j, k, inside ? -dist : std::min(band, dist));
            }
          }
        }
    }
  }
  if (!closed) throw NumericalError("particle_distance_field: a line's winding number did not return to 0");
  return field;
}

}  // namespace demvof::geometry
