#include "tcestd/estimators/torque/converter.hpp"

#include <cmath>

namespace tcestd::est {

double converter_torque_ratio(const ConverterParams& p, double speed_ratio) {
  if (p.points == 0 || !std::isfinite(speed_ratio) || speed_ratio >= 1.0) return 1.0;
  const std::size_t n = p.points;
  if (speed_ratio <= p.speed_ratio[0]) return p.torque_ratio[0];
  if (speed_ratio >= p.speed_ratio[n - 1]) return p.torque_ratio[n - 1];
  std::size_t k = 1;
  while (p.speed_ratio[k] < speed_ratio) ++k;
  const double x0 = p.speed_ratio[k - 1], x1 = p.speed_ratio[k];
  const double f = (speed_ratio - x0) / (x1 - x0);
  return p.torque_ratio[k - 1] + f * (p.torque_ratio[k] - p.torque_ratio[k - 1]);
}

double converter_torque_ratio(const ConverterParams& p, double engine_radps, double turbine_radps,
                              bool locked) {
  if (locked || !(engine_radps >= p.min_engine_speed_radps)) return 1.0;
  return converter_torque_ratio(p, turbine_radps / engine_radps);
}

}  // namespace tcestd::est
