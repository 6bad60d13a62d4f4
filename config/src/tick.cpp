#include "sections.hpp"
#include "tcestd/can/frame.hpp"

namespace tcestd::config::detail {

void parse_tick(MapView& t, const std::vector<LoadedDbc>& dbcs, TickConfig& tick) {
  double ms = 10.0;
  if (number(t, "period_ms", ms, kTickPeriodMs)) tick.period_ns = ms_to_ns(ms);
  double gap = 5.0;
  if (number(t, "max_gap_s", gap, kLongTimeS)) tick.max_gap_ns = ms_to_ns(gap * 1e3);
  double tmo = 0.0;
  if (number(t, "trigger_timeout_ms", tmo, kFramePeriodMs)) tick.trigger_timeout_ns = ms_to_ns(tmo);
  const YAML::Node trig = t.take("trigger");
  if (trig) {
    MapView tr(t.ctx(), trig, "tick.trigger");
    std::string msg;
    std::uint64_t id = 0;
    const bool by_name = string(tr, "message", msg);
    const bool by_id = integer(tr, "id", id, can::kEffMask);
    bool ext = false;
    boolean(tr, "extended", ext);
    tr.finish();
    if (by_name == by_id) {
      t.ctx().error(trig.Mark(), "'tick.trigger' needs exactly one of 'message' or 'id'");
    } else if (by_name) {
      const can::DbcMessage* m = find_message(t.ctx(), dbcs, trig["message"], "", msg);
      if (m && receivable(t.ctx(), trig["message"], *m)) {
        tick.triggered = true;
        tick.trigger_id = m->id;
        tick.trigger_extended = m->extended;
      }
    } else {
      if (!ext && id > can::kSffMask) {
        t.ctx().error(trig["id"].Mark(), "identifier above 0x7FF needs 'extended: true'");
      } else {
        tick.triggered = true;
        tick.trigger_id = static_cast<std::uint32_t>(id);
        tick.trigger_extended = ext;
      }
    }
  }
  t.finish();
}

}  // namespace tcestd::config::detail
