// The least-squares fits of `tcestd calibrate`: normal equations accumulated tick by tick.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

namespace tcestd::daemon::calibration {

// Ordinary least squares through the normal equations (at most six unknowns, well scaled
// by construction); returns the estimate, the residual RMS and each estimate's standard
// error, or nothing when the normal matrix is singular.
template <int N>
struct Ls {
  Eigen::Matrix<double, N, N> ata = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> aty = Eigen::Matrix<double, N, 1>::Zero();
  double yty = 0.0;
  std::size_t n = 0;
  void add(const Eigen::Matrix<double, N, 1>& x, double y) {
    ata += x * x.transpose();
    aty += x * y;
    yty += y * y;
    ++n;
  }
  struct Solution {
    Eigen::Matrix<double, N, 1> theta;
    Eigen::Matrix<double, N, 1> se;
    double rms = 0.0;
    double condition = 0.0;
  };
  std::optional<Solution> solve() const {
    if (n <= static_cast<std::size_t>(N)) return std::nullopt;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(ata);
    const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
    if (!(lo > 0.0)) return std::nullopt;
    Solution s;
    s.condition = hi / lo;
    const auto ldlt = ata.ldlt();
    s.theta = ldlt.solve(aty);
    const double sse = std::max(0.0, yty - 2.0 * s.theta.dot(aty) + s.theta.dot(ata * s.theta));
    const double sigma2 = sse / double(n - N);
    s.rms = std::sqrt(sse / double(n));
    const Eigen::Matrix<double, N, N> cov = ldlt.solve(Eigen::Matrix<double, N, N>::Identity());
    for (int k = 0; k < N; ++k) s.se(k) = std::sqrt(std::max(0.0, cov(k, k) * sigma2));
    return s;
  }
};

}  // namespace tcestd::daemon::calibration
