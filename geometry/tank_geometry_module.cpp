#include "geometry/tank_geometry_module.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "common/timer.hpp"
#include "dem/dem_module.hpp"
#include "geometry/particle_walls.hpp"
#include "geometry/surface_view.hpp"
#include "fluid/fluid_boundary.hpp"
#include "fluid/two_phase_flow.hpp"

namespace demvof::geometry {

TankGeometry::TankGeometry(const CaseParameters& p)
    : params_(p), vessel_omega_(signed_speed(p, "geometry.vessel_speed")) {}

std::string TankGeometry::description() const {
  std::ostringstream s;
  s << describe(parts_);
  if (vessel_omega_ != 0.0) s << "; the vessel turns at " << vessel_omega_ * 60.0 / (2.0 * 3.14159265358979323846) << " rpm (moving walls)";
  if (particle_walls_ > 0)
    s << "; " << particle_walls_ << " particle walls (distance fields at " << particle_wall_spacing_ * 1e3
      << " mm, " << static_cast<double>(particle_wall_bytes_) / 1048576.0 << " MiB, built in " << particle_wall_seconds_ << " s)";
  return s.str();
}

void TankGeometry::setup(State& state) {
  if (!state.fields.has(TwoPhaseFlow::open_fraction_name(0)))
    params_.fail("geometry.vessel", "tank parts need the fluid solver (flow.model = \"two_phase\")");
  const auto t0 = Clock::now();
  parts_ = build_tank(params_, state.grid);
  // a turning impeller is an immersed boundary (RotatingImpeller), not a fixed solid
  const bool rotating = parts_.has_impeller && params_.real("geometry.speed") > 0.0;
  voxels_ = voxelize_tank(parts_, state.grid, static_cast<int>(params_.integer("geometry.subsamples")), !rotating);
  voxelise_seconds_ = seconds_since(t0);
  classify(state.grid);
  // the solids close their faces now, before any module prepares (the turbulence model
  // finds its walls from them); they are not checkpointed, so every run sets them
  apply_open_fractions(state);
  if (vessel_omega_ != 0.0) register_turning_vessel(state);
  if (params_.string("particles.model") == "dem") add_particle_walls(state);
  // the share of each cell open to the fluid (exact volumes), for output and pipelines
  state.outputs.push_back({"open_fraction", 1, [this, &state](std::vector<double>& out) {
    const Grid& g = state.grid;
    out.resize(static_cast<std::size_t>(g.cell_count()));
    std::size_t m = 0;
    for (int k = 0; k < g.nz(); ++k)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) out[m++] = 1.0 - voxels_.solid[static_cast<std::size_t>(g.index(i, j, k))];
  }});
  // for in-situ visualisation: the vessel wall with its baffles, and a fixed impeller
  auto vessel = std::make_shared<SurfaceView>(surface_view({&parts_.interior, &parts_.baffle_mesh}));
  state.surfaces.push_back({"vessel", [vessel](double) { return *vessel; }});
  if (parts_.has_impeller && !rotating) {
    auto impeller = std::make_shared<SurfaceView>(surface_view({&parts_.impeller_mesh, &parts_.shaft_mesh}));
    state.surfaces.push_back({"impeller", [impeller](double) { return *impeller; }});
  }
}

void TankGeometry::add_particle_walls(State& state) {
  const auto t0 = Clock::now();
  const double d = DemModule::largest_diameter(params_);  // the largest type's, for the reach
  ParticleWallOptions o;
  o.spacing = particle_wall_spacing_ = params_.real_or("walls.distance_spacing", 0.25 * d);
  o.band = std::max(d, 4.0 * o.spacing);  // a particle's reach (its radius) and the interpolation's
  o.impeller_omega = signed_speed(params_, "geometry.speed");
  o.vessel_omega = vessel_omega_;
  auto walls = tank_particle_walls(parts_, o);
  particle_walls_ = walls.size();
  for (const auto& w : walls)
    if (w.field) particle_wall_bytes_ += w.field->memory_bytes();
  state.particle_walls.insert(state.particle_walls.end(), walls.begin(), walls.end());
  particle_wall_seconds_ = seconds_since(t0);
}

