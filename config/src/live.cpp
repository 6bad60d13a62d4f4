#include "sections.hpp"

namespace tcestd::config::detail {

void parse_live(MapView& l, LiveConfig& live) {
  boolean(l, "lock_memory", live.lock_memory);
  std::uint64_t prio = 0;
  if (integer(l, "realtime_priority", prio, 99)) live.realtime_priority = static_cast<int>(prio);
  boolean(l, "restart_bus_off", live.restart_bus_off);
  number(l, "state_save_period_s", live.state_save_period_s, kLongTimeS);
  std::uint64_t rx = 0;
  if (integer(l, "rx_buffer_bytes", rx, 256u << 20))
    live.rx_buffer_bytes = static_cast<std::uint32_t>(rx);
  l.finish();
}

}  // namespace tcestd::config::detail
