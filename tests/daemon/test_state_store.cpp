// The learned state in the running daemon: the live store's writer thread, TcLearnedState in
// the BUS frame, the pipeline's restore.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <algorithm>
#include <array>
#include <utility>

#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/daemon/state_store.hpp"

#include "learned_state_fixtures.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/estimators/pipeline.hpp"

using namespace tcestd;
using namespace fixture;

TEST_CASE("the friction frame sits at base_id + 5 and carries the table's outputs",
          "[state][can]") {
  config::OutputConfig oc;
  daemon::OutputFrames frames(oc);
  est::Outputs o;
  o.mu_table = 0.11234;
  o.mu_table_sd = 0.000321;
  o.t_c_table_nm = 412.5;
  o.t_c_fused_nm = -20.25;
  o.valid_bits = est::output_valid::kMuTable | est::output_valid::kTableTorque;  // fused not valid
  daemon::HealthCounters h;
  h.learned = daemon::LearnedStateStatus::kMovedAside;  // a file moved aside
  daemon::OutputFrameSet f{};
  frames.encode(o, h, f);
  CHECK(f[4].id == oc.base_id + 4);
  CHECK(f[5].id == oc.base_id + 5);
  CHECK(f[3].id == oc.base_id + 3);
  CHECK(frames.decode(f, "TcMuTable") == Approx(0.11234).margin(1e-5));
  CHECK(frames.decode(f, "TcMuTableSd") == Approx(0.000321).margin(1e-6));
  CHECK(frames.decode(f, "TcTorqueTable") == Approx(412.5));
  CHECK(std::isnan(frames.decode(f, "TcTorqueFused")));
  CHECK(frames.decode(f, "TcLearnedState") == 3.0);
}

TEST_CASE(
    "the live store: the writer thread saves the slot and a failed save is counted and the "
    "old file stays",
    "[state][store]") {
  config::Config c;
  c.vehicle_name = "car";
  c.pipeline.friction.table = axis4();
  const std::string dir = temp_dir();
  const std::string path = dir + "/" + daemon::kLearnedStateFileName;
  est::Pipeline p(c.pipeline);
  auto wait_idle = [](daemon::LearnedStateStore& s, std::uint64_t done) {
    for (int k = 0; k < 2000; ++k) {
      const auto r = s.report();
      if (r.saves + r.failures >= done) return r;
      ::usleep(1000);
    }
    return s.report();
  };
  {
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kDefaulted);  // no file yet
    REQUIRE(store.request(p));
    const auto r = wait_idle(store, 1);
    CHECK(r.saves == 1);
    CHECK_FALSE(r.last_failed);
    const auto id = daemon::learned_state_identity("car", axis4());
    const auto l = daemon::load_learned_state(path, id);
    CHECK(l.status == daemon::LearnedStateStatus::kRestored);
    CHECK(l.sequence == 1);
  }
  const std::vector<char> good = read_file(path);
  {
    // The temp file's name taken by a folder: refused, never removed, nothing replaces the
    // file.
    REQUIRE(::mkdir((path + ".tmp").c_str(), 0700) == 0);
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kRestored);
    for (;;)
      if (store.request(p)) break;
    const auto r = wait_idle(store, 1);
    CHECK(r.failures == 1);
    CHECK(r.last_failed);
    REQUIRE(r.last_error.step != nullptr);
    CHECK(std::string(r.last_error.step) == daemon::kSaveStepTmpNotFile);
    CHECK(read_file(path) == good);
    CHECK_FALSE(store.save_now(p, msg));  // the synchronous final save fails the same way
    INFO(msg);
    CHECK(msg.find(path + ".tmp: ") == 0);
    CHECK(msg.find("remove it") != std::string::npos);
    CHECK(msg.find("previous file is kept") != std::string::npos);
    CHECK(store.report().failures == 2);
    CHECK(read_file(path) == good);
    ::rmdir((path + ".tmp").c_str());
  }
  {
    // A symbolic link there, to a decoy: the writer thread refuses it, the decoy is kept.
    const std::string decoy = dir + "/decoy";
    write_file(decoy, {'d'});
    REQUIRE(::symlink(decoy.c_str(), (path + ".tmp").c_str()) == 0);
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kRestored);
    for (;;)
      if (store.request(p)) break;
    const auto r = wait_idle(store, 1);
    CHECK(r.failures == 1);
    REQUIRE(r.last_error.step != nullptr);
    CHECK(std::string(r.last_error.step) == daemon::kSaveStepTmpLink);
    CHECK(read_file(decoy) == std::vector<char>{'d'});
    CHECK(read_file(path) == good);
    std::remove((path + ".tmp").c_str());
    std::remove(decoy.c_str());
    // Removed, the next save goes through.
    for (;;)
      if (store.request(p)) break;
    CHECK(wait_idle(store, 2).saves == 1);
  }
  {
    daemon::LearnedStateStore none("", c);
    std::string msg;
    CHECK(none.load(p, msg) == daemon::LearnedStateStatus::kNone);
    CHECK_FALSE(none.request(p));
  }
  CHECK(daemon::live_state_dir("", "/var/lib/tcestd/can0:/var/lib/other") ==
        "/var/lib/tcestd/can0");
  CHECK(daemon::live_state_dir("/x", "/var/lib/tcestd/can0") == "/x");
  CHECK(daemon::live_state_dir("", nullptr).empty());
  remove_dir(dir);
}

TEST_CASE("the pipeline restores the backstepping's state only when it is the scheme", "[state]") {
  est::PipelineParams pp;
  pp.touchpoint.scheme = est::TouchpointScheme::kBackstepping;
  est::Pipeline a(pp);
  est::PipelineLearnedState s = a.learned_state();
  REQUIRE(s.has_backstepping);
  s.backstepping.theta_nm += 0.01;
  s.backstepping.samples = 123;
  s.backstepping.valid = true;
  est::Pipeline b(pp);
  REQUIRE(b.set_learned_state(s));
  CHECK(b.learned_state().backstepping.samples == 123);
  CHECK(b.learned_state().backstepping.theta_nm == s.backstepping.theta_nm);
  // A schema-2 file has none: the scheme keeps its prior.
  est::PipelineLearnedState old = s;
  old.has_backstepping = false;
  est::Pipeline c(pp);
  REQUIRE(c.set_learned_state(old));
  CHECK(c.learned_state().backstepping.samples == 0);
  // A bad one is refused as a whole: the table is not taken either.
  est::PipelineLearnedState bad = s;
  bad.backstepping.p_cov = -1.0;
  bad.engagements = 77;
  est::Pipeline d(pp);
  CHECK_FALSE(d.set_learned_state(bad));
  CHECK(d.learned_state().engagements == 0);
  // Under the adaptive scheme the backstepping's part is not applied.
  est::PipelineParams pa;
  est::Pipeline e(pa);
  REQUIRE(e.set_learned_state(s));
  CHECK(e.learned_state().backstepping.samples == 0);
}
