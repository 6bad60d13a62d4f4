// Per-tick cost of the whole pipeline on a recorded drive, every estimator the configuration
// turns on (the example: EKF-UI torque, adaptive touchpoint, μ and the RLS table).
//
//   bench_pipeline [--log=DRIVE.log] [--config=VEHICLE.yaml] [benchmark options]
//       Google Benchmark: BM_PipelineTick (est::Pipeline::step on the drive's snapshots, ns
//       per tick) and BM_EngineTick (frames decoded into the input table, the tick, the six
//       output frames encoded; no file output), ns per tick.
//   bench_pipeline --ticks=N ...      run N pipeline ticks in run_pipeline_ticks() and exit:
//       for `valgrind --tool=callgrind --toggle-collect=*run_pipeline_ticks*`, whose total
//       divided by N is the instructions per tick (stable from run to run, unlike time).
//   bench_pipeline --allocs ...       heap allocations per tick after a warm-up pass over the
//       drive (malloc counted by daemon/src/alloc_count.cpp, as tcestd-alloccount does).
//
// The snapshots come from the same Engine that replay runs (TickSink::on_snapshot), so the
// pipeline sees the drive's real inputs: trigger windows, slip phases, stale inputs. The
// drive is cycled with its time shifted by its own length plus a second per pass, so time
// never runs backwards. Figures are printed, never asserted.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"

// daemon/src/alloc_count.cpp, linked into this benchmark: every malloc counted.
extern "C" unsigned long long tcestd_allocations() __attribute__((weak));

