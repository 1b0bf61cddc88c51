#include "geometry/tank_geometry_module.hpp"

#include <memory>

#include "common/timer.hpp"
#include "geometry/surface_view.hpp"
#include "fluid/fluid_boundary.hpp"
#include "fluid/two_phase_flow.hpp"

namespace demvof::geometry {

TankGeometry::TankGeometry(const CaseParameters& p) : params_(p) {}

std::string TankGeometry::description() const { return describe(parts_); }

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
  auto& alpha = state.fields.get("alpha");
  for (std::size_t c = 0; c < alpha.size(); ++c)
    if (!fluid_[c]) alpha[c] = 0.0;
}

void TankGeometry::prepare(State& state) {
  for (int d = 0; d < 3; ++d) {
    auto& open = state.fields.get(TwoPhaseFlow::open_fraction_name(d));
    for (std::size_t f = 0; f < open.size(); ++f) open[f] = std::min(open[f], open_[static_cast<std::size_t>(d)][f]);
  }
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
}

}  // namespace demvof::geometry
