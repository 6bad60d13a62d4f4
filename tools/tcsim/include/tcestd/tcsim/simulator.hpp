// The simulator: runs a scenario through the plant (actuator + controller + vehicle), samples
// the sensors as the vehicle's ECUs do, encodes them in the configured CAN layout and period,
// and emits frames (with bus timing) and a ground-truth row every 10 ms.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/actuator.hpp"
#include "tcestd/tcsim/params.hpp"
#include "tcestd/tcsim/scenario.hpp"
#include "tcestd/tcsim/truth_row.hpp"
#include "tcestd/tcsim/vehicle.hpp"

namespace tcestd::sim {

/// First frame's epoch, as gendrive's: truth and estimates share the 10 ms grid from here.
inline constexpr std::int64_t kLogEpochNs = 1'765'000'000'000'000'000;

/// Where the simulator's output goes.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void on_frame(std::int64_t time_ns, const can::Frame& f) = 0;
  virtual void on_truth(const TruthRow& row) = 0;
};

class Simulator {
 public:
  /// `cfg` gives the CAN layout of each input role and the nominal touchpoint (for x_0); it is
  /// referenced, not copied, and must outlive the simulator.
  Simulator(const PlantParams& p, const Scenario& s, std::uint64_t seed, const config::Config& cfg);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs the whole scenario. Returns false if the scenario hit its max_duration_s guard.
  bool run(Sink& sink);
  /// Runs one driveline step (0.5 ms); returns false once the scenario is over.
  bool step(Sink& sink);

  double time() const;
  const Vehicle& vehicle() const;
  const ClutchActuator& actuator() const;
  std::uint64_t frames() const;
  std::size_t segment_index() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace tcestd::sim
