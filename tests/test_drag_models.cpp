// Drag correlations against their published forms, evaluated independently here: the
// Stokes limit of every model (slip = 0 included), Schiller-Naumann Cd and terminal
// settling, Di Felice and Beetstra against the direct formulas and hindered settling,
// the Ergun and Wen-Yu branches of Gidaspow and its jump at eps = 0.8, Tenneti-Garg-
// Subramaniam against its published form and against Beetstra, and the names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "coupling/drag_law.hpp"

using namespace demvof::coupling;

namespace {
constexpr double kRho = 1000.0;  // kg/m^3
constexpr double kMu = 1e-3;     // Pa s
constexpr double kD = 1e-3;      // m
constexpr double kPi = std::numbers::pi;

/// A registered law by name.
const DragLaw& law(std::string_view name) { return find_drag_law(name); }
/// Every registered law.
std::vector<std::reference_wrapper<const DragLaw>> all_laws() {
  std::vector<std::reference_wrapper<const DragLaw>> laws;
  for (const DragLaw* m : drag_laws()) laws.emplace_back(*m);
  return laws;
}
std::string to_string(const DragLaw& m) { return std::string(m.name); }

/// The particle at single-particle Reynolds number re = rho |u-v| d / mu.
DragInput at_re(double re, double eps) { return {kRho, kMu, kD, re * kMu / (kRho * kD), eps}; }
/// The particle at superficial Reynolds number re_s = eps rho |u-v| d / mu.
DragInput at_superficial_re(double re_s, double eps) { return at_re(re_s / eps, eps); }

double stokes_beta(const DragInput& in) { return 3.0 * kPi * in.mu_f * in.diameter; }
double ratio(const DragLaw& m, const DragInput& in) { return drag_coefficient(m, in) / stokes_beta(in); }
double particle_volume(double d) { return kPi * d * d * d / 6.0; }

/// Ratio to Stokes as Re -> 0 at eps = 1: Di Felice's Cd Re -> 4.8^2 = 23.04, not 24.
double stokes_limit(const DragLaw& m) { return &m == &law("di_felice") ? 23.04 / 24.0 : 1.0; }

/// Published Beetstra et al. (2007) normalised drag, written directly (Re > 0 only).
double beetstra_published(double eps, double re) {
  const double phi = 1.0 - eps;
  return 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi)) +
         0.413 * re / (24.0 * eps * eps) * (1.0 / eps + 3.0 * eps * phi + 8.4 * std::pow(re, -0.343)) /
             (1.0 + std::pow(10.0, 3.0 * phi) * std::pow(re, -(1.0 + 4.0 * phi) / 2.0));
}

