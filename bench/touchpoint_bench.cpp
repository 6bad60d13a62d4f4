// Step cost of the touchpoint estimators and of the whole pipeline with each scheme.
// Figures are printed by Google Benchmark (ns per step); nothing is asserted.
#include <benchmark/benchmark.h>

#include <cmath>

#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"

using namespace tcestd::est;

namespace {

void BM_AdaptiveStep(benchmark::State& st) {
  AdaptiveTouchpoint est(AdaptiveParams{});
  int k = 0;
  for (auto _ : st) {
    const double u = 2.0 + std::sin(0.01 * k);
    const AdaptiveOutput o = est.step(AdaptiveInput{
        k * 10'000'000LL, u, 36.0 + 0.1 * std::sin(0.003 * k), -3.0, 1.8e-3, -1e-4, true, true});
    benchmark::DoNotOptimize(o.x_ct_m);
    ++k;
  }
}
BENCHMARK(BM_AdaptiveStep);

void BM_BacksteppingStep(benchmark::State& st) {
  DeadbeatBackstepping est(BacksteppingParams{});
  int k = 0;
  for (auto _ : st) {
    const double u = 2.0 + std::sin(0.01 * k);
    const BacksteppingOutput o = est.step(BacksteppingInput{
        k * 10'000'000LL, u, 36.0 + 0.1 * std::sin(0.003 * k), 1.8e-3, true, true});
    benchmark::DoNotOptimize(o.x_ct_m);
    ++k;
  }
}
BENCHMARK(BM_BacksteppingStep);

void BM_PipelineStep(benchmark::State& st) {
  PipelineParams p;
  p.touchpoint.scheme = static_cast<TouchpointScheme>(st.range(0));
  p.touchpoint.trigger.motor_voltage_max_v = 12.0;
  p.configured_inputs = ~0u;
  Pipeline pipe(p);
  Snapshot s;
  for (Role r : {Role::kWheelSpeedFl, Role::kWheelSpeedFr}) s[r] = {20.0, true};
  for (Role r : {Role::kWheelSpeedRl, Role::kWheelSpeedRr}) s[r] = {20.4, true};
  s[Role::kAccelX] = {1.0, true};
  s[Role::kEngineTorque] = {300.0, true};
  s[Role::kTorqueRatio] = {3.0, true};
  s[Role::kTirePressureFront] = {240e3, true};
  s[Role::kTirePressureRear] = {240e3, true};
  s[Role::kBrakeSwitch] = {0.0, true};
  std::int64_t k = 0;
  for (auto _ : st) {
    s.time_ns = k * 10'000'000;
    s[Role::kMotorVoltage] = {1.0 + std::sin(0.01 * static_cast<double>(k)), true};
    s[Role::kCamPosition] = {2.6 - 1e-4 * static_cast<double>(k % 1000), true};
    const Outputs o = pipe.step(s);
    benchmark::DoNotOptimize(o.x_ct_m);
    ++k;
  }
}
BENCHMARK(BM_PipelineStep)->Arg(0)->Arg(1)->Arg(2)->ArgName("scheme");

}  // namespace

BENCHMARK_MAIN();