void TankGeometry::classify(const Grid& g) {
  const std::size_t n = g.padded_size();
  fluid_.assign(n, 0);
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const auto c = static_cast<std::size_t>(g.index(i, j, k));
        fluid_[c] = voxels_.solid[c] < 0.5;
      }
  auto face_open = [&](int d, std::size_t f) {
    const auto lo = f - static_cast<std::size_t>(g.stride(d));
    return fluid_[lo] && fluid_[f] && voxels_.open_face[static_cast<std::size_t>(d)][f] >= 0.5;
  };
  // Keep the fluid cells connected to an open side (or, in a closed box, the largest
  // connected body); close every other pocket.
  const FluidBoundaries bc = FluidBoundaries::from_case(params_);
  std::vector<int> label(n, -1);
  std::vector<std::size_t> stack;
  int best = -1;
  long best_size = -1;
  bool best_open = false;
  int next = 0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const auto seed = static_cast<std::size_t>(g.index(i, j, k));
        if (!fluid_[seed] || label[seed] >= 0) continue;
        long size = 0;
        bool touches_open = false;
        label[seed] = next;
        stack.assign(1, seed);
        while (!stack.empty()) {
          const std::size_t c = stack.back();
          stack.pop_back();
          ++size;
          const long cl = static_cast<long>(c);
          const int ci = static_cast<int>(cl % g.stride(1)) - g.ghost();
          const int cj = static_cast<int>((cl % g.stride(2)) / g.stride(1)) - g.ghost();
          const int ck = static_cast<int>(cl / g.stride(2)) - g.ghost();
          const int ijk[3] = {ci, cj, ck};
          for (int d = 0; d < 3; ++d) {
            if (bc.side[static_cast<std::size_t>(2 * d)] == FluidSide::open && ijk[d] == 0) touches_open = true;
            if (bc.side[static_cast<std::size_t>(2 * d + 1)] == FluidSide::open && ijk[d] == g.n(d) - 1) touches_open = true;
            const auto sd = static_cast<std::size_t>(g.stride(d));
            if (ijk[d] + 1 < g.n(d) && face_open(d, c + sd) && label[c + sd] < 0) label[c + sd] = next, stack.push_back(c + sd);
            if (ijk[d] > 0 && face_open(d, c) && label[c - sd] < 0) label[c - sd] = next, stack.push_back(c - sd);
          }
        }
        // prefer a body that reaches an open side, then the larger one
        if ((touches_open && !best_open) || (touches_open == best_open && size > best_size))
          best = next, best_size = size, best_open = touches_open;
        ++next;
      }
  double kept = 0.0, true_open = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const auto c = static_cast<std::size_t>(g.index(i, j, k));
        if (fluid_[c] && label[c] != best) fluid_[c] = 0;
        kept += fluid_[c];
        true_open += 1.0 - voxels_.solid[c];
      }
  staircase_error_ = true_open > 0 ? (kept - true_open) / true_open : 0.0;
  for (int d = 0; d < 3; ++d) {
    open_[static_cast<std::size_t>(d)] = g.make_field(0.0);
    Index3 hi = g.cells();
    hi[static_cast<std::size_t>(d)] += 1;
    for (int k = 0; k < hi[2]; ++k)
      for (int j = 0; j < hi[1]; ++j)
        for (int i = 0; i < hi[0]; ++i) {
          const auto f = static_cast<std::size_t>(g.index(i, j, k));
          const int ijk[3] = {i, j, k};
          const bool boundary = ijk[d] == 0 || ijk[d] == g.n(d);
          // boundary faces: open when their interior cell is fluid (the side's own
          // condition applies there)
          const auto lo = f - static_cast<std::size_t>(g.stride(d));
          const bool open = boundary ? (ijk[d] == 0 ? fluid_[f] : fluid_[lo]) != 0 : face_open(d, f);
          open_[static_cast<std::size_t>(d)][f] = open ? 1.0 : 0.0;
        }
  }
}

void TankGeometry::initialize(State& state) {
  // no liquid in solid cells (the initial shape knows nothing of solids)
  // (a turning vessel keeps it: its solid moves as a rigid body of fluid that trades
  // liquid with the cells along the wall, so it starts with the level of the rest)
  if (vessel_omega_ != 0.0) return;
  auto& alpha = state.fields.get("alpha");
  for (std::size_t c = 0; c < alpha.size(); ++c)
    if (!fluid_[c]) alpha[c] = 0.0;
}

void TankGeometry::apply_open_fractions(State& state) const {
  for (int d = 0; d < 3; ++d) {
    auto& open = state.fields.get(TwoPhaseFlow::open_fraction_name(d));
    for (std::size_t f = 0; f < open.size(); ++f) open[f] = std::min(open[f], open_[static_cast<std::size_t>(d)][f]);
  }
}

