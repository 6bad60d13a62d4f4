#include "tcestd/estimators/friction/adaptive_table.hpp"

#include <cmath>

namespace tcestd::est {

AdaptiveTable::AdaptiveTable(const Params& p) : p_(p) {
  reset();
}

void AdaptiveTable::reset() {
  s_ = AdaptiveTableState{};
  s_.node_count = p_.node_count;
  for (std::size_t k = 0; k < p_.node_count; ++k) {
    s_.nodes_rpm[k] = p_.nodes_rpm[k];
    s_.theta[k] = p_.initial_value;         // the prior Theta(0)
    s_.r_diag[k] = p_.initial_information;  // R(0) = lambda_init I, P(0) of (6.11) its inverse
  }
  s_.residual_var = p_.initial_residual_sd * p_.initial_residual_sd;
}

bool AdaptiveTable::set_state(const AdaptiveTableState& s) {
  if (s.node_count != p_.node_count) return false;
  for (std::size_t k = 0; k < s.node_count; ++k) {
    if (s.nodes_rpm[k] != p_.nodes_rpm[k]) return false;
    if (!std::isfinite(s.theta[k]) || !std::isfinite(s.r_diag[k]) || !std::isfinite(s.r_off[k]))
      return false;
  }
  if (!std::isfinite(s.residual_var) || s.residual_var < 0.0) return false;
  // R must be positive definite: the Thomas pivots of a test solve are all positive.
  std::array<double, kMaxTableNodes> z{};
  std::array<double, kMaxTableNodes> ones{};
  ones.fill(1.0);
  if (!solve_tridiagonal(s.node_count, s.r_diag.data(), s.r_off.data(), ones.data(), z.data()))
    return false;
  s_ = s;
  return true;
}

void AdaptiveTable::locate(double x, std::size_t& i, double& r, std::uint8_t& health) const {
  const std::size_t n = p_.node_count;
  const double* xs = p_.nodes_rpm.data();
  // Samples outside the axis are clamped to the end segments (r = 0 or 1 there), never
  // extrapolated: a slip speed beyond the last node teaches the last node only.
  if (x <= xs[0]) {
    if (x < xs[0]) health |= adaptive_table_health::kClampedLow;
    i = 0;
    r = 0.0;
    return;
  }
  if (x >= xs[n - 1]) {
    if (x > xs[n - 1]) health |= adaptive_table_health::kClampedHigh;
    i = n - 2;
    r = 1.0;
    return;
  }
  std::size_t lo = 0, hi = n - 1;  // xs[lo] < x < xs[hi]
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (xs[mid] <= x ? lo : hi) = mid;
  }
  i = lo;
  // eq. (6.4) with its denominator corrected, r = (x - x_i) / (x_{i+1} - x_i) (docs/equations.md
  // "Slips in the text").
  r = (x - xs[i]) / (xs[i + 1] - xs[i]);
}

bool AdaptiveTable::solve_tridiagonal(std::size_t n, const double* diag, const double* off,
                                      const double* rhs, double* z) {
  // Thomas algorithm (LDL^T of the symmetric tridiagonal R without pivoting, stable for a
  // positive definite R): forward elimination, then back substitution. O(n).
  std::array<double, kMaxTableNodes> c{};
  double m = diag[0];
  if (!(m > 0.0)) return false;
  c[0] = n > 1 ? off[0] / m : 0.0;
  z[0] = rhs[0] / m;
  for (std::size_t k = 1; k < n; ++k) {
    m = diag[k] - off[k - 1] * c[k - 1];
    if (!(m > 0.0)) return false;
    c[k] = k + 1 < n ? off[k] / m : 0.0;
    z[k] = (rhs[k] - off[k - 1] * z[k - 1]) / m;
  }
  for (std::size_t k = n - 1; k-- > 0;) z[k] -= c[k] * z[k + 1];
  return true;
}

