// The Pipeline: its estimators built from the parameters, the learned state it adopts and
// hands back, and step(), the list of its stages (the stages are in driveline_stages.cpp and
// clutch_stages.cpp).
#include "tcestd/estimators/pipeline.hpp"

#include <cmath>

namespace tcestd::est {

void share_vehicle(PipelineParams& p) {
  p.tire.vehicle = p.speed.vehicle = p.clutch.vehicle = p.ctm.vehicle = p.slip_comp.vehicle =
      p.ekf.model.vehicle = p.vehicle;
}

Pipeline::Pipeline(const Params& p)
    : p_(p),
      tire_(p.tire),
      accel_(p.accel),
      radius_comp_(p.radius_comp),
      speed_(p.speed),
      clutch_(p.clutch),
      slip_comp_(p.slip_comp),
      ctm_(p.ctm),
      ekf_(p.ekf),
      touchpoint_(p.touchpoint),
      mu_(p.friction.direct),
      table_(p.friction.table),
      fusion_([&p] {
        TorqueFusionParams f = p.friction.fusion;
        f.min_normal_force_n = p.friction.direct.min_normal_force_n;
        return f;
      }()),
      cam_ref_(p.cam_reference) {}

void Pipeline::reset() {
  tire_.reset();
  accel_.reset();
  radius_comp_.reset();
  speed_.reset();
  clutch_.reset();
  slip_comp_.reset();
  ctm_.reset();
  ekf_.reset();
  last_clutch_ = ClutchState::kUnknown;
  touchpoint_cam_v_ = kNan;
  touchpoint_.reset();
  mu_.reset();
  table_.reset();
  fusion_.reset();
  engagements_ = 0;
  learned_this_phase_ = false;
  ball_valid_ = false;
  cam_ref_.reset();
}

PipelineLearnedState Pipeline::learned_state() const {
  return PipelineLearnedState{touchpoint_.learned_state(),
                              table_.state(),
                              engagements_,
                              fusion_.mean_square_disagreement(),
                              touchpoint_.backstepping_learned_state(),
                              true};
}

bool Pipeline::set_learned_state(const PipelineLearnedState& s) {
  // Check everything before changing anything: never a partial restore.
  AdaptiveTable probe(p_.friction.table);
  if (s.has_table && !probe.set_state(s.table)) return false;
  const bool fusion_saved = !std::isnan(s.fusion_mean_square_nm2);  // NaN: a schema-1 file
  TorqueFusion fusion_probe(fusion_.params());
  if (fusion_saved && !fusion_probe.set_mean_square_disagreement(s.fusion_mean_square_nm2))
    return false;
  const bool backstepping_saved = s.has_touchpoint && s.has_backstepping;
  if (p_.touchpoint.scheme == TouchpointScheme::kAdaptive && s.has_touchpoint &&
      !touchpoint_.set_learned_state(s.touchpoint))
    return false;
  if (p_.touchpoint.scheme == TouchpointScheme::kBackstepping && backstepping_saved) {
    DeadbeatBackstepping probe_bs(TouchpointStage::backstepping_params(p_.touchpoint));
    if (!probe_bs.set_learned_state(s.backstepping)) return false;
  }
  if (s.has_table)
    table_.set_state(s.table);
  else
    table_.reset();  // the configured prior
  if (p_.touchpoint.scheme == TouchpointScheme::kBackstepping && backstepping_saved)
    touchpoint_.set_backstepping_learned_state(s.backstepping);
  if (fusion_saved)
    fusion_.set_mean_square_disagreement(s.fusion_mean_square_nm2);
  else
    fusion_.reset();  // the fusion's configured prior
  engagements_ = s.has_table ? s.engagements : 0;
  return true;
}

Outputs Pipeline::step(const Snapshot& s) {
  Outputs out;
  out.time_ns = s.time_ns;
  input_status_stage(s, out);
  DrivelineTick d;
  tire_radius_stage(s, d, out);
  acceleration_phase_stage(s, d, out);
  radius_compensation_stage(s, d, out);
  clutch_state_stage(s, d, out);
  slip_compensation_stage(s, d);
  vehicle_speed_stage(s, d, out);
  transmission_torque_stage(s, d, out);
  front_torque_stage(s, d, out);
  rear_torque_stage(d, out);
  touchpoint_stage(s, out);
  friction_stage(out);
  return out;
}

void Pipeline::input_status_stage(const Snapshot& s, Outputs& out) const {
  for (std::size_t r = 0; r < kRoleCount; ++r)
    if ((p_.configured_inputs >> r & 1u) && !s.in[r].valid) out.stale_inputs |= 1u << r;
  out.health |= output_health::kTouchpointNotEstimated | output_health::kMuNotEstimated;
  // A shift or a traction-control intervention, where the bus says so.
  const auto active = [&s](Role r) { return s[r].valid && s[r].value > 0.5; };
  if (active(Role::kShiftInProgress) || active(Role::kTractionControl))
    out.health |= output_health::kTorqueDisturbed;
}

}  // namespace tcestd::est
