// tcsim: simulate a 4WD drive and write it as a candump log with a ground-truth CSV beside it.
//
// usage: tcsim --scenario NAME|FILE.yaml --config VEHICLE.yaml --out drive.log
//              [--truth truth.csv] [--seed N] [--vehicle N] [--list]
//        tcsim --vehicle N --write-vehicle DIR
//
// NAME is a scenario shipped in tools/tcsim/scenarios (see --list). --vehicle N simulates
// vehicle N of the family (0, the default, is the example pickup); --write-vehicle writes its
// maker data, DIR/vehicle-N.dbc and DIR/vehicle-N.yaml (docs/tcsim.md, The vehicle family).
// Bad input (options, scenario or configuration) is reported as `file:line:col: what was
// expected`, exit code 2.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/tcsim/family.hpp"
#include "tcestd/tcsim/simulator.hpp"

namespace {

namespace fs = std::filesystem;

int usage(const char* why) {
  if (why) std::fprintf(stderr, "tcsim: %s\n", why);
  std::fprintf(stderr,
               "usage: tcsim --scenario NAME|FILE.yaml --config VEHICLE.yaml --out drive.log "
               "[--truth truth.csv] [--seed N] [--vehicle N]\n"
               "       tcsim --vehicle N --write-vehicle DIR\n       tcsim --list\n");
  return 2;
}

std::string scenario_dir() {
  if (const char* env = std::getenv("TCSIM_SCENARIO_DIR")) return env;
  return TCSIM_SCENARIO_DIR;
}

std::string example_config() {
  if (const char* env = std::getenv("TCSIM_EXAMPLE_CONFIG")) return env;
  return TCSIM_EXAMPLE_CONFIG;
}

bool read_file(const std::string& path, std::string& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char buf[65536];
  std::size_t k;
  while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, k);
  const bool ok = !std::ferror(f);
  std::fclose(f);
  return ok;
}

bool write_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    return false;
  }
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  ok &= std::fclose(f) == 0;
  if (!ok) std::fprintf(stderr, "%s: writing failed\n", path.c_str());
  return ok;
}

// DIR/vehicle-N.dbc and DIR/vehicle-N.yaml; 0 on success, else the exit code.
int write_vehicle(std::uint64_t n, const std::string& dir) {
  using namespace tcestd::sim;
  std::string example;
  const std::string example_path = example_config();
  if (!read_file(example_path, example)) {
    std::perror(example_path.c_str());
    return 1;
  }
  const PlantParams p = draw_vehicle(n);
  const BusLayout bus = draw_bus(n, p);
  const std::string stem = "vehicle-" + std::to_string(n);
  std::string yaml;
  try {
    yaml = write_design_yaml(n, p, bus, example, stem + ".dbc");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", example_path.c_str(), e.what());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "%s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }
  if (!write_file((fs::path(dir) / (stem + ".dbc")).string(), write_dbc(n, bus)) ||
      !write_file((fs::path(dir) / (stem + ".yaml")).string(), yaml))
    return 1;
  std::fprintf(stderr, "tcsim: %s\ntcsim: wrote %s/%s.dbc and %s.yaml\n",
               describe_vehicle(n, p, bus).c_str(), dir.c_str(), stem.c_str(), stem.c_str());
  return 0;
}

class FileSink : public tcestd::sim::Sink {
 public:
  FileSink(std::FILE* log, std::FILE* truth, std::string iface)
      : log_(log), truth_(truth), iface_(std::move(iface)) {}
  void on_frame(std::int64_t t, const tcestd::can::Frame& f) override {
    const std::size_t n = tcestd::can::format_log_line(line_, t, iface_, f);
    ok_ &= std::fwrite(line_, 1, n, log_) == n;
  }
  void on_truth(const tcestd::sim::TruthRow& r) override {
    if (!truth_) return;
    const std::size_t n = tcestd::sim::format_truth_row(row_, sizeof row_, r);
    ok_ &= std::fwrite(row_, 1, n, truth_) == n;
    ++rows_;
  }
  bool ok() const { return ok_; }
  std::uint64_t rows() const { return rows_; }

