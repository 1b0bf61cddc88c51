#include "turbulence/wall_layout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace demvof {

namespace {

// Whether face f normal to d is open (its open fraction above one half).
struct OpenFaces {
  const std::array<const std::vector<double>*, 3>& open;
  bool operator()(int d, long f) const { return (*open[static_cast<std::size_t>(d)])[static_cast<std::size_t>(f)] > 0.5; }
};

// fn(ghost, image, d, beyond_high) for every ghost across a periodic side d whose image
// in the box is an interior cell.
template <class Fn>
void for_each_periodic_ghost(const Grid& g, Fn&& fn) {
  for (int d = 0; d < 3; ++d) {
    if (g.boundary(d) != BoundaryKind::periodic) continue;
    for (int k = -g.ghost(); k < g.nz() + g.ghost(); ++k)
      for (int j = -g.ghost(); j < g.ny() + g.ghost(); ++j)
        for (int i = -g.ghost(); i < g.nx() + g.ghost(); ++i) {
          int ijk[3] = {i, j, k};
          if (ijk[d] >= 0 && ijk[d] < g.n(d)) continue;
          int src[3] = {i, j, k};
          src[d] = (ijk[d] % g.n(d) + g.n(d)) % g.n(d);
          bool inside = true;
          for (int e = 0; e < 3; ++e) inside = inside && src[e] >= 0 && src[e] < g.n(e);
          if (inside)
            fn(static_cast<std::size_t>(g.index(i, j, k)), static_cast<std::size_t>(g.index(src[0], src[1], src[2])), d, ijk[d] == g.n(d));
        }
  }
}

// A cell holds fluid when one of its faces is open; periodic ghosts mirror the cells they wrap.
void mark_fluid_cells(WallLayout& w, const Grid& g, const OpenFaces& is_open) {
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        bool any = false;
        for (int d = 0; d < 3 && !any; ++d) any = is_open(d, c) || is_open(d, c + g.stride(d));
        w.fluid[static_cast<std::size_t>(c)] = any;
      }
  // periodic ghosts mirror the fluid flag of the cells they wrap
  for_each_periodic_ghost(g, [&](std::size_t to, std::size_t from, int, bool) { w.fluid[to] = w.fluid[from]; });
}

// The wall faces of every fluid cell (a closed face, or a no-slip side of the box) and the
// faces the transport passes.
void mark_walls_and_passable_faces(WallLayout& w, const Grid& g, const FluidBoundaries& bc, const OpenFaces& is_open) {
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        if (!w.fluid[static_cast<std::size_t>(c)]) continue;
        const int ijk[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) {
          const long sd = g.stride(d);
          for (int hi = 0; hi < 2; ++hi) {
            const long f = c + hi * sd;  // the face
            const long nb = hi ? c + sd : c - sd;
            const bool box_side = g.boundary(d) != BoundaryKind::periodic && (hi ? ijk[d] == g.n(d) - 1 : ijk[d] == 0);
            if (box_side) {
              if (bc.side[static_cast<std::size_t>(2 * d + hi)] == FluidSide::no_slip) {
                w.walls[static_cast<std::size_t>(c)] |= 1u << (2 * d + hi);
                w.box_walls[static_cast<std::size_t>(c)] |= 1u << (2 * d + hi);
              }
              continue;  // nothing crosses a side of the box but what the flow carries in (zero gradient)
            }
            if (is_open(d, f) && w.fluid[static_cast<std::size_t>(nb)]) {
              w.passable[static_cast<std::size_t>(d)][static_cast<std::size_t>(f)] = 1;
            } else {
              w.walls[static_cast<std::size_t>(c)] |= 1u << (2 * d + hi);
            }
          }
        }
        if (w.walls[static_cast<std::size_t>(c)]) ++w.wall_cells;
      }
  // and their faces pass as those of the cells they wrap (the cross diffusion of
  // cell_transport reads a tangential derivative in the cell across a periodic side);
  // the low face along d of the cell just beyond the high side is the box's own high face
  for_each_periodic_ghost(g, [&](std::size_t to, std::size_t from, int d, bool beyond_high) {
    for (int e = 0; e < 3; ++e)
      if (!(e == d && beyond_high)) w.passable[static_cast<std::size_t>(e)][to] = w.passable[static_cast<std::size_t>(e)][from];
  });

}

