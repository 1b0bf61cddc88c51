#pragma once
// The plane channel at Re_tau = 395 (cases/validation/channel-re395.toml) run to a steady
// state, its profile in wall units, and the DNS it is compared with; shared by the tests
// and the validation report.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "case/case_loader.hpp"
#include "fluid/two_phase_flow.hpp"
#include "solver/case_setup.hpp"
#include "turbulence/turbulence_module.hpp"

namespace demvof {

inline std::string channel_path() { return std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/channel-re395.toml"; }

struct ChannelProfile {
  std::vector<double> y_plus, u_plus, uu, vv, ww, uv;  // first half of the channel, wall units
  double bulk_plus = 0.0, centre_plus = 0.0;
  double stress_balance = 0.0;  // largest |div(stress) / (rho g) + 1| over the cells
};

inline ChannelProfile run_channel(const std::string& out_dir, const std::string& model, double end, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"turbulence.model=\"" + model + "\"", "time.end=" + std::to_string(end),
                                "output.interval=" + std::to_string(end), "output.progress_interval=1000"};
  o.insert(o.end(), extra.begin(), extra.end());
  const CaseParameters p = load_case_file(case_schema(), channel_path(), o);
  auto sim = make_simulation(p, out_dir);
  sim->start();
  while (sim->state().time < end - 1e-12) sim->advance_one_step();
  const State& s = sim->state();
  const Grid& g = s.grid;
  const double nu = p.real("fluid.liquid_viscosity") / p.real("fluid.liquid_density");
  const double delta = 0.5 * g.extent()[2];
  const double utau = std::sqrt(p.vec3("physics.gravity")[0] * delta);
  const auto& u = s.fields.get("u_x");
  ChannelProfile r;
  double sum = 0.0;
  for (int k = 0; k < g.nz(); ++k) {
    const double uk = u[static_cast<std::size_t>(g.index(0, 0, k))];
    sum += uk;
    if (k >= g.nz() / 2) continue;
    const double y = (k + 0.5) * g.h();
    r.y_plus.push_back(y * utau / nu);
    r.u_plus.push_back(uk / utau);
    if (model == "rsm") {
      const auto at = [&](int c) { return s.fields.get(TurbulenceModule::stress_name(c))[static_cast<std::size_t>(g.index(0, 0, k))] / (utau * utau); };
      // the flow is along x, the walls normal to z: DNS u, v (wall-normal), w are our x, z, y
      r.uu.push_back(at(0));
      r.vv.push_back(at(2));
      r.ww.push_back(at(1));
      r.uv.push_back(at(4));
    }
  }
  // the stress acceleration the particles' stress force reads: in the steady channel
  // div(tau - rho <u'u'>) / rho balances the driving force exactly
  if (p.boolean("coupling.stress_force")) {
    const auto& a = s.fields.get(TwoPhaseFlow::stress_acceleration_name(0));
    for (int k = 0; k < g.nz(); ++k)
      r.stress_balance = std::max(r.stress_balance, std::abs(a[static_cast<std::size_t>(g.index(0, 0, k))] / p.vec3("physics.gravity")[0] + 1.0));
  }
  r.bulk_plus = sum / g.nz() / utau;
  r.centre_plus = r.u_plus.back();
  return r;
}

// Moser, Kim & Mansour (1999), Re_tau = 392.24, rows of chan395.means / chan395.reystress
// (y+, U+, <uu>+, <vv>+, <ww>+, <uv>+); U_b+ = 17.545 integrates the mean profile.
struct DnsRow {
  double y_plus, u_plus, uu, vv, ww, uv;
};
constexpr DnsRow kMkm395[] = {{29.858, 13.479, 5.6767, 0.69554, 1.6344, -0.82184},  {50.958, 14.902, 3.9106, 0.95626, 1.6439, -0.83044},
                              {101.61, 16.576, 2.6883, 0.94459, 1.4035, -0.72012},  {150.92, 17.664, 2.1682, 0.81285, 1.1202, -0.60551},
                              {198.91, 18.535, 1.7591, 0.67417, 0.87042, -0.47269}, {301.61, 19.758, 0.95377, 0.47268, 0.51971, -0.22605},
                              {392.24, 20.133, 0.62024, 0.41160, 0.40179, 0.0}};
constexpr double kMkmBulk = 17.545;

inline DnsRow dns_at(double y_plus) {
  const std::size_t n = sizeof(kMkm395) / sizeof(kMkm395[0]);
  for (std::size_t m = 0; m + 1 < n; ++m) {
    const DnsRow& a = kMkm395[m];
    const DnsRow& b = kMkm395[m + 1];
    if (y_plus < a.y_plus || y_plus > b.y_plus) continue;
    const double f = (y_plus - a.y_plus) / (b.y_plus - a.y_plus);
    const auto mix = [f](double p, double q) { return p + f * (q - p); };
    return {y_plus, mix(a.u_plus, b.u_plus), mix(a.uu, b.uu), mix(a.vv, b.vv), mix(a.ww, b.ww), mix(a.uv, b.uv)};
  }
  return {y_plus, NAN, NAN, NAN, NAN, NAN};  // outside the rows
}

}  // namespace demvof
