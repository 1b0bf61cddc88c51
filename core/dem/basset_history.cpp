#include "dem/basset_history.hpp"

#include "dem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace demvof::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
// Trapezoidal rule in x = ln s with step 1. The rule itself is accurate to about 1e-5
// (the integrand is analytic in a strip); the error comes from where the sum is cut:
// below, the modes slower than e^-14 / t_max would add about 2 sqrt(t e^{x_min} / pi), so
// 14 keeps it under 1e-3 at t_max; above, exp(-t e^x) has died 4 e-folds past 1 / t_min.
constexpr double kStep = 1.0, kSlowMargin = 14.0, kFastMargin = 4.0;
}  // namespace

InverseSqrtKernel InverseSqrtKernel::fit(double t_min, double t_max) {
  if (!(t_min > 0.0) || !(t_max > t_min)) throw std::invalid_argument("Basset kernel: need 0 < t_min < t_max");
  const double x0 = std::log(1.0 / t_max) - kSlowMargin, x1 = std::log(1.0 / t_min) + kFastMargin;
  const auto n = static_cast<std::size_t>(std::ceil((x1 - x0) / kStep)) + 1;
  InverseSqrtKernel k;
  for (std::size_t j = 0; j < n; ++j) {
    const double x = x0 + kStep * static_cast<double>(j);
    k.rate.push_back(std::exp(x));
    k.weight.push_back(kStep * std::exp(0.5 * x) / std::sqrt(kPi));
  }
  return k;
}

double InverseSqrtKernel::operator()(double t) const {
  double s = 0.0;
  for (std::size_t j = 0; j < rate.size(); ++j) s += weight[j] * std::exp(-rate[j] * t);
  return s;
}

double InverseSqrtKernel::max_relative_error(double t_min, double t_max, int samples) const {
  double worst = 0.0;
  for (int q = 0; q < samples; ++q) {
    const double t = t_min * std::pow(t_max / t_min, static_cast<double>(q) / (samples - 1));
    worst = std::max(worst, std::abs((*this)(t)*std::sqrt(t) - 1.0));
  }
  return worst;
}

BassetHistory::BassetHistory(InverseSqrtKernel kernel) : kernel_(std::move(kernel)) {
  decay_.resize(kernel_.modes());
  gain_.resize(kernel_.modes());
  tail_weight_.resize(kernel_.modes());
}

void BassetHistory::resize(std::size_t n) {
  const std::size_t old = values_.size() / stride();
  values_.resize(stride() * n, 0.0);
  // a NaN slip marks a history that has not started: its first step takes the slip it
  // finds, so that a sphere inserted with a velocity feels no impulsive start
  for (std::size_t i = old; i < n; ++i) values_[stride() * i] = std::numeric_limits<double>::quiet_NaN();
}

void BassetHistory::permute(const std::vector<std::size_t>& perm) { permute_blocks(values_, perm, stride()); }

void BassetHistory::begin_step(double dt) {
  tail_cached_ = dt == dt_;
  if (tail_cached_) return;
  dt_ = dt;
  sqrt_dt_ = std::sqrt(dt);
  for (std::size_t j = 0; j < kernel_.modes(); ++j) {
    decay_[j] = std::exp(-kernel_.rate[j] * dt);
    gain_[j] = -std::expm1(-kernel_.rate[j] * dt) / kernel_.rate[j];
    tail_weight_[j] = kernel_.weight[j] * decay_[j];
  }
}

double BassetHistory::tail_of(const double* g, std::size_t c) const {
  double tail = 0.0;
  for (std::size_t j = 0; j < kernel_.modes(); ++j) tail += tail_weight_[j] * g[3 * j + c];
  return tail;
}

void BassetHistory::start(std::size_t i, double k, const double* v, const double* uf) {
  double* s = &values_[stride() * i];
  const bool fresh = std::isnan(s[0]);
  if (fresh)
    for (int c = 0; c < 3; ++c) s[c] = v[c] - uf[c];
  const double* g = s + kHead;
  if (fresh || !tail_cached_)
    for (int c = 0; c < 3; ++c) s[9 + c] = tail_of(g, static_cast<std::size_t>(c));
  for (int c = 0; c < 3; ++c) {
    // the history before this step, seen from its end: sum_j c_j exp(-s_j dt) G_j
    const double tail = s[9 + c];
    // a fluid velocity that changed since the last step (a new fluid step) changes the
    // slip at once: its part of this interval's 2 sqrt(dt) dw/dt is known now
    const double jump = v[c] - uf[c] - s[c];
    s[3 + c] = -k * (tail + 2.0 * jump / sqrt_dt_);
    s[6 + c] = v[c];
  }
}

void BassetHistory::finish(std::size_t i, double k, const double* v, const double* uf, double* impulse) {
  double* s = &values_[stride() * i];
  double* g = s + kHead;
  const std::size_t m = kernel_.modes();
  for (int c = 0; c < 3; ++c) {
    const double w = v[c] - uf[c], rate = (w - s[c]) / dt_;
    // the force the step applied: the explicit part and the implicit added mass's
    impulse[c] += dt_ * (s[3 + c] - 2.0 * k * (v[c] - s[6 + c]) / sqrt_dt_);
    // advance the modes and sum the next step's tail in the same pass (in the order
    // tail_of sums, so that a restart, which recomputes it, continues bit for bit)
    double tail = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      double& gj = g[3 * j + static_cast<std::size_t>(c)];
      gj = decay_[j] * gj + gain_[j] * rate;
      tail += tail_weight_[j] * gj;
    }
    s[9 + c] = tail;
    s[c] = w;
  }
}

}  // namespace demvof::dem
