#pragma once
// Where the walls are, as the turbulence model needs them: which cells hold fluid, which
// of their faces are walls (no-slip box sides and faces the geometry closed), which faces
// a cell scalar may cross, and each fluid cell's distance and unit normal to the nearest
// wall (for the wall-reflection term of the Reynolds-stress model). Built once from the
// face open fractions, so the vessel, its baffles and a fixed impeller are walls alike.
// A turning impeller is not in the open fractions; it acts on the turbulence through
// the velocity it imposes only.
#include <array>
#include <cstdint>
#include <vector>

#include "fluid/fluid_boundary.hpp"
#include "grid/grid.hpp"

namespace demvof {

class State;

struct WallLayout {
  /// Per padded cell: 1 where the cell holds fluid (at least one open face).
  std::vector<std::uint8_t> fluid;
  /// Per padded cell: bit 2d (low side) / 2d+1 (high side) set where that face is a
  /// no-slip wall of a fluid cell.
  std::vector<std::uint8_t> walls;
  /// Per direction, per padded face: 1 where a cell scalar flows and diffuses across
  /// (open, between two fluid cells, not a wall side of the box; periodic sides wrap).
  std::array<std::vector<std::uint8_t>, 3> passable;
  /// Per padded cell: the bits of `walls` that are sides of the box (the others are
  /// faces the geometry closed: a solid cell, or a thin baffle, lies beyond them).
  std::vector<std::uint8_t> box_walls;
  /// Per padded cell: distance (m) to the nearest wall face centre, and the unit normal
  /// pointing from that wall into the fluid; a large distance where there is no wall.
  std::vector<double> wall_distance;
  std::array<std::vector<double>, 3> wall_normal;
  /// Per edge orientation a (the axis the edge runs along), per padded cell: 1 where
  /// the edge at that cell's low corner in the two other axes lies inside the fluid
  /// (the four faces around it pass), 0 on a wall (a solid cell's side, a baffle, a
  /// no-slip or free-slip side of the box). The Reynolds stress is zero on a wall edge.
  std::array<std::vector<std::uint8_t>, 3> edge_in_fluid;
  long wall_cells = 0;

  static WallLayout build(const Grid& g, const FluidBoundaries& bc, const std::array<const std::vector<double>*, 3>& open);
  bool is_wall(long c, int d, int side_high) const { return (walls[static_cast<std::size_t>(c)] >> (2 * d + side_high)) & 1u; }
  bool is_box_wall(long c, int d, int side_high) const { return (box_walls[static_cast<std::size_t>(c)] >> (2 * d + side_high)) & 1u; }
};

}  // namespace demvof
