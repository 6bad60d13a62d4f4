#include "tcestd/daemon/csv_writer.hpp"

#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "tcestd/can/decimal_text.hpp"

namespace tcestd::daemon {

namespace valid = est::output_valid;
using can::put_uint;

std::string CsvWriter::header() {
  return "t_s,x_ct_mm,x_0_mm,t_f_nm,t_f_sd_nm,t_r_nm,t_to_nm,mu_c,v_mps,r_ef_m,r_er_m,"
         "clutch_state,slip_rpm,valid_bits,status_bits,stale_inputs,x_ct_v,x_ct_sd_mm,tp_trigger,"
         "tp_flags,f_n_n,mu_table,mu_table_sd,t_c_table_nm,t_c_table_sd_nm,t_c_fused_nm,"
         "t_c_fused_sd_nm,mu_flags,table_flags,command_v,command_flags";
}

namespace {

// ",<value>" with a fixed number of decimals (decimal_text.hpp), or ",nan" when the validity
// bit is clear or the value is not finite.
char* put(char* p, double v, bool ok, int decimals) {
  *p++ = ',';
  if (!ok || !std::isfinite(v) || std::fabs(v) >= 1e12) {
    std::memcpy(p, "nan", 3);
    return p + 3;
  }
  return can::put_fixed(p, v, decimals);
}

}  // namespace

bool CsvWriter::write_row(std::FILE* file, const est::Outputs& o) {
  char buf[512];
  char* p = buf;
  const std::int64_t t = o.time_ns < 0 ? 0 : o.time_ns;
  p = put_uint(p, static_cast<std::uint64_t>(t / 1'000'000'000), 1);
  *p++ = '.';
  p = put_uint(p, static_cast<std::uint64_t>(t % 1'000'000'000 / 1000), 6);
  const std::uint16_t vb = o.valid_bits;
  p = put(p, o.x_ct_m * 1e3, vb & valid::kTouchpoint, 4);
  p = put(p, o.x_0_m * 1e3, vb & valid::kTouchpoint, 4);
  p = put(p, o.t_f_nm, vb & valid::kFrontTorque, 2);
  p = put(p, o.t_f_sd_nm, vb & valid::kFrontTorque, 2);
  p = put(p, o.t_r_nm, vb & valid::kRearTorque, 2);
  p = put(p, o.t_to_nm, true, 2);
  p = put(p, o.mu_c, vb & valid::kMuDirect, 5);
  p = put(p, o.v_mps, vb & valid::kVehicleSpeed, 4);
  p = put(p, o.r_ef_m, vb & valid::kTireRadius, 5);
  p = put(p, o.r_er_m, vb & valid::kTireRadius, 5);
  *p++ = ',';
  p = put_uint(p, static_cast<std::uint64_t>(o.clutch_state), 1);
  p = put(p, o.slip_rpm, vb & valid::kSlipSpeed, 2);
  *p++ = ',';
  p = put_uint(p, o.valid_bits, 1);
  *p++ = ',';
  p = put_uint(p, o.health, 1);
  *p++ = ',';
  p = put_uint(p, o.stale_inputs, 1);
  // Touchpoint columns, appended after the foundation's (docs/touchpoint.md).
  p = put(p, o.x_ct_v, vb & valid::kTouchpoint, 4);
  p = put(p, o.x_ct_sd_m * 1e3, vb & valid::kTouchpoint, 6);
  *p++ = ',';
  p = put_uint(p, o.trigger_conditions, 1);
  *p++ = ',';
  p = put_uint(p, o.touchpoint_health, 1);
  // Friction columns (Ch. 6), appended after the touchpoint's (docs/friction.md).
  p = put(p, o.f_n_n, vb & valid::kNormalForce, 1);
  p = put(p, o.mu_table, vb & valid::kMuTable, 5);
  p = put(p, o.mu_table_sd, vb & valid::kMuTable, 6);
  p = put(p, o.t_c_table_nm, vb & valid::kTableTorque, 2);
  p = put(p, o.t_c_table_sd_nm, vb & valid::kTableTorque, 2);
  p = put(p, o.t_c_fused_nm, vb & valid::kFusedTorque, 2);
  p = put(p, o.t_c_fused_sd_nm, vb & valid::kFusedTorque, 2);
  *p++ = ',';
  p = put_uint(p, o.mu_direct_health, 1);
  *p++ = ',';
  p = put_uint(p, o.adaptive_table_health, 1);
  // Control mode (docs/touchpoint.md): the voltage command and its health.
  p = put(p, o.command_v, o.command_health & est::command_health::kIssued, 3);
  *p++ = ',';
  p = put_uint(p, o.command_health, 1);
  *p++ = '\n';
  const auto n = static_cast<std::size_t>(p - buf);
  return std::fwrite(buf, 1, n, file) == n;
}

}  // namespace tcestd::daemon