/// Schiller-Naumann terminal speed of a sphere by bisection on beta(v) v = (rho_p - rho_f) V_p g.
double terminal_speed(double d, double rho_p, double rho_f, double mu) {
  const double weight = (rho_p - rho_f) * particle_volume(d) * 9.81;
  double lo = 0.0;
  double hi = weight / (3.0 * kPi * mu * d);  // Stokes speed: SN drag is never below Stokes
  for (int i = 0; i < 200; ++i) {
    const double v = 0.5 * (lo + hi);
    const double beta = drag_coefficient(law("schiller_naumann"), {rho_f, mu, d, v, 1.0});
    (beta * v < weight ? lo : hi) = v;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

TEST(DragModels, EveryModelTendsToItsStokesLimitAtEpsOne) {
  for (const DragLaw& m : all_laws()) {
    SCOPED_TRACE(to_string(m));
    // Leading corrections at Re = 1e-8: 0.15 Re^0.687 = 5e-7 (Schiller-Naumann, Wen-Yu),
    // 0.96 * 2 * 0.63 sqrt(Re) / 4.8 = 2.5e-5 (Di Felice), ~0.15 Re^1.157 (Beetstra).
    EXPECT_NEAR(ratio(m, at_re(1e-8, 1.0)), stokes_limit(m), 3e-5);
    const double at_rest = ratio(m, at_re(0.0, 1.0));
    ASSERT_TRUE(std::isfinite(at_rest));
    EXPECT_NEAR(at_rest, stokes_limit(m), 1e-14);
  }
}

TEST(DragModels, PositiveAndFiniteOverTheWholeInputRange) {
  for (const DragLaw& m : all_laws())
    for (double eps : {0.05, 0.2, 0.4, 0.6, 0.79999999, 0.8, 0.95, 1.0 - 1e-15, 1.0})
      for (double re : {0.0, 1e-300, 1e-12, 1e-6, 1e-2, 1.0, 10.0, 100.0, 999.999, 1000.0, 1e4, 1e6}) {
        const double beta = drag_coefficient(m, at_re(re, eps));
        EXPECT_TRUE(std::isfinite(beta) && beta > 0.0) << to_string(m) << " eps " << eps << " Re " << re;
      }
}

TEST(DragModels, ReynoldsNumberConventions) {
  const DragInput in = at_re(20.0, 0.5);
  EXPECT_DOUBLE_EQ(drag_reynolds(law("stokes"), in), 20.0);
  EXPECT_DOUBLE_EQ(drag_reynolds(law("schiller_naumann"), in), 20.0);
  for (const char* m : {"di_felice", "gidaspow", "beetstra", "tenneti_garg_subramaniam"})
    EXPECT_DOUBLE_EQ(drag_reynolds(law(m), in), 10.0) << m;
}

TEST(DragModels, StokesIsThreePiMuDAtAnyEps) {
  for (double eps : {0.3, 1.0})
    for (double re : {0.0, 500.0}) EXPECT_DOUBLE_EQ(ratio(law("stokes"), at_re(re, eps)), 1.0);
}

TEST(DragModels, SchillerNaumannDragCoefficient) {
  // Cd from F = (1/2) Cd rho (pi d^2/4) |u-v|^2 = beta |u-v|
  auto cd = [](double re) {
    const DragInput in = at_re(re, 0.7);  // eps must not matter for a single particle
    return 8.0 * drag_coefficient(law("schiller_naumann"), in) / (kPi * kRho * kD * kD * in.slip);
  };
  for (double re : {1.0, 10.0, 100.0, 999.999})
    EXPECT_NEAR(cd(re), 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)), 1e-12 * cd(re)) << "Re " << re;
  for (double re : {1000.0, 2000.0, 1e5}) EXPECT_NEAR(cd(re), 0.44, 1e-12) << "Re " << re;
  // the two branches meet to 0.4 % at Re = 1000
  EXPECT_NEAR(cd(999.999) / cd(1000.0), 1.0, 0.004);
}

TEST(DragModels, SchillerNaumannTerminalSettlingReynolds) {
  // a 0.1 mm sphere of density 2500 in a liquid of density 1000; the paper's Re per viscosity
  const double mu[] = {2e-3, 8e-4, 2e-4, 4e-5};
  const double paper[] = {0.20, 1.09, 11.34, 107.0};
  for (int i = 0; i < 4; ++i) {
    const double v = terminal_speed(1e-4, 2500.0, 1000.0, mu[i]);
    const double re = 1000.0 * v * 1e-4 / mu[i];
    std::printf("terminal settling mu = %.0e Pa s: v = %.6e m/s, Re = %.4f (paper %.2f, %+.2f %%)\n", mu[i], v, re,
                paper[i], 100.0 * (re / paper[i] - 1.0));
    EXPECT_NEAR(re, paper[i], 0.03 * paper[i]) << "mu " << mu[i];
  }
}

TEST(DragModels, DiFeliceMatchesThePublishedForm) {
  for (double eps : {0.4, 0.6, 0.9, 1.0})
    for (double re_s : {1e-3, 0.5, 31.6, 500.0, 5e4}) {
      const DragInput in = at_superficial_re(re_s, eps);
      const double cd = std::pow(0.63 + 4.8 / std::sqrt(re_s), 2);
      const double chi = 3.7 - 0.65 * std::exp(-std::pow(1.5 - std::log10(re_s), 2) / 2.0);
      const double force = 0.5 * cd * kRho * kPi * kD * kD / 4.0 * eps * eps * in.slip * in.slip * std::pow(eps, -chi);
      const double beta = drag_coefficient(law("di_felice"), in);
      EXPECT_NEAR(beta * in.slip, force, 1e-12 * force) << "eps " << eps << " Re_s " << re_s;
    }
  // Re_s -> 0: chi -> 3.7 and beta -> 0.96 * 3 pi mu d * eps^-2.7
  EXPECT_NEAR(ratio(law("di_felice"), at_re(0.0, 0.5)), 0.96 * std::pow(0.5, -2.7), 1e-12);
}

