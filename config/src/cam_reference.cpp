#include "sections.hpp"

namespace tcestd::config::detail {

// The cam sensor's frame checked at the home stop (docs/touchpoint.md "Cam sensor drift").
void parse_cam_reference(MapView& c, est::CamReferenceParams& p) {
  number(c, "home_stop_v", p.home_stop_v, kVoltageV);
  number(c, "tolerance_v", p.tolerance_v, positive(5.0));
  number(c, "capture_v", p.capture_v, positive(5.0));
  if (p.capture_v <= p.tolerance_v)
    c.ctx().error(c.has("capture_v") ? c.node()["capture_v"].Mark() : c.mark(),
                  "'estimators.cam_reference.capture_v' must exceed 'tolerance_v' (a drift "
                  "beyond the tolerance has to be captured to be flagged)");
  number(c, "stall_voltage_v", p.stall_voltage_v, positive(100.0));
  number(c, "still_band_v", p.still_band_v, positive(5.0));
  number(c, "filter_tau_s", p.filter_tau_s, kTimeConstantS);
  number(c, "settle_s", p.settle_s, kTimeConstantS);
  number(c, "min_stall_s", p.min_stall_s, kPositiveTimeS);
  boolean(c, "compensate", p.compensate);
  c.finish();
}

}  // namespace tcestd::config::detail
