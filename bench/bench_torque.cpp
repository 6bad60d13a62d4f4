// ns per step of the EKF-UI alone and of the whole pipeline with each torque model.
#include <benchmark/benchmark.h>

#include "plant.hpp"
#include "tcestd/estimators/pipeline.hpp"

using namespace tcestd;
using namespace tcestd::est;

// Argument 0: the unknown-input recursion; 1: the random-walk input model; 2, 3: the same with
// the transient tire (R.1), relaxation length 0.35 m on both axles.
static void BM_EkfUiStep(benchmark::State& state) {
  EkfUiParams params;
  if (state.range(0) % 2 == 1) params.input_model = EkfInputModel::kRandomWalk;
  if (state.range(0) >= 2)
    params.model.vehicle.relaxation_length_front_m = params.model.vehicle.relaxation_length_rear_m =
        0.35;
  EkfUi f(params);
  test::LinearTirePlant pl;
  pl.start(10.0, 300.0, 900.0);
  std::int64_t k = 0;
  for (auto _ : state) {
    EkfUiInput in;
    in.time_ns = ++k * 10'000'000;
    in.w_f_radps = pl.w_f + 1e-4 * static_cast<double>(k & 7);
    in.w_r_radps = pl.w_r;
    in.v_mps = pl.v;
    in.known = ekf_ui::KnownInputs{900.0, 0.0, 0.4, 0.4};
    in.measurements_valid = in.t_to_valid = in.active = true;
    benchmark::DoNotOptimize(f.step(in));
  }
}
BENCHMARK(BM_EkfUiStep)->DenseRange(0, 3);

static void BM_PipelineStep(benchmark::State& state) {
  PipelineParams p;
  p.torque.model = static_cast<TorqueModel>(state.range(0));
  for (std::size_t r = 0; r < kRoleCount; ++r) p.configured_inputs |= 1u << r;
  Pipeline pipe(p);
  Snapshot s;
  for (auto& in : s.in) in = Sample{0.0, true};
  s[Role::kWheelSpeedFl] = s[Role::kWheelSpeedFr] = Sample{25.1, true};
  s[Role::kWheelSpeedRl] = s[Role::kWheelSpeedRr] = Sample{25.3, true};
  s[Role::kAccelX] = Sample{1.0, true};
  s[Role::kCamPosition] = Sample{3.0, true};
  s[Role::kEngineTorque] = Sample{300.0, true};
  s[Role::kTorqueRatio] = Sample{3.0, true};
  s[Role::kTirePressureFront] = s[Role::kTirePressureRear] = Sample{240e3, true};
  std::int64_t k = 0;
  for (auto _ : state) {
    s.time_ns = ++k * 10'000'000;
    s[Role::kWheelSpeedFl].value = 25.1 + 1e-3 * static_cast<double>(k & 7);
    benchmark::DoNotOptimize(pipe.step(s));
  }
  state.SetLabel(std::string(kTorqueModelNames[static_cast<std::size_t>(state.range(0))]));
}
BENCHMARK(BM_PipelineStep)->DenseRange(0, 3);

BENCHMARK_MAIN();
