#include "geometry/rotating_impeller.hpp"

#include <CGAL/bounding_box.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "geometry/surface_view.hpp"
#include "solver/state.hpp"

namespace demvof::geometry {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

RotatingImpeller::RotatingImpeller(const CaseParameters& p) : params_(p) {
  omega_ = signed_speed(p, "geometry.speed");
  rho_l_ = p.real("fluid.liquid_density");
  rho_g_ = p.real("fluid.gas_density");
}

std::string RotatingImpeller::description() const {
  std::ostringstream s;
  s << "immersed rotating impeller, " << omega_ * 60.0 / (2.0 * kPi) << " rpm (direct forcing, distance grid "
    << frame_n_[0] << " x " << frame_n_[1] << " x " << frame_n_[2] << " at " << frame_h_ << " m)";
  return s.str();
}

double RotatingImpeller::angle(double t) const { return std::fmod(omega_ * t, 2.0 * kPi); }

Vec3 RotatingImpeller::to_frame(const Vec3& x, double theta) const {
  const double c = std::cos(theta), s = std::sin(theta);
  const double dx = x[0] - axis_[0], dy = x[1] - axis_[1];
  // rotate by -theta: the impeller turned by +theta, so its frame sees the point turned back
  return Vec3(axis_[0] + c * dx + s * dy, axis_[1] - s * dx + c * dy, x[2]);
}

void RotatingImpeller::setup(State& state) {
  const Grid& g = state.grid;
  parts_ = build_tank(params_, g);
  axis_ = parts_.vessel.bottom_centre;
  const auto bb = CGAL::bounding_box(parts_.impeller_mesh.points().begin(), parts_.impeller_mesh.points().end());
  frame_h_ = 0.5 * g.h();
  band_ = 4.0 * g.h();
  const Vec3 lo(bb.xmin(), bb.ymin(), bb.zmin()), hi(bb.xmax(), bb.ymax(), bb.zmax());
  frame_origin_ = lo - Vec3::Constant(band_);
  for (int d = 0; d < 3; ++d) frame_n_[static_cast<std::size_t>(d)] = static_cast<int>(std::ceil((hi[d] - lo[d] + 2 * band_) / frame_h_));
  const Grid frame(frame_n_, frame_h_, frame_origin_, {BoundaryKind::wall, BoundaryKind::wall, BoundaryKind::wall});
  const std::vector<double> sdf = signed_distance(parts_.impeller_mesh, frame, band_ / frame_h_);
  // keep the interior values only, in a plain (nx, ny, nz) array sampled at cell centres
  frame_sdf_.resize(static_cast<std::size_t>(frame.cell_count()));
  std::size_t m = 0;
  for (int k = 0; k < frame.nz(); ++k)
    for (int j = 0; j < frame.ny(); ++j)
      for (int i = 0; i < frame.nx(); ++i) frame_sdf_[m++] = sdf[static_cast<std::size_t>(frame.index(i, j, k))];
  reach_ = 0.5 * parts_.impeller.diameter + g.h();
  z_lo_ = bb.zmin() - g.h();
  z_hi_ = bb.zmax() + g.h();
  // a parametric impeller's shaft is a column up to the rim; an STL impeller's own shaft
  // is part of its mesh and so of the distance grid
  has_shaft_ = parts_.has_shaft;
  shaft_radius_ = 0.5 * parts_.impeller.shaft_diameter;
  shaft_from_ = bb.zmax() - g.h();
  shaft_to_ = has_shaft_ ? vessel_top_z(parts_.vessel) : z_hi_;
  const FieldLocation face_at[3] = {FieldLocation::face_x, FieldLocation::face_y, FieldLocation::face_z};
  // checkpointed: a restart's first step must see the blades where the last step left them
  for (int d = 0; d < 3; ++d) state.fields.add(g, impeller_face_name(d), face_at[d], true);
  for (int c = 0; c < 2; ++c) state.fields.add(g, impeller_velocity_name(c), FieldLocation::cell, true);
  state.velocity_forcing.push_back([this](State& s, double dt) { force(s, dt); });
  // for in-situ visualisation: the impeller (and shaft) turned to the angle at that time
  std::vector<const Mesh*> meshes{&parts_.impeller_mesh};
  if (has_shaft_) meshes.push_back(&parts_.shaft_mesh);
  auto at_rest = std::make_shared<SurfaceView>(surface_view(meshes));
  state.surfaces.push_back({"impeller", [this, at_rest](double t) { return rotated(*at_rest, angle(t), axis_[0], axis_[1]); }});
}

double RotatingImpeller::frame_distance(const Vec3& x) const {
  // trilinear interpolation between cell centres of the frame grid
  double f[3];
  int i0[3];
  for (int d = 0; d < 3; ++d) {
    const double q = (x[d] - frame_origin_[d]) / frame_h_ - 0.5;
    const int n = frame_n_[static_cast<std::size_t>(d)];
    if (q < 0.0 || q > n - 1) return band_;
    i0[d] = std::min(static_cast<int>(q), n - 2);
    f[d] = q - i0[d];
  }
  auto at = [&](int a, int b, int c) {
    return frame_sdf_[static_cast<std::size_t>(a + frame_n_[0] * (b + static_cast<long>(frame_n_[1]) * c))];
  };
  double v = 0.0;
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a)
        v += (a ? f[0] : 1 - f[0]) * (b ? f[1] : 1 - f[1]) * (c ? f[2] : 1 - f[2]) * at(i0[0] + a, i0[1] + b, i0[2] + c);
  return v;
}

