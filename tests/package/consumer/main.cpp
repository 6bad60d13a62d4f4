// Uses one part of each installed library: the signal codec and the BLF reader (zlib) of
// tcestd::can, the tire radius of tcestd::estimators and the EKF's header (Eigen).
#include <cstdint>
#include <cstdio>

#include "tcestd/can/blf_log.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"

int main() {
  int failures = 0;
  tcestd::can::SignalLayout speed;
  speed.start_bit = 0;
  speed.length = 16;
  speed.factor = 0.01;
  std::uint8_t payload[8] = {};
  const bool encoded = tcestd::can::encode(speed, payload, 8, 12.34);
  const auto decoded = tcestd::can::decode(speed, payload, 8);
  if (!encoded || !decoded || *decoded < 12.335 || *decoded > 12.345) {
    std::puts("FAIL: signal codec");
    ++failures;
  }
  tcestd::can::BlfReader blf;
  const std::uint8_t not_blf[tcestd::can::blf::kFileHeaderSize] = {'X'};
  blf.feed(not_blf, sizeof not_blf);
  blf.finish();
  tcestd::can::BlfRecord record;
  if (blf.next(record) != tcestd::can::BlfStatus::kError) {
    std::puts("FAIL: BLF reader took a header that is not BLF");
    ++failures;
  }
  const tcestd::est::TireRadius radius{tcestd::est::TireRadiusParams{}};
  const tcestd::est::TireRadiusOutput r = radius.step({});
  if (!r.valid || r.r_ef_m <= 0.3 || r.r_ef_m >= 0.407) {
    std::puts("FAIL: tire radius");
    ++failures;
  }
  if (failures == 0) std::printf("consumer: codec %.2f, tire radius %.4f m\n", *decoded, r.r_ef_m);
  return failures == 0 ? 0 : 1;
}
