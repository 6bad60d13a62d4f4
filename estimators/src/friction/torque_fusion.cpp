#include "tcestd/estimators/friction/torque_fusion.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

void TorqueFusion::reset() {
  // Before any disagreement, m is what (F.2) needs to give b = initial_bias_sd_nm at zero
  // input SDs.
  m_ = p_.initial_bias_sd_nm * p_.initial_bias_sd_nm;
}

bool TorqueFusion::set_mean_square_disagreement(double m) {
  if (!std::isfinite(m) || m < 0.0) return false;
  m_ = m;
  return true;
}

TorqueFusionOutput TorqueFusion::step(const TorqueFusionInput& in) {
  TorqueFusionOutput o;
  // A T_f without a SD (a CTM) is passed through, never fused.
  const bool tire_value = in.t_f_valid && std::isfinite(in.t_f_nm);
  const bool tire = tire_value && std::isfinite(in.t_f_sd_nm) && in.t_f_sd_nm > 0.0;
  const bool table = in.t_table_valid && std::isfinite(in.t_table_nm) &&
                     std::isfinite(in.t_table_sd_nm) && in.t_table_sd_nm >= 0.0 &&
                     std::isfinite(in.f_n_n);
  if ((in.t_f_valid && !tire_value) || (in.t_table_valid && !table))
    o.health |= torque_fusion_health::kRejectedInput;
  const bool kinetic = std::isfinite(in.slip_rpm) && std::fabs(in.slip_rpm) >= p_.min_slip_rpm &&
                       table && in.f_n_n >= p_.min_normal_force_n;
  const double var_tab_own = table ? in.t_table_sd_nm * in.t_table_sd_nm : 0.0;
  const double b_min2 = p_.min_bias_sd_nm * p_.min_bias_sd_nm;

  if (!table) o.health |= torque_fusion_health::kNoTable;
  if (!kinetic) o.health |= torque_fusion_health::kNotSlipping;
  if (!tire) o.health |= torque_fusion_health::kNoTireSide;

  // Bias variance of the table torque, (F.2), learned only where both sides measure it.
  const double var_f = tire ? in.t_f_sd_nm * in.t_f_sd_nm : 0.0;
  if (kinetic && tire) {
    const double d = in.t_table_nm - in.t_f_nm;
    m_ += (d * d - m_) / std::max(1.0, p_.bias_time_constant_samples);
    o.innovation_nm = d;
  }
  const double b2 = std::max(m_ - var_f - var_tab_own, b_min2);
  // (F.3): the shared part, scaled by the torque each side reports.
  const double s_tab = table ? p_.shared_error_rel * in.t_table_nm : 0.0;
  if (table) {
    o.bias_sd_nm = std::sqrt(b2);
    o.table_sd_nm = std::sqrt(var_tab_own + b2 + s_tab * s_tab);
  }

  if (kinetic && tire) {
    // (F.1): the table torque as a measurement of the tire-side estimate.
    const double r_t = var_tab_own + b2;
    const double k = var_f / (var_f + r_t);
    o.value_nm = in.t_f_nm + k * (in.t_table_nm - in.t_f_nm);
    const double s = p_.shared_error_rel * o.value_nm;
    o.sd_nm = std::sqrt((1.0 - k) * var_f + s * s);  // (F.1) with (F.3)
    o.gain = k;
    o.health |= torque_fusion_health::kFused;
    o.valid = true;
  } else if (tire) {
    o.value_nm = in.t_f_nm;
    o.sd_nm = in.t_f_sd_nm;
    o.valid = true;
  } else if (tire_value) {
    o.value_nm = in.t_f_nm;  // no SD to weigh it by: T_f itself
    o.valid = true;
  } else if (kinetic) {
    o.value_nm = in.t_table_nm;  // the clutch side alone
    o.sd_nm = o.table_sd_nm;
    o.gain = 1.0;
    o.valid = true;
  }
  return o;
}

}  // namespace tcestd::est