void mark_fluid_edges(WallLayout& w, const Grid& g, const FluidBoundaries& bc) {
  const std::size_t n = g.padded_size();
  // The edges: the face between cell q - e_dir and cell q passes when both cells are in
  // the box (or wrap to it) and `passable` says so; on a side of the box it passes when
  // that side is open (fluid leaves there) and the inside cell holds fluid.
  const auto side_of = [&](int d, int hi) { return bc.side[static_cast<std::size_t>(2 * d + hi)]; };
  const auto face_passes = [&](int dir, std::array<int, 3> q) {
    for (int a = 0; a < 3; ++a) {
      const int top = a == dir ? g.n(a) : g.n(a) - 1;  // a face index runs to n along its own axis
      if (q[a] >= 0 && q[a] <= top) continue;
      if (g.boundary(a) == BoundaryKind::periodic) {
        q[a] = (q[a] % g.n(a) + g.n(a)) % g.n(a);
        continue;
      }
      if (side_of(a, q[a] > 0 ? 1 : 0) != FluidSide::open) return false;
      q[a] = std::clamp(q[a], 0, top);
    }
    if (g.boundary(dir) != BoundaryKind::periodic && (q[dir] == 0 || q[dir] == g.n(dir))) {
      const int hi = q[dir] == 0 ? 0 : 1;
      if (side_of(dir, hi) != FluidSide::open) return false;
      if (hi) --q[dir];
      return w.fluid[static_cast<std::size_t>(g.index(q[0], q[1], q[2]))] != 0;
    }
    return w.passable[static_cast<std::size_t>(dir)][static_cast<std::size_t>(g.index(q[0], q[1], q[2]))] != 0;
  };
  for (int a = 0; a < 3; ++a) {
    auto& e = w.edge_in_fluid[static_cast<std::size_t>(a)];
    e.assign(n, 0);
    const int c = (a + 1) % 3, d = (a + 2) % 3;
    for (int k = 0; k <= g.nz(); ++k)
      for (int j = 0; j <= g.ny(); ++j)
        for (int i = 0; i <= g.nx(); ++i) {
          const std::array<int, 3> x = {i, j, k};
          if (x[a] == g.n(a)) continue;
          std::array<int, 3> xc = x, xd = x;
          --xc[c];
          --xd[d];
          // the four faces around the edge: two normal to c, two normal to d
          const bool in = face_passes(c, x) && face_passes(c, xd) && face_passes(d, x) && face_passes(d, xc);
          e[static_cast<std::size_t>(g.index(i, j, k))] = in;
        }
  }

}

void set_wall_distance(WallLayout& w, const Grid& g) {
  const std::size_t n = g.padded_size();
  // Nearest wall face centre of every fluid cell: seeded from the wall faces, then
  // propagated between neighbours in forward and backward raster sweeps (a vector
  // distance transform, Danielsson 1980) until nothing changes.
  const double big = std::numeric_limits<double>::max() / 4;
  std::vector<Vec3> nearest(n, Vec3::Constant(big));
  std::vector<double> dist(n, big);
  const double h = g.h();
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        if (!w.walls[static_cast<std::size_t>(c)]) continue;
        const Vec3 x = g.cell_centre(i, j, k);
        for (int d = 0; d < 3; ++d)
          for (int hi = 0; hi < 2; ++hi) {
            if (!w.is_wall(c, d, hi)) continue;
            Vec3 p = x;
            p[d] += hi ? 0.5 * h : -0.5 * h;
            if ((p - x).norm() < dist[static_cast<std::size_t>(c)]) dist[static_cast<std::size_t>(c)] = (p - x).norm(), nearest[static_cast<std::size_t>(c)] = p;
          }
      }
  for (int pass = 0; pass < 16; ++pass) {
    bool changed = false;
    for (int dir = 0; dir < 2; ++dir) {
      const int k0 = dir ? g.nz() - 1 : 0, k1 = dir ? -1 : g.nz(), s = dir ? -1 : 1;
      for (int k = k0; k != k1; k += s)
        for (int j = dir ? g.ny() - 1 : 0; j != (dir ? -1 : g.ny()); j += s)
          for (int i = dir ? g.nx() - 1 : 0; i != (dir ? -1 : g.nx()); i += s) {
            const long c = g.index(i, j, k);
            if (!w.fluid[static_cast<std::size_t>(c)]) continue;
            const Vec3 x = g.cell_centre(i, j, k);
            const int ijk[3] = {i, j, k};
            for (int d = 0; d < 3; ++d)
              for (int o = -1; o <= 1; o += 2) {
                const int q = ijk[d] + o;
                if (q < 0 || q >= g.n(d)) continue;
                const long nb = c + o * g.stride(d);
                if (!w.fluid[static_cast<std::size_t>(nb)] || dist[static_cast<std::size_t>(nb)] >= big) continue;
                const double dd = (nearest[static_cast<std::size_t>(nb)] - x).norm();
                if (dd < dist[static_cast<std::size_t>(c)] - 1e-12 * h) {
                  dist[static_cast<std::size_t>(c)] = dd;
                  nearest[static_cast<std::size_t>(c)] = nearest[static_cast<std::size_t>(nb)];
                  changed = true;
                }
              }
          }
    }
    if (!changed) break;
  }
  w.wall_distance.assign(n, big);
  for (auto& nv : w.wall_normal) nv.assign(n, 0.0);
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const std::size_t u = static_cast<std::size_t>(c);
        if (dist[u] >= big) continue;
        w.wall_distance[u] = dist[u];
        const Vec3 nv = (g.cell_centre(i, j, k) - nearest[u]) / std::max(dist[u], 1e-30);
        for (int d = 0; d < 3; ++d) w.wall_normal[static_cast<std::size_t>(d)][u] = nv[d];
      }
}

}  // namespace

WallLayout WallLayout::build(const Grid& g, const FluidBoundaries& bc, const std::array<const std::vector<double>*, 3>& open) {
  WallLayout w;
  const std::size_t n = g.padded_size();
  w.fluid.assign(n, 0);
  w.walls.assign(n, 0);
  w.box_walls.assign(n, 0);
  for (auto& p : w.passable) p.assign(n, 0);
  const OpenFaces is_open{open};
  mark_fluid_cells(w, g, is_open);
  mark_walls_and_passable_faces(w, g, bc, is_open);
  mark_fluid_edges(w, g, bc);
  set_wall_distance(w, g);
  return w;
}

}  // namespace demvof
