// The RLS adaptive 1-D lookup table of Chapter 6.3: mu_c(|Delta rpm|) over fixed nodes,
// linear interpolation (6.4)-(6.7), recursive least squares with forgetting in information
// form (6.10). Each sample touches two adjacent nodes, so the information matrix R is
// tridiagonal (6.12, Fig. 6.4): it is stored as its diagonal and first off-diagonal and the
// gain R^{-1} phi is solved by the Thomas algorithm in O(n). The dense-covariance form (6.11)
// is the reference in tests/friction.
//
// Conditioning for a table that runs for years: the forgetting of (6.10) is
// applied with a leak towards a floor, R(t) = beta R(t-1) + (1 - beta) lambda_0 I + phi phi^T
// (docs/friction.md, eq. (6.10')). Started from R(0) = lambda_0 I this keeps R >= lambda_0 I
// forever (no wind-up of an unexcited node's gain), and because the estimate moves only
// through the gain R^{-1} phi, whose coupling to a node that is never excited decays with its
// off-diagonal information, an unexcited node keeps its value (no drift).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace tcestd::est {

inline constexpr std::size_t kMaxTableNodes = 64;

struct AdaptiveTableParams {
  /// (rpm) the horizontal axis, strictly increasing; (6.4)'s nodes, default 0/5/10/15 rpm.
  std::array<double, kMaxTableNodes> nodes_rpm{0.0, 5.0, 10.0, 15.0};
  std::size_t node_count = 4;        ///< (1) 2..64
  double initial_value = 0.11;       ///< (1) Theta(0) at every node, the prior
  double forgetting = 0.999;         ///< (1) beta of (6.10), per used sample
  double initial_information = 1.0;  ///< (1) R(0) = this I; P(0) = R(0)^-1
  /// (1) lambda_0 of the floor leak (6.10'); 0 gives the text's (6.10) exactly.
  double floor_information = 1.0;
  double initial_residual_sd = 0.01;              ///< (1) SD of y - phi Theta before data
  double residual_time_constant_samples = 500.0;  ///< (samples) EW window of that SD
};

/// Bits of AdaptiveTableOutput::health.
namespace adaptive_table_health {
inline constexpr std::uint8_t kUpdated = 1u << 0;        ///< learned from a sample this tick
inline constexpr std::uint8_t kClampedLow = 1u << 1;     ///< the sample lay below the first node
inline constexpr std::uint8_t kClampedHigh = 1u << 2;    ///< the sample lay above the last node
inline constexpr std::uint8_t kRejectedInput = 1u << 3;  ///< non-finite sample rejected at the door
inline constexpr std::uint8_t kUnexcited = 1u << 4;  ///< a node of the queried segment has no data
inline constexpr std::uint8_t kSolveFailed = 1u << 5;  ///< a pivot was not positive: no update
}  // namespace adaptive_table_health

struct AdaptiveTableInput {
  double x_rpm = 0.0;  ///< |Delta rpm| of the sample / the query
  double y = 0.0;      ///< the measured mu_c (6.3)
  bool learn = false;  ///< use (x, y) as a sample of (6.10)
};

struct AdaptiveTableOutput {
  double value = std::numeric_limits<double>::quiet_NaN();  ///< (1) table mu at x (6.5)
  double sd = std::numeric_limits<double>::quiet_NaN();  ///< (1) its SD, sigma_e sqrt(phi R^-1 phi)
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< a-priori y - phi Theta(t-1)
  std::uint8_t health = 0;
  bool valid = false;
};

/// Everything the table has learned, as plain numbers (the daemon serializes it).
struct AdaptiveTableState {
  std::size_t node_count = 0;
  std::array<double, kMaxTableNodes> nodes_rpm{};      ///< the axis the state was learned on
  std::array<double, kMaxTableNodes> theta{};          ///< node values
  std::array<double, kMaxTableNodes> r_diag{};         ///< R(t) diagonal
  std::array<double, kMaxTableNodes> r_off{};          ///< R(t)(i, i+1), i < n-1
  std::array<std::uint32_t, kMaxTableNodes> counts{};  ///< samples whose nearer node is i
  double residual_var = 0.0;                           ///< EW variance of the a-priori residual
  std::uint64_t updates = 0;
};

class AdaptiveTable {
 public:
  using Params = AdaptiveTableParams;
  explicit AdaptiveTable(const Params& p);
  /// Learn from (x, y) when in.learn, then evaluate the table at in.x_rpm. Allocates nothing.
  AdaptiveTableOutput step(const AdaptiveTableInput& in);
  /// Table value and SD at x without learning.
  AdaptiveTableOutput query(double x_rpm) const;
  void reset();
  const Params& params() const { return p_; }

  const AdaptiveTableState& state() const { return s_; }
  /// Adopt a learned state; false (and nothing changed) if its axis differs from the
  /// configured one or a value is not finite / R is not positive definite.
  bool set_state(const AdaptiveTableState& s);

  /// Segment and ratio of x, clamped to the end segments: phi = [1 - r, r] at (i, i+1).
  void locate(double x, std::size_t& i, double& r, std::uint8_t& health) const;
  /// Solve R z = rhs (tridiagonal R of the state) by the Thomas algorithm; false if a pivot
  /// is not positive. z and rhs may alias.
  static bool solve_tridiagonal(std::size_t n, const double* diag, const double* off,
                                const double* rhs, double* z);

 private:
  Params p_;
  AdaptiveTableState s_;
};

}  // namespace tcestd::est