TEST(DragModels, BeetstraMatchesThePublishedForm) {
  for (double eps : {0.35, 0.5, 0.7, 0.9, 1.0})
    for (double re_s : {1e-4, 0.3, 7.0, 120.0, 1000.0}) {
      const double expected = eps * beetstra_published(eps, re_s);
      EXPECT_NEAR(ratio(law("beetstra"), at_superficial_re(re_s, eps)), expected, 1e-12 * expected)
          << "eps " << eps << " Re_s " << re_s;
    }
  // Re = 0: the van der Hoef et al. (2005) Stokes-flow part only; F_B(1, 0) = 1
  for (double eps : {0.4, 0.8, 1.0}) {
    const double phi = 1.0 - eps;
    const double f0 = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
    EXPECT_NEAR(ratio(law("beetstra"), at_re(0.0, eps)), eps * f0, 1e-13 * f0) << "eps " << eps;
  }
}

/// Published Tenneti, Garg & Subramaniam (2011) normalised total force, eq. 9 there,
/// written with the solid fraction phi and the superficial Reynolds number re.
double tgs_published(double phi, double re) {
  const double e = 1.0 - phi;
  return (1.0 + 0.15 * std::pow(re, 0.687)) / std::pow(e, 3) + 5.81 * phi / std::pow(e, 3) +
         0.48 * std::pow(phi, 1.0 / 3.0) / std::pow(e, 4) + std::pow(phi, 3) * re * (0.95 + 0.61 * std::pow(phi, 3) / (e * e));
}

TEST(DragModels, TennetiGargSubramaniamMatchesThePublishedForm) {
  // beta / (3 pi mu d) = eps^2 F: F is per superficial slip and includes the mean pressure
  // gradient's share (F_total = F_drag / eps), which the coupling applies itself
  const DragLaw& tgs = law("tenneti_garg_subramaniam");
  for (double phi : {0.1, 0.2, 0.3, 0.4, 0.5})
    for (double re_m : {0.01, 1.0, 10.0, 100.0, 300.0}) {
      const double eps = 1.0 - phi;
      const double expected = eps * eps * tgs_published(phi, re_m);
      EXPECT_NEAR(ratio(tgs, at_superficial_re(re_m, eps)), expected, 1e-12 * expected) << "phi " << phi << " Re_m " << re_m;
    }
  // evaluated by hand: phi = 0.3, Re_m = 100 gives F = 13.2620 + 6.4199 + 2.6558 = 22.3377
  EXPECT_NEAR(ratio(tgs, at_superficial_re(100.0, 0.7)), 0.49 * 22.3377, 1e-4);
  // eps = 1: the single sphere, Schiller-Naumann exactly (Newton's branch included)
  for (double re : {0.0, 1e-6, 1.0, 100.0, 999.0, 1000.0, 1e5})
    EXPECT_DOUBLE_EQ(drag_coefficient(tgs, at_re(re, 1.0)), drag_coefficient(law("schiller_naumann"), at_re(re, 1.0)))
        << "Re " << re;
}

TEST(DragModels, TennetiGargSubramaniamAgreesWithBeetstraWhereTheirDataOverlap) {
  // Two independent fits of simulations of random sphere arrays, immersed-boundary DNS
  // (Tenneti et al.) and lattice Boltzmann (Beetstra et al.): in Stokes flow and at
  // Re_m = 10 they agree to within 10 % over 0.1 <= phi <= 0.5 (TGS lies 6-9 % below in
  // Stokes flow). A normalisation off by a power of eps moves TGS by 10-50 % here.
  for (double phi : {0.1, 0.2, 0.3, 0.4, 0.5})
    for (double re_m : {0.0, 10.0}) {
      const double eps = 1.0 - phi;
      const double tgs = drag_coefficient(law("tenneti_garg_subramaniam"), at_superficial_re(re_m, eps));
      const double bvk = drag_coefficient(law("beetstra"), at_superficial_re(re_m, eps));
      std::printf("phi %.1f Re_m %4.1f: TGS / Beetstra = %.4f\n", phi, re_m, tgs / bvk);
      EXPECT_NEAR(tgs / bvk, 1.0, 0.10) << "phi " << phi << " Re_m " << re_m;
    }
}

TEST(DragModels, DenserSuspensionsHinderMoreAtFixedSuperficialReynolds) {
  for (const char* name : {"di_felice", "beetstra", "tenneti_garg_subramaniam"})
    for (double re_s : {0.0, 1e-3, 0.1, 1.0, 10.0, 100.0, 1000.0}) {
      const DragLaw& m = law(name);
      double prev = drag_coefficient(m, at_superficial_re(re_s, 1.0));
      for (int i = 1; i <= 65; ++i) {
        const double eps = 1.0 - 0.01 * i;  // down to 0.35
        const double beta = drag_coefficient(m, at_superficial_re(re_s, eps));
        EXPECT_GT(beta, prev) << to_string(m) << " Re_s " << re_s << " eps " << eps;
        prev = beta;
      }
    }
}

