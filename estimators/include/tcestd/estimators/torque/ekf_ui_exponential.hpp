// The matrix exponential of the EKF-UI's five-state step (docs/torque.md "The transient tire in
// the EKF-UI"): e^M and phi1(M) C for the linearised model M = T_s J over one tick.
#pragma once

#include <Eigen/Core>

#include "tcestd/estimators/torque/ekf_ui.hpp"

namespace tcestd::est::ekf_ui {

/// The step's two input columns, T_s f_c and T_s b_c.
using Mat52 = Eigen::Matrix<double, kNt, 2>;

/// The blocks of the exponential of the augmented matrix [[M, C], [0, 0]]:
/// [[e^M, phi1(M) C], [0, I]] with phi1(M) = M^-1 (e^M - I) = sum_k M^k / (k + 1)!.
struct ExponentialBlocks {
  Mat5 e;       ///< e^M
  Mat52 phi_c;  ///< phi1(M) C
};

/// e^M and phi1(M) C: M balanced by a diagonal similarity of powers of 2 (exact in floating
/// point), then scaling and squaring with ||M / 2^q||_1 <= 1/2 and the degree-12 Taylor series,
/// its powers grouped by M^4 (Paterson-Stockmeyer). A state whose row and column of M are zero
/// keeps e^M's identity row and column and a zero row of phi1(M) C exactly. A non-finite M
/// gives a non-finite result.
ExponentialBlocks exponential_blocks(const Mat5& m, const Mat52& c);

}  // namespace tcestd::est::ekf_ui
