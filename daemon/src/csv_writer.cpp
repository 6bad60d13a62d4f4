#include "tcestd/daemon/csv_writer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace tcestd::daemon {

namespace valid = est::valid;

std::string CsvWriter::header() {
  return "t_s,x_ct_mm,x_0_mm,t_f_nm,t_f_sd_nm,t_r_nm,t_to_nm,mu_c,v_mps,r_ef_m,r_er_m,"
         "clutch_state,slip_rpm,valid_bits,status_bits,stale_inputs,x_ct_v,x_ct_sd_mm,tp_trigger,"
         "tp_flags";
}

namespace {

// A value whose validity bit is clear is written as "nan": a consumer must not use it.
template <typename Out>
void put(Out& it, double v, bool ok, int decimals) {
  if (!ok || !std::isfinite(v))
    it = fmt::format_to(it, ",nan");
  else
    it = fmt::format_to(it, ",{:.{}f}", v, decimals);
}

}  // namespace

bool CsvWriter::write_row(std::FILE* file, const est::Outputs& o) {
  fmt::memory_buffer buf;  // inline storage: a row never reaches the heap
  auto it = std::back_inserter(buf);
  const std::int64_t t = o.time_ns < 0 ? 0 : o.time_ns;
  it = fmt::format_to(it, "{}.{:06d}", t / 1'000'000'000, (t % 1'000'000'000) / 1000);
  const std::uint16_t vb = o.valid_bits;
  put(it, o.x_ct_m * 1e3, vb & valid::kTouchpoint, 4);
  put(it, o.x_0_m * 1e3, vb & valid::kTouchpoint, 4);
  put(it, o.t_f_nm, vb & valid::kFrontTorque, 2);
  put(it, o.t_f_sd_nm, vb & valid::kFrontTorque, 2);
  put(it, o.t_r_nm, vb & valid::kRearTorque, 2);
  put(it, o.t_to_nm, std::isfinite(o.t_to_nm), 2);
  put(it, o.mu_c, vb & valid::kMuDirect, 5);
  put(it, o.v_mps, vb & valid::kVehicleSpeed, 4);
  put(it, o.r_ef_m, vb & valid::kTireRadius, 5);
  put(it, o.r_er_m, vb & valid::kTireRadius, 5);
  it = fmt::format_to(it, ",{}", static_cast<int>(o.clutch_state));
  put(it, o.slip_rpm, vb & valid::kSlipSpeed, 2);
  it = fmt::format_to(it, ",{},{},{}", o.valid_bits, o.status_bits, o.stale_inputs);
  // Touchpoint columns, appended after the foundation's (docs/touchpoint.md).
  put(it, o.x_ct_v, vb & valid::kTouchpoint, 4);
  put(it, o.x_ct_sd_m * 1e3, vb & valid::kTouchpoint, 6);
  it = fmt::format_to(it, ",{},{}\n", o.tp_trigger, o.tp_flags);
  return std::fwrite(buf.data(), 1, buf.size(), file) == buf.size();
}

}  // namespace tcestd::daemon
