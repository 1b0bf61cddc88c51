#pragma once
// Tank parts as plain triangle lists for in-situ visualisation (the Catalyst adaptor
// reads State::surfaces and never sees CGAL).
#include <vector>

#include "geometry/mesh_types.hpp"
#include "solver/state.hpp"

namespace demvof::geometry {

/// The meshes as one triangle list (each a separate component).
SurfaceView surface_view(const std::vector<const Mesh*>& meshes);

/// `s` turned by angle_rad (anticlockwise seen from above) about the vertical axis through
/// (axis_x, axis_y).
SurfaceView rotated(const SurfaceView& s, double angle_rad, double axis_x, double axis_y);

}  // namespace demvof::geometry