AdaptiveTableOutput AdaptiveTable::query(double x_rpm) const {
  AdaptiveTableOutput out;
  if (!std::isfinite(x_rpm)) {
    out.health |= adaptive_table_health::kRejectedInput;
    return out;
  }
  std::size_t i = 0;
  double r = 0.0;
  locate(std::fabs(x_rpm), i, r, out.health);
  // eq. (6.5): z = [1 - r, r] [Theta_i, Theta_{i+1}]^T.
  out.value = (1.0 - r) * s_.theta[i] + r * s_.theta[i + 1];
  // SD from the information matrix: var(phi Theta) = sigma_e^2 phi^T R^{-1} phi, with
  // R^{-1} phi by the Thomas algorithm.
  const std::size_t n = s_.node_count;
  std::array<double, kMaxTableNodes> phi{};
  phi[i] = 1.0 - r;
  phi[i + 1] = r;
  std::array<double, kMaxTableNodes> g{};
  if (!solve_tridiagonal(n, s_.r_diag.data(), s_.r_off.data(), phi.data(), g.data())) {
    out.health |= adaptive_table_health::kSolveFailed;
    return out;
  }
  const double q = phi[i] * g[i] + phi[i + 1] * g[i + 1];
  out.sd = std::sqrt(s_.residual_var * (q > 0.0 ? q : 0.0));
  if ((phi[i] > 0.0 && s_.counts[i] == 0) || (phi[i + 1] > 0.0 && s_.counts[i + 1] == 0))
    out.health |= adaptive_table_health::kUnexcited;
  out.valid = std::isfinite(out.value) && std::isfinite(out.sd);
  return out;
}

AdaptiveTableOutput AdaptiveTable::step(const AdaptiveTableInput& in) {
  std::uint8_t health = 0;
  double residual = std::numeric_limits<double>::quiet_NaN();
  if (in.learn) {
    if (!std::isfinite(in.x_rpm) || !std::isfinite(in.y)) {
      health |=
          adaptive_table_health::kRejectedInput;  // NaN/Inf rejected at the door, never learned
    } else {
      const std::size_t n = s_.node_count;
      std::size_t i = 0;
      double r = 0.0;
      locate(std::fabs(in.x_rpm), i, r, health);
      const double p0 = 1.0 - r, p1 = r;  // phi of (6.7)
      residual = in.y - (p0 * s_.theta[i] + p1 * s_.theta[i + 1]);
      // R(t) = beta R(t-1) + (1 - beta) lambda_0 I + phi phi^T: (6.10) with the floor leak
      // (6.10'), and phi phi^T touching only the 2x2 block of (6.12).
      std::array<double, kMaxTableNodes> d = s_.r_diag, o = s_.r_off;
      const double beta = p_.forgetting;
      const double leak = (1.0 - beta) * p_.floor_information;
      for (std::size_t k = 0; k < n; ++k) {
        d[k] = beta * d[k] + leak;
        o[k] = beta * o[k];
      }
      d[i] += p0 * p0;
      d[i + 1] += p1 * p1;
      o[i] += p0 * p1;
      // Gain R^{-1}(t) phi(t) of (6.10) by the Thomas algorithm.
      std::array<double, kMaxTableNodes> phi{};
      phi[i] = p0;
      phi[i + 1] = p1;
      std::array<double, kMaxTableNodes> g{};
      if (!solve_tridiagonal(n, d.data(), o.data(), phi.data(), g.data())) {
        health |= adaptive_table_health::kSolveFailed;  // nothing updated: never a partial update
      } else {
        s_.r_diag = d;
        s_.r_off = o;
        for (std::size_t k = 0; k < n; ++k) s_.theta[k] += g[k] * residual;  // eq. (6.10)
        const double a = 1.0 / p_.residual_time_constant_samples;
        s_.residual_var += a * (residual * residual - s_.residual_var);
        ++s_.counts[r < 0.5 ? i : i + 1];
        ++s_.updates;
        health |= adaptive_table_health::kUpdated;
      }
    }
  }
  AdaptiveTableOutput out = query(in.x_rpm);
  out.health |= health;
  out.residual = residual;
  return out;
}

}  // namespace tcestd::est