void RotatingImpeller::force(State& state, double dt) {
  const Grid& g = state.grid;
  const double theta = angle(state.time + dt);  // where the impeller is at the end of the step
  const auto& alpha = state.fields.get("alpha");
  const double h = g.h(), half = 0.5 * h;
  double torque = 0.0;
  long forced = 0;
  // only the box around the impeller's reach and the shaft column is visited
  Index3 lo{0, 0, 0}, top{0, 0, 0};
  const double zmin[3] = {axis_[0] - reach_, axis_[1] - reach_, z_lo_};
  const double zmax[3] = {axis_[0] + reach_, axis_[1] + reach_, std::max(z_hi_, shaft_to_)};
  for (int d = 0; d < 3; ++d) {
    lo[static_cast<std::size_t>(d)] = std::clamp(static_cast<int>(std::floor((zmin[d] - g.origin()[d]) / h)) - 1, 0, g.n(d));
    top[static_cast<std::size_t>(d)] = std::clamp(static_cast<int>(std::ceil((zmax[d] - g.origin()[d]) / h)) + 2, 0, g.n(d) + 1);
  }
  for (int c = 0; c < 2; ++c) {  // omega x r has no z component
    auto& u = state.fields.get(c == 0 ? "u_x" : "u_y");
    double* mark = state.fields.get(impeller_face_name(c)).data();
    double* blade = state.fields.get(impeller_velocity_name(c)).data();
    const long sc = g.stride(c);
    Index3 hi = top;
    for (int d = 0; d < 3; ++d)
      hi[static_cast<std::size_t>(d)] = std::min(hi[static_cast<std::size_t>(d)], g.n(d) + (d == c ? 1 : 0));
#pragma omp parallel for collapse(2) reduction(+ : torque, forced)
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) {
          Vec3 x = g.cell_centre(i, j, k);
          const long f = g.index(i, j, k);
          if (i < g.nx() && j < g.ny() && k < g.nz())
            blade[f] = c == 0 ? -omega_ * (x[1] - axis_[1]) : omega_ * (x[0] - axis_[0]);  // at the cell centre
          x[c] -= half;  // the face centre
          const double rx = x[0] - axis_[0], ry = x[1] - axis_[1];
          const double r = std::hypot(rx, ry);
          const bool in_shaft = has_shaft_ && r <= shaft_radius_ + half && x[2] >= shaft_from_ && x[2] <= shaft_to_;
          bool solid = in_shaft;
          if (!solid && r <= reach_ && x[2] >= z_lo_ && x[2] <= z_hi_) solid = frame_distance(to_frame(x, theta)) < half;
          mark[f] = solid ? 1.0 : 0.0;
          if (!solid) continue;
          const double us = c == 0 ? -omega_ * ry : omega_ * rx;  // (omega z) x r
          const double rho = 0.5 * ((rho_g_ + (rho_l_ - rho_g_) * alpha[f - sc]) + (rho_g_ + (rho_l_ - rho_g_) * alpha[f]));
          const double fc = rho * (us - u[f]) / dt;  // force per volume on the fluid
          torque += (c == 0 ? -ry * fc : rx * fc) * h * h * h;
          u[f] = us;
          ++forced;
        }
  }
  // w = 0 on the impeller's z-faces (omega x r is horizontal)
  auto& w = state.fields.get("u_z");
  double* mark_z = state.fields.get(impeller_face_name(2)).data();
  const int kz = std::min(top[2], g.nz() + 1), jy = std::min(top[1], g.ny()), ix = std::min(top[0], g.nx());
#pragma omp parallel for collapse(2)
  for (int k = lo[2]; k < kz; ++k)
    for (int j = lo[1]; j < jy; ++j)
      for (int i = lo[0]; i < ix; ++i) {
        Vec3 x = g.cell_centre(i, j, k);
        x[2] -= half;
        const double r = std::hypot(x[0] - axis_[0], x[1] - axis_[1]);
        const long f = g.index(i, j, k);
        mark_z[f] = 0.0;
        if (r > reach_ || x[2] < z_lo_ || x[2] > z_hi_) continue;
        if (frame_distance(to_frame(x, theta)) < half) w[f] = 0.0, mark_z[f] = 1.0;
      }
  torque_ = torque;
  forced_faces_ = forced;
}

void RotatingImpeller::diagnostics(const State& state, Diagnostics& out) const {
  const double N = std::abs(omega_) / (2.0 * kPi), D = parts_.impeller.diameter;
  out.emplace_back("torque", torque_);
  out.emplace_back("power_number", N > 0 ? 2.0 * kPi * N * std::abs(torque_) / (rho_l_ * N * N * N * std::pow(D, 5)) : 0.0);
  out.emplace_back("impeller_angle", angle(state.time));
  out.emplace_back("forced_faces", static_cast<double>(forced_faces_));
}

}  // namespace demvof::geometry
