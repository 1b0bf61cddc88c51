// LES with the WALE sub-grid viscosity (Nicoud & Ducros 1999): nothing transported, the
// eddy viscosity from the resolved velocity gradient alone; docs/theory.md, "Turbulence".
#include <cmath>
#include <sstream>

#include "turbulence/closure.hpp"
#include "turbulence/closure_support.hpp"

namespace demvof {

namespace {

using namespace turbulence;

class WaleClosure : public TurbulenceClosure {
 public:
  explicit WaleClosure(const TurbulenceConstants& C) : C_(C) {}
  std::string description() const override {
    std::ostringstream s;
    s << "LES, WALE sub-grid viscosity (C_w " << C_.c_w << ")";
    return s.str();
  }
  bool transported() const override { return false; }
  void eddy_viscosity(const State& state, ClosureContext& ctx) override;

 private:
  TurbulenceConstants C_;
};

void WaleClosure::eddy_viscosity(const State& state, ClosureContext& ctx) {
  const Grid& g = state.grid;
  const double cw2 = C_.c_w * C_.c_w * g.h() * g.h();
  const std::array<std::vector<double>, 9>& grad = ctx.grad;
  fill_eddy_viscosity(g, ctx.walls.fluid, ctx.nu, ctx.max_viscosity_ratio, grad, ctx.nut, ctx.step.viscosity_cap,
                      ctx.step.realizability, [&](long, std::size_t u, auto&, double ss, bool&) {
                        // S^d = sym(G G) - 1/3 tr(G G) I
                        double G2[3][3];
                        for (int a = 0; a < 3; ++a)
                          for (int b = 0; b < 3; ++b) {
                            double v = 0.0;
                            for (int m = 0; m < 3; ++m) v += grad[static_cast<std::size_t>(3 * a + m)][u] * grad[static_cast<std::size_t>(3 * m + b)][u];
                            G2[a][b] = v;
                          }
                        const double tr = G2[0][0] + G2[1][1] + G2[2][2];
                        double Sd[3][3];
                        for (int a = 0; a < 3; ++a)
                          for (int b = 0; b < 3; ++b) Sd[a][b] = 0.5 * (G2[a][b] + G2[b][a]) - (a == b ? tr / 3.0 : 0.0);
                        const double sdsd = contract(Sd, Sd);
                        const double den = std::pow(ss, 2.5) + std::pow(sdsd, 1.25);
                        return den > 0.0 ? cw2 * std::pow(sdsd, 1.5) / den : 0.0;
                      });
}

}  // namespace

std::unique_ptr<TurbulenceClosure> make_wale_closure(const TurbulenceConstants& C) { return std::make_unique<WaleClosure>(C); }

}  // namespace demvof
