// tcsim speed: simulated seconds per wall-clock second, on the shipped scenarios, with every
// frame formatted as a candump line (the file write itself left out). The aim,
// an hour of driving in well under a minute, is printed here and never asserted in a test.
#include <benchmark/benchmark.h>

#include <string>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/simulator.hpp"

namespace {

struct FormatSink : tcestd::sim::Sink {
  char line[tcestd::can::kMaxLogLine];
  char row[1024];
  std::size_t bytes = 0;
  void on_frame(std::int64_t t, const tcestd::can::Frame& f) override {
    bytes += tcestd::can::format_log_line(line, t, "can0", f);
  }
  void on_truth(const tcestd::sim::TruthRow& r) override {
    bytes += tcestd::sim::format_truth_row(row, sizeof row, r);
  }
};

void run_scenario(benchmark::State& state, const char* name) {
  const auto cfg =
      tcestd::config::load_config(TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml");
  const auto sc = tcestd::sim::load_scenario(
      std::string(TCESTD_SOURCE_DIR "/tools/tcsim/scenarios/") + name + ".yaml");
  if (!cfg.ok() || !sc.ok()) {
    state.SkipWithError("cannot load the configuration or the scenario");
    return;
  }
  double simulated = 0.0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    FormatSink sink;
    tcestd::sim::Simulator sim(tcestd::sim::PlantParams{}, sc.scenario, 1, cfg.config);
    sim.run(sink);
    simulated += sim.time();
    bytes += sink.bytes;
    benchmark::DoNotOptimize(sink.bytes);
  }
  state.counters["sim_s"] = benchmark::Counter(simulated, benchmark::Counter::kAvgIterations);
  state.counters["realtime_x"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["wall_s_per_sim_hour"] = benchmark::Counter(
      simulated / 3600.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["MB_out"] =
      benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kAvgIterations);
}

void BM_TcsimDemo(benchmark::State& s) {
  run_scenario(s, "demo");
}
void BM_TcsimMixedHour(benchmark::State& s) {
  run_scenario(s, "mixed-hour");
}

}  // namespace

BENCHMARK(BM_TcsimDemo)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TcsimMixedHour)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_MAIN();