namespace {

using tcestd::daemon::Engine;
namespace est = tcestd::est;

struct Drive {
  tcestd::config::Config config;
  std::vector<std::pair<tcestd::can::Frame, std::int64_t>> frames;
  std::vector<est::Snapshot> snapshots;
  std::int64_t span_ns = 0;  ///< time shift per pass over the drive
};

struct CollectSink : tcestd::daemon::TickSink {
  std::vector<est::Snapshot>* out = nullptr;
  std::uint64_t ticks = 0;
  void on_tick(const est::Outputs& o, const tcestd::daemon::OutputFrameSet&) override {
    ++ticks;
    benchmark::DoNotOptimize(o.t_f_nm);
  }
  void on_snapshot(const est::Snapshot& s) override {
    if (out) out->push_back(s);
  }
};

Drive& drive() {
  static Drive d;
  return d;
}

std::string g_log = TCESTD_SOURCE_DIR "/data/drives/demo.log";
std::string g_config = TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml";

void load_drive() {
  Drive& d = drive();
  auto loaded = tcestd::config::load_config(g_config);
  if (!loaded.ok()) {
    std::fprintf(stderr, "bench_pipeline: %s\n", loaded.errors.front().to_string().c_str());
    std::exit(2);
  }
  d.config = std::move(loaded.config);
  tcestd::daemon::LogReadOptions opt;
  opt.path = g_log;
  opt.interfaces = d.config.interfaces;
  tcestd::daemon::LogReadCounts counts;
  std::string error;
  if (tcestd::daemon::read_log(
          opt, counts, error,
          [&](const tcestd::can::Frame& f, std::int64_t t) { d.frames.emplace_back(f, t); }) != 0) {
    std::fprintf(stderr, "bench_pipeline: %s\n", error.c_str());
    std::exit(2);
  }
  if (d.frames.empty()) {
    std::fprintf(stderr, "bench_pipeline: %s has no frames\n", g_log.c_str());
    std::exit(2);
  }
  CollectSink sink;
  sink.out = &d.snapshots;
  Engine e(d.config, sink);
  for (const auto& [f, t] : d.frames) e.on_frame(f, t);
  d.span_ns = d.frames.back().second - d.frames.front().second + 1'000'000'000;
  std::fprintf(stderr, "bench_pipeline: %s, %zu frames, %zu ticks; config %s\n", g_log.c_str(),
               d.frames.size(), d.snapshots.size(), g_config.c_str());
}

/// N pipeline ticks over the drive's snapshots, cycled. Not inlined: callgrind collects
/// only inside it (--toggle-collect).
__attribute__((noinline)) double run_pipeline_ticks(est::Pipeline& pipe, std::uint64_t n,
                                                    std::uint64_t& k, std::int64_t& shift) {
  const Drive& d = drive();
  double sum = 0.0;
  est::Snapshot s;
  for (std::uint64_t i = 0; i < n; ++i) {
    s = d.snapshots[k];
    s.time_ns += shift;
    const est::Outputs o = pipe.step(s);
    sum += o.t_f_nm;
    if (++k == d.snapshots.size()) {
      k = 0;
      shift += d.span_ns;
    }
  }
  return sum;
}

void BM_PipelineTick(benchmark::State& state) {
  est::Pipeline pipe(drive().config.pipeline);
  std::uint64_t k = 0;
  std::int64_t shift = 0;
  for (auto _ : state) benchmark::DoNotOptimize(run_pipeline_ticks(pipe, 1, k, shift));
  state.SetLabel("ns per tick = Time");
}
BENCHMARK(BM_PipelineTick);

void BM_EngineTick(benchmark::State& state) {
  const Drive& d = drive();
  CollectSink sink;
  Engine e(d.config, sink);
  std::size_t i = 0;
  std::int64_t shift = 0;
  for (auto _ : state) {
    // Frames up to and including the one that runs the next tick.
    const std::uint64_t before = sink.ticks;
    while (sink.ticks == before) {
      e.on_frame(d.frames[i].first, d.frames[i].second + shift);
      if (++i == d.frames.size()) {
        i = 0;
        shift += d.span_ns;
      }
    }
  }
  state.SetLabel("decode + tick + encode, ns per tick = Time");
}
BENCHMARK(BM_EngineTick);

int count_allocations() {
  if (!tcestd_allocations) {
    std::printf("allocations: not counted (built without alloc_count.cpp)\n");
    return 1;
  }
  const Drive& d = drive();
  const std::uint64_t n = d.snapshots.size();
  est::Pipeline pipe(d.config.pipeline);
  std::uint64_t k = 0;
  std::int64_t shift = 0;
  benchmark::DoNotOptimize(run_pipeline_ticks(pipe, n, k, shift));  // warm-up pass
  const unsigned long long a0 = tcestd_allocations();
  benchmark::DoNotOptimize(run_pipeline_ticks(pipe, n, k, shift));
  const unsigned long long pipe_allocs = tcestd_allocations() - a0;

  CollectSink sink;
  Engine e(d.config, sink);
  for (const auto& [f, t] : d.frames) e.on_frame(f, t);  // warm-up pass
  const std::uint64_t t0 = sink.ticks;
  const unsigned long long a1 = tcestd_allocations();
  for (const auto& [f, t] : d.frames) e.on_frame(f, t + d.span_ns);
  const unsigned long long engine_allocs = tcestd_allocations() - a1;
  const std::uint64_t engine_ticks = sink.ticks - t0;
  std::printf(
      "allocations after warm-up: pipeline %llu in %llu ticks (%.6f per tick); "
      "engine %llu in %llu ticks (%.6f per tick)\n",
      pipe_allocs, static_cast<unsigned long long>(n),
      static_cast<double>(pipe_allocs) / static_cast<double>(n), engine_allocs,
      static_cast<unsigned long long>(engine_ticks),
      engine_ticks ? static_cast<double>(engine_allocs) / static_cast<double>(engine_ticks) : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  long long ticks = -1;
  bool allocs = false;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--log=", 6) == 0) {
      g_log = argv[i] + 6;
    } else if (std::strncmp(argv[i], "--config=", 9) == 0) {
      g_config = argv[i] + 9;
    } else if (std::strncmp(argv[i], "--ticks=", 8) == 0) {
      ticks = std::atoll(argv[i] + 8);
    } else if (std::strcmp(argv[i], "--allocs") == 0) {
      allocs = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  load_drive();
  if (allocs) return count_allocations();
  if (ticks >= 0) {
    est::Pipeline pipe(drive().config.pipeline);
    std::uint64_t k = 0;
    std::int64_t shift = 0;
    const double sum = run_pipeline_ticks(pipe, static_cast<std::uint64_t>(ticks), k, shift);
    std::printf("ticks %lld (checksum %.6g)\n", ticks, sum);
    return 0;
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