void TankGeometry::register_turning_vessel(State& state) const {
  // A turning vessel: its faces stay closed, and every closed face holds the velocity of
  // the turning solid, those between fluid and solid cells included. Moving only the
  // faces inside the solid was tried first: the static staircase of a round wall then
  // acts as a ring of small baffles and held the liquid at a quarter of the wall's speed
  // (20 cells across). The solid's velocity comes from a stream function on the cell
  // corners, psi = -omega F(r) / 2 with F = r^2 up to R + h (solid-body rotation through
  // the wall and the floor beneath) tapering smoothly to a constant by R + 3h, so that it
  // is zero at the sides of the box: differences of psi make it exactly divergence-free
  // in every cell of the MAC grid, which keeps the VOF bounded where it carries liquid
  // through the solid next to the wall.
  const Grid& g = state.grid;
  const Vec3 axis = parts_.vessel.bottom_centre;
  const double h = g.h(), R = 0.5 * parts_.vessel.diameter;
  const double r1 = R + h;
  double room = std::numeric_limits<double>::max();
  for (int d = 0; d < 2; ++d)
    room = std::min({room, axis[d] - g.origin()[d], g.origin()[d] + g.extent()[d] - axis[d]});
  const double r2 = std::min(R + 3.0 * h, room - 0.5 * h);
  if (!(r2 > r1 + 0.5 * h))
    params_.fail("geometry.vessel_speed", "a turning vessel needs two cells of solid between its wall and the sides of the box");
  // F(r) = r^2 to r1; F' = 2 r s(r) with s falling from 1 to 0 as a half cosine to r2
  const auto F = [r1, r2](double r) {
    if (r <= r1) return r * r;
    const double top = std::min(r, r2);
    const int n = 64;
    double sum = 0.0;
    for (int m = 0; m < n; ++m) {
      const double q = r1 + (m + 0.5) * (top - r1) / n;
      sum += 2.0 * q * 0.5 * (1.0 + std::cos(3.14159265358979323846 * (q - r1) / (r2 - r1)));
    }
    return r1 * r1 + sum * (top - r1) / n;
  };
  const auto psi = [&](int i, int j) {
    const double x = g.origin()[0] + i * h - axis[0], y = g.origin()[1] + j * h - axis[1];
    return -0.5 * vessel_omega_ * F(std::hypot(x, y));
  };
  std::vector<double> corner(static_cast<std::size_t>((g.nx() + 1) * (g.ny() + 1)));
  for (int j = 0; j <= g.ny(); ++j)
    for (int i = 0; i <= g.nx(); ++i) corner[static_cast<std::size_t>(i + (g.nx() + 1) * j)] = psi(i, j);
  const auto at = [&](int i, int j) { return corner[static_cast<std::size_t>(i + (g.nx() + 1) * j)]; };
  for (int d = 0; d < 3; ++d) {
    auto& us = state.fields.add(g, TwoPhaseFlow::solid_velocity_name(d), FieldLocation(1 + d), false);
    std::fill(us.begin(), us.end(), 0.0);
    if (d == 2) continue;  // the solid turns in the horizontal plane
    for (int k = 0; k < g.nz(); ++k)
      for (int j = 0; j < g.ny() + (d == 1); ++j)
        for (int i = 0; i < g.nx() + (d == 0); ++i) {
          // u_x = d psi / dy on x-faces, u_y = -d psi / dx on y-faces
          us[static_cast<std::size_t>(g.index(i, j, k))] = d == 0 ? (at(i, j + 1) - at(i, j)) / h : -(at(i + 1, j) - at(i, j)) / h;
        }
  }
}

TankGeometry::SurfaceHeights TankGeometry::surface_heights(const State& state) const {
  // The liquid surface of each column inside the vessel: the bottom of its lowest fluid
  // cell plus the liquid its fluid cells hold (alpha h each). The centre is the mean
  // over the columns within h of the axis, the wall the mean over the ring of columns
  // between 2h and h inside the wall.
  const Grid& g = state.grid;
  const auto& alpha = state.fields.get("alpha");
  const Vec3 axis = parts_.vessel.bottom_centre;
  const double R = 0.5 * parts_.vessel.diameter, h = g.h();
  double centre = 0.0, wall = 0.0;
  int nc = 0, nw = 0;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) {
      const Vec3 x = g.cell_centre(i, j, 0);
      const double r = std::hypot(x[0] - axis[0], x[1] - axis[1]);
      const bool at_centre = r <= h, at_wall = r >= R - 2.0 * h && r <= R - h;
      if (!at_centre && !at_wall) continue;
      double liquid = 0.0, bottom = -1.0;
      for (int k = 0; k < g.nz(); ++k) {
        const std::size_t c = static_cast<std::size_t>(g.index(i, j, k));
        if (!fluid_[c]) continue;
        if (bottom < 0.0) bottom = g.origin()[2] + k * h;
        liquid += std::clamp(alpha[c], 0.0, 1.0) * h;
      }
      if (bottom < 0.0) continue;
      if (at_centre) centre += bottom + liquid, ++nc;
      else wall += bottom + liquid, ++nw;
    }
  SurfaceHeights s;
  s.valid = nc > 0 && nw > 0;
  if (s.valid) s.centre = centre / nc, s.wall = wall / nw;
  return s;
}

void TankGeometry::diagnostics(const State& state, Diagnostics& out) const {
  const Grid& g = state.grid;
  double solid = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) solid += voxels_.solid[static_cast<std::size_t>(g.index(i, j, k))];
  out.emplace_back("solid_volume", solid * g.cell_volume());
  out.emplace_back("staircase_volume_error", staircase_error_);
  out.emplace_back("voxelise_seconds", voxelise_seconds_);
  if (state.fields.has("alpha")) {
    // the vortex depth: wall-minus-centre height of the free surface
    const SurfaceHeights s = surface_heights(state);
    if (s.valid) {
      out.emplace_back("surface_centre_z", s.centre);
      out.emplace_back("surface_wall_z", s.wall);
      out.emplace_back("vortex_depth", s.wall - s.centre);
    }
  }
}

}  // namespace demvof::geometry