 private:
  std::FILE* log_;
  std::FILE* truth_;
  std::string iface_;
  char line_[tcestd::can::kMaxLogLine];
  char row_[1024];
  bool ok_ = true;
  std::uint64_t rows_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_arg, config_path, out_path, truth_path;
  unsigned long long seed = 1, vehicle = 0;
  std::string write_dir;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--list") {
      list = true;
      continue;
    }
    if (a == "-h" || a == "--help") return usage(nullptr), 0;
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const char* v = argv[++i];
    if (a == "--scenario")
      scenario_arg = v;
    else if (a == "--config")
      config_path = v;
    else if (a == "--out")
      out_path = v;
    else if (a == "--truth")
      truth_path = v;
    else if (a == "--write-vehicle")
      write_dir = v;
    else if (a == "--seed" || a == "--vehicle") {
      char* end = nullptr;
      (a == "--seed" ? seed : vehicle) = std::strtoull(v, &end, 10);
      if (!end || *end || !*v || *v == '-')
        return usage(("expected a whole number after " + a).c_str());
    } else {
      return usage(("unknown option " + a).c_str());
    }
  }
  if (list) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(scenario_dir()))
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    for (const auto& n : names) {
      const auto s =
          tcestd::sim::load_scenario((fs::path(scenario_dir()) / (n + ".yaml")).string());
      std::printf("%-22s %s\n", n.c_str(), s.scenario.description.c_str());
    }
    return 0;
  }
  if (!write_dir.empty()) {
    if (const int rc = write_vehicle(vehicle, write_dir)) return rc;
    if (scenario_arg.empty() && config_path.empty() && out_path.empty()) return 0;
  }
  if (scenario_arg.empty() || config_path.empty() || out_path.empty())
    return usage("--scenario, --config and --out are required");

  std::string scenario_path = scenario_arg;
  if (!fs::exists(scenario_path))
    scenario_path = (fs::path(scenario_dir()) / (scenario_arg + ".yaml")).string();
  if (!fs::exists(scenario_path)) {
    std::fprintf(stderr, "%s: no such scenario (tcsim --list shows the shipped ones)\n",
                 scenario_arg.c_str());
    return 2;
  }
  const auto sl = tcestd::sim::load_scenario(scenario_path);
  for (const auto& e : sl.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!sl.ok()) return 2;
  const auto cl = tcestd::config::load_config(config_path);
  for (const auto& e : cl.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!cl.ok()) return 2;

  std::FILE* log = std::fopen(out_path.c_str(), "wb");
  if (!log) {
    std::perror(out_path.c_str());
    return 1;
  }
  std::FILE* truth = nullptr;
  if (!truth_path.empty()) {
    truth = std::fopen(truth_path.c_str(), "wb");
    if (!truth) {
      std::perror(truth_path.c_str());
      return 1;
    }
  }
  std::vector<char> b1(1 << 20), b2(1 << 20);
  std::setvbuf(log, b1.data(), _IOFBF, b1.size());
  if (truth) {
    std::setvbuf(truth, b2.data(), _IOFBF, b2.size());
    std::fprintf(truth, "%s\n", tcestd::sim::truth_csv_header().c_str());
  }
  const auto& cfg = cl.config;
  FileSink sink(log, truth, cfg.interfaces.empty() ? "can0" : cfg.interfaces.front());
  const auto t_start = std::chrono::steady_clock::now();
  tcestd::sim::Simulator sim(tcestd::sim::draw_vehicle(vehicle), sl.scenario, seed, cfg);
  const bool complete = sim.run(sink);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  bool ok = sink.ok();
  ok &= std::fclose(log) == 0;
  if (truth) ok &= std::fclose(truth) == 0;
  if (!ok) {
    std::fprintf(stderr, "tcsim: writing the output failed\n");
    return 1;
  }
  std::fprintf(
      stderr,
      "tcsim: %s%s seed %llu: %.1f s simulated in %.2f s, %llu frames, %llu truth rows, %u "
      "engagements%s\n",
      sl.scenario.name.c_str(), vehicle ? (" vehicle " + std::to_string(vehicle)).c_str() : "",
      seed, sim.time(), wall, static_cast<unsigned long long>(sim.frames()),
      static_cast<unsigned long long>(sink.rows()), sim.actuator().engagements(),
      complete ? "" : " (stopped at max_duration_s)");
  return 0;
}