TEST(DragModels, GidaspowErgunBranch) {
  // per particle beta = K V_p / (1 - eps), K the Ergun exchange coefficient per volume
  for (double eps : {0.3, 0.5, 0.7, 0.79999})
    for (double re : {0.0, 1.0, 50.0, 3000.0}) {
      const DragInput in = at_re(re, eps);
      const double k = 150.0 * (1.0 - eps) * (1.0 - eps) * kMu / (eps * kD * kD) + 1.75 * (1.0 - eps) * kRho * in.slip / kD;
      const double k_model = drag_coefficient(law("gidaspow"), in) * (1.0 - eps) / particle_volume(kD);
      EXPECT_NEAR(k_model, k, 1e-12 * k) << "eps " << eps << " Re " << re;
    }
}

TEST(DragModels, GidaspowWenYuBranchAndSingleParticleLimit) {
  for (double eps : {0.8, 0.9, 0.99})
    for (double re : {0.1, 10.0, 500.0, 5000.0}) {
      const DragInput in = at_re(re, eps);
      const double re_s = eps * re;
      const double cd = re_s < 1000.0 ? 24.0 / re_s * (1.0 + 0.15 * std::pow(re_s, 0.687)) : 0.44;
      const double k = 0.75 * cd * eps * (1.0 - eps) * kRho * in.slip / kD * std::pow(eps, -2.65);
      const double k_model = drag_coefficient(law("gidaspow"), in) * (1.0 - eps) / particle_volume(kD);
      EXPECT_NEAR(k_model, k, 1e-12 * k) << "eps " << eps << " Re " << re;
    }
  // eps = 1: no (1 - eps) left to divide by; Wen-Yu is then Schiller-Naumann exactly
  for (double re : {0.0, 1e-6, 1.0, 100.0, 999.0, 1000.0, 1e5})
    EXPECT_DOUBLE_EQ(drag_coefficient(law("gidaspow"), at_re(re, 1.0)),
                     drag_coefficient(law("schiller_naumann"), at_re(re, 1.0)))
        << "Re " << re;
}

TEST(DragModels, GidaspowIsContinuousExceptItsJumpAtPointEight) {
  for (double re_s : {0.0, 1.0, 10.0, 100.0, 1000.0}) {
    // the jump at fixed superficial Re: Ergun / Wen-Yu at eps = 0.8
    const double below = drag_coefficient(law("gidaspow"), at_superficial_re(re_s, std::nextafter(0.8, 0.0)));
    const double above = drag_coefficient(law("gidaspow"), at_superficial_re(re_s, 0.8));
    const double wen_yu = (re_s < 1000.0 ? 1.0 + 0.15 * std::pow(re_s, 0.687) : 0.44 * re_s / 24.0) * std::pow(0.8, -2.65);
    const double jump = (150.0 * 0.2 + 1.75 * re_s) / (18.0 * 0.8) / wen_yu;
    std::printf("Gidaspow jump at eps = 0.8, Re_s = %g: Ergun / Wen-Yu = %.4f\n", re_s, below / above);
    EXPECT_NEAR(below / above, jump, 1e-9 * jump) << "Re_s " << re_s;
    // elsewhere smooth: steps of 1e-4 in eps change beta by < 0.5 % (|d ln beta/d eps| < 50)
    double prev_eps = 0.3;
    double prev = drag_coefficient(law("gidaspow"), at_superficial_re(re_s, prev_eps));
    for (int i = 1; i <= 7000; ++i) {
      const double eps = 0.3 + 1e-4 * i;
      const double beta = drag_coefficient(law("gidaspow"), at_superficial_re(re_s, eps));
      if (!(prev_eps < 0.8 && eps >= 0.8)) {
        EXPECT_NEAR(beta / prev, 1.0, 0.005) << "Re_s " << re_s << " eps " << eps;
      }
      prev_eps = eps;
      prev = beta;
    }
  }
}

TEST(DragModels, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const DragLaw& m : all_laws()) EXPECT_EQ(&find_drag_law(to_string(m)), &m);
  EXPECT_EQ(to_string(law("schiller_naumann")), "schiller_naumann");
  for (const char* bad : {"ergun", "Stokes", ""}) {
    try {
      find_drag_law(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      for (const DragLaw& m : all_laws()) EXPECT_NE(what.find(to_string(m)), std::string::npos) << what;
    }
  }
}
