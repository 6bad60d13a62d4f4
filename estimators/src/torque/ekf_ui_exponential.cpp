// The matrix exponential of the EKF-UI's five-state step: balancing, scaling and squaring, and
// the Taylor series grouped by the fourth power.
#include "tcestd/estimators/torque/ekf_ui_exponential.hpp"

#include <cmath>

namespace tcestd::est::ekf_ui {

namespace {

// The transient model's J couples a wheel to its slip by C r / J (about 6e4 /s) one way and by
// about r / sigma (about 1 /s) the other: its 1-norm is thousands of times its spectral radius,
// and the number of squarings follows the norm. Osborne's balancing scales each state by a
// power of 2 until its row and column (off the diagonal) have about the same 1-norm; `d` holds
// the scales, M <- D^-1 M D.
void balance(Mat5& m, Vec5& d) {
  d.setOnes();
  for (int sweep = 0; sweep < 4; ++sweep) {
    bool changed = false;
    for (int i = 0; i < kNt; ++i) {
      const double diag = std::fabs(m(i, i));
      const double col = m.col(i).cwiseAbs().sum() - diag;
      const double row = m.row(i).cwiseAbs().sum() - diag;
      if (!(col > 0.0) || !(row > 0.0) || !std::isfinite(row / col)) continue;
      int e = 0;
      (void)std::frexp(row / col, &e);
      const int half = e / 2;  // f = 2^half, about sqrt(row / col)
      if (half == 0) continue;
      const double f = std::ldexp(1.0, half);
      m.col(i) *= f;
      m.row(i) /= f;
      d[i] *= f;
      changed = true;
    }
    if (!changed) break;
  }
}

}  // namespace

ExponentialBlocks exponential_blocks(const Mat5& m_in, const Mat52& c_in) {
  Mat5 m = m_in;
  Vec5 d;
  balance(m, d);
  // e^M = D e^(D^-1 M D) D^-1, phi1(M) C = D phi1(D^-1 M D) D^-1 C.
  Mat52 c = c_in;
  for (int i = 0; i < kNt; ++i) c.row(i) /= d[i];
  // Scaling: ||M / 2^q||_1 <= 1/2, where the degree-12 series truncates below 1e-13.
  const double norm = m.cwiseAbs().colwise().sum().maxCoeff();
  int q = 0;
  if (norm > 0.5) q = norm < 1e18 ? static_cast<int>(std::ceil(std::log2(norm / 0.5))) : 60;
  const double s = std::ldexp(1.0, -q);
  m *= s;
  c *= s;
  // e^M = sum_{k<=12} M^k / k! and phi1(M) C = sum_{k<=12} M^k C / (k + 1)!, each as
  // P0 + M^4 (P1 + M^4 P2) with P0, P1, P2 of degree at most 4 in M.
  static constexpr double kF[14] = {1.0,
                                    1.0,
                                    1.0 / 2,
                                    1.0 / 6,
                                    1.0 / 24,
                                    1.0 / 120,
                                    1.0 / 720,
                                    1.0 / 5040,
                                    1.0 / 40320,
                                    1.0 / 362880,
                                    1.0 / 3628800,
                                    1.0 / 39916800,
                                    1.0 / 479001600,
                                    1.0 / 6227020800.0};  // 1 / k!
  const Mat5 m2 = m * m, m3 = m2 * m, m4 = m2 * m2;
  const Mat5 id = Mat5::Identity();
  const Mat5 p2 = kF[8] * id + kF[9] * m + kF[10] * m2 + kF[11] * m3 + kF[12] * m4;
  const Mat5 p1 = kF[4] * id + kF[5] * m + kF[6] * m2 + kF[7] * m3;
  const Mat5 p0 = id + m + kF[2] * m2 + kF[3] * m3;
  const Mat5 inner = p1 + m4 * p2;
  ExponentialBlocks out;
  out.e = p0 + m4 * inner;
  const Mat52 mc = m * c, m2c = m2 * c, m3c = m3 * c, m4c = m4 * c;
  const Mat52 q2 = kF[9] * c + kF[10] * mc + kF[11] * m2c + kF[12] * m3c + kF[13] * m4c;
  const Mat52 q1 = kF[5] * c + kF[6] * mc + kF[7] * m2c + kF[8] * m3c;
  const Mat52 q0 = c + kF[2] * mc + kF[3] * m2c + kF[4] * m3c;
  const Mat52 inner_c = q1 + m4 * q2;
  out.phi_c = q0 + m4 * inner_c;
  // Squaring: [[E, F], [0, I]]^2 = [[E^2, E F + F], [0, I]].
  for (int i = 0; i < q; ++i) {
    out.phi_c = (out.e * out.phi_c + out.phi_c).eval();
    out.e = (out.e * out.e).eval();
  }
  for (int i = 0; i < kNt; ++i) {
    out.e.row(i) *= d[i];
    out.e.col(i) /= d[i];
    out.phi_c.row(i) *= d[i];
  }
  return out;
}

}  // namespace tcestd::est::ekf_ui
