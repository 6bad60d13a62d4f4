// The learned-state file on disk: corruption (truncated, any single flipped bit, wrong
// version, other node axis, other vehicle) moved aside and never overwritten, and the killer test:
// a child process saving in a loop is SIGKILLed at random points hundreds of times; afterwards the
// file always loads and holds either the old or a newer complete state.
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

using namespace tcestd;
using namespace fixture;

TEST_CASE("corrupt, incompatible or foreign files are moved aside, defaults used", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  est::AdaptiveTableParams other_axis = axis4();
  other_axis.nodes_rpm[3] = 20.0;
  struct Case {
    const char* name;
    void (*spoil)(std::vector<char>&);
    daemon::LearnedStateIdentity load_as;
    const char* why;
  };
  const Case cases[] = {
      {"truncated", [](std::vector<char>& b) { b.resize(b.size() - 9); }, id, "length"},
      {"truncated header", [](std::vector<char>& b) { b.resize(20); }, id, "truncated"},
      {"empty", [](std::vector<char>& b) { b.clear(); }, id, "truncated"},
      {"flipped bit", [](std::vector<char>& b) { b[70] = char(b[70] ^ 0x10); }, id, "CRC"},
      {"flipped header bit", [](std::vector<char>& b) { b[17] = char(b[17] ^ 1); }, id, "CRC"},
      {"wrong version", [](std::vector<char>& b) { b[8] = 99; }, id, "version"},
      {"bad magic", [](std::vector<char>& b) { b[0] = 'X'; }, id, "magic"},
      {"other node axis", [](std::vector<char>&) {},
       daemon::learned_state_identity("car", other_axis), "axis"},
      {"other vehicle", [](std::vector<char>&) {}, daemon::learned_state_identity("van", axis4()),
       "vehicle"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string dir = temp_dir();
    const std::string path = dir + "/learned.state";
    std::string err;
    REQUIRE(daemon::save_learned_state(path, state_for(3), id, 3, err));
    std::vector<char> b = read_file(path);
    c.spoil(b);
    write_file(path, b);
    const auto l = daemon::load_learned_state(path, c.load_as);
    CHECK(l.status == daemon::LearnedStateStatus::kMovedAside);
    CHECK(l.message.find(c.why) != std::string::npos);
    // Moved aside with a timestamped name, byte for byte; the path is free for a new save.
    REQUIRE_FALSE(l.moved_to.empty());
    CHECK(l.moved_to.find(".bad-") != std::string::npos);
    CHECK(read_file(l.moved_to) == b);
    CHECK(list_dir(dir).size() == 1);
    // A second bad file in the same second gets its own name: nothing is overwritten.
    write_file(path, b);
    const auto l2 = daemon::load_learned_state(path, c.load_as);
    CHECK(l2.moved_to != l.moved_to);
    CHECK(list_dir(dir).size() == 2);
    remove_dir(dir);
  }
}

TEST_CASE("check_state_dir: an existing folder writable by its owner only", "[state][path]") {
  const std::string dir = temp_dir();  // mkdtemp: 0700
  CHECK(daemon::check_state_dir(dir).empty());
  REQUIRE(::chmod(dir.c_str(), 0750) == 0);  // readable by others is fine
  CHECK(daemon::check_state_dir(dir).empty());
  for (const mode_t m : {mode_t(01777), mode_t(0777), mode_t(0770), mode_t(0702)}) {
    REQUIRE(::chmod(dir.c_str(), m) == 0);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", unsigned(m));
    const std::string e = daemon::check_state_dir(dir);
    INFO(e);
    CHECK(e == dir + ": group- or world-writable (mode " + mode +
                   "): a learned-state folder must be writable by its owner only; chmod go-w " +
                   dir + " or choose another folder");
  }
  REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  // A symbolic link to a folder is followed (systemd's DynamicUser= makes StateDirectory=
  // one): the folder it reaches is checked.
  const std::string target = temp_dir();
  const std::string link = dir + "/link";
  REQUIRE(::symlink(target.c_str(), link.c_str()) == 0);
  CHECK(daemon::check_state_dir(link).empty());
  REQUIRE(::chmod(target.c_str(), 01777) == 0);
  CHECK(daemon::check_state_dir(link).find("group- or world-writable (mode 1777)") !=
        std::string::npos);
  ::rmdir(target.c_str());
  // Not a folder, or none.
  write_file(dir + "/file", {'x'});
  CHECK(daemon::check_state_dir(dir + "/file") ==
        dir + "/file: a regular file, not a folder: learned state needs a folder");
  CHECK(daemon::check_state_dir(dir + "/absent").find(dir + "/absent: No such file") == 0);
  CHECK(daemon::check_state_dir("/dev/null").find("/dev/null: a character device") == 0);
  struct stat tmp {};
  if (::stat("/tmp", &tmp) == 0 && (tmp.st_mode & 022) != 0)
    CHECK(daemon::check_state_dir("/tmp").find("/tmp: group- or world-writable") == 0);
  if (::geteuid() == 0) {
    // Root writes anywhere; a folder another user owns is refused all the same.
    REQUIRE(::chown(dir.c_str(), 4242, 4242) == 0);
    CHECK(daemon::check_state_dir(dir).find("owned by uid 4242") != std::string::npos);
    REQUIRE(::chown(dir.c_str(), 0, 0) == 0);
  } else {
    REQUIRE(::chmod(dir.c_str(), 0500) == 0);
    CHECK(daemon::check_state_dir(dir).find("not writable by this user") != std::string::npos);
    REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  }
  remove_dir(dir);
}

TEST_CASE("check_state_path: a regular file or a free name, in a folder that passes",
          "[state][path]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  CHECK(daemon::check_state_path(path).empty());  // not there yet
  write_file(path, {'x'});
  CHECK(daemon::check_state_path(path).empty());
  const std::string expected =
      ": a learned-state file must be a regular file or a path that does not exist yet";
  CHECK(daemon::check_state_path("/dev/null") == "/dev/null: a character device" + expected);
  CHECK(daemon::check_state_path(dir) == dir + ": a folder" + expected);
  REQUIRE(::mkfifo((dir + "/fifo").c_str(), 0600) == 0);
  CHECK(daemon::check_state_path(dir + "/fifo") == dir + "/fifo: a fifo" + expected);
  // A symbolic link to anything, a regular file included: a save would replace the link.
  for (const std::string& to : {std::string("/dev/null"), dir, dir + "/fifo", path}) {
    INFO(to);
    const std::string link = dir + "/link";
    REQUIRE(::symlink(to.c_str(), link.c_str()) == 0);
    CHECK(daemon::check_state_path(link) == link + ": a symbolic link" + expected);
    std::remove(link.c_str());
  }
  // The folder: missing, a file, or open to others.
  CHECK(daemon::check_state_path(dir + "/absent/learned.state").find(dir + "/absent: ") == 0);
  CHECK(daemon::check_state_path(path + "/learned.state").find(path + ": a regular file") == 0);
  REQUIRE(::chmod(dir.c_str(), 01777) == 0);
  CHECK(daemon::check_state_path(path).find(dir + ": group- or world-writable (mode 1777)") == 0);
  REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  CHECK(daemon::check_state_path("").find("empty") != std::string::npos);
  remove_dir(dir);
}

TEST_CASE("load_learned_state reads and moves aside regular files only", "[state][path]") {
  const std::string dir = temp_dir();
  const auto id = daemon::learned_state_identity("car", axis4());
  // A link to a bad file: neither read through nor moved; the link and its target stay.
  const std::string target = dir + "/target";
  write_file(target, {'b', 'a', 'd'});
  const std::string link = dir + "/link.state";
  REQUIRE(::symlink(target.c_str(), link.c_str()) == 0);
  auto l = daemon::load_learned_state(link, id);
  INFO(l.message);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.moved_to.empty());
  CHECK(l.message.find("a symbolic link") != std::string::npos);
  struct stat st {};
  REQUIRE(::lstat(link.c_str(), &st) == 0);
  CHECK(S_ISLNK(st.st_mode));
  CHECK(read_file(target) == std::vector<char>{'b', 'a', 'd'});
  // A folder and a fifo (whose open does not wait for a writer).
  const std::string sub = dir + "/sub.state";
  REQUIRE(::mkdir(sub.c_str(), 0700) == 0);
  l = daemon::load_learned_state(sub, id);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.message.find("a folder") != std::string::npos);
  const std::string fifo = dir + "/fifo.state";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  l = daemon::load_learned_state(fifo, id);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.message.find("a fifo") != std::string::npos);
  CHECK(list_dir(dir).size() == 4);  // nothing moved aside
  ::rmdir(sub.c_str());
  remove_dir(dir);
}

TEST_CASE("the estimators' own check rejects a state (R not positive definite)", "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  est::AdaptiveTableParams p = axis4();
  const auto id = daemon::learned_state_identity("car", p);
  est::PipelineLearnedState s = state_for(1);
  s.table.r_diag[1] = -1.0;
  std::string err;
  REQUIRE(daemon::save_learned_state(path, s, id, 1, err));
  auto accept = [](const est::PipelineLearnedState& st, void* ctx) {
    est::AdaptiveTable t(*static_cast<est::AdaptiveTableParams*>(ctx));
    return t.set_state(st.table);
  };
  const auto l = daemon::load_learned_state(path, id, accept, &p);
  CHECK(l.status == daemon::LearnedStateStatus::kMovedAside);
  remove_dir(dir);
}

TEST_CASE("killer test: SIGKILL at random points never leaves a bad file", "[state][killer]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  REQUIRE(daemon::save_learned_state(path, state_for(1), id, 1, err));
  std::uint64_t old_seq = 1;
  // The kills fall from the start of the writer to past its first whole save: the window is
  // the slowest of five children that fork, save once and exit (two fsyncs; far longer under
  // an emulator or on a loaded machine), twice over, and at least 3 ms.
  auto one_save_us = [&] {
    const auto a = std::chrono::steady_clock::now();
    const pid_t child = ::fork();
    if (child == 0) {
      std::string e;
      daemon::save_learned_state(path, state_for(old_seq), id, old_seq, e);
      ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() -
                                                                 a)
        .count();
  };
  long long save_us = 0;
  for (int k = 0; k < 5; ++k) save_us = std::max<long long>(save_us, one_save_us());
  const int window_us = static_cast<int>(std::clamp<long long>(2 * save_us, 3000, 200'000));
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> delay_us(0, window_us);
  const auto t0 = std::chrono::steady_clock::now();
  int kills = 0, advanced = 0;
  for (int round = 0; round < 600; ++round) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      // The writer: the real save path, as fast as it goes, until killed.
      std::string e;
      for (std::uint64_t s = old_seq + 1;; ++s)
        daemon::save_learned_state(path, state_for(s), id, s, e);
    }
    ::usleep(static_cast<useconds_t>(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ++kills;
    const auto l = daemon::load_learned_state(path, id);
    INFO("round " << round << ": " << l.message);
    REQUIRE(l.status == daemon::LearnedStateStatus::kRestored);
    REQUIRE(l.sequence >= old_seq);            // the old state or a newer one, never older
    REQUIRE(consistent(l.state, l.sequence));  // and whole: never a mix of two
    if (l.sequence > old_seq) ++advanced;
    old_seq = l.sequence;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("killer test: " << kills << " kills in " << s << " s (window " << window_us
                       << " us, one save " << save_us << " us), the state advanced in " << advanced
                       << " rounds, last sequence " << old_seq);
  CHECK(advanced > 0);
  remove_dir(dir);
}

TEST_CASE(
    "the temporary file never follows a link: a planted symbolic link is refused, the "
    "decoy and the old file unchanged",
    "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const std::string decoy = dir + "/decoy";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  REQUIRE(daemon::save_learned_state(path, state_for(1), id, 1, err));
  const std::vector<char> old = read_file(path);
  const std::vector<char> decoy_bytes = {'k', 'e', 'e', 'p'};
  write_file(decoy, decoy_bytes);
  REQUIRE(::symlink(decoy.c_str(), (path + ".tmp").c_str()) == 0);
  CHECK_FALSE(daemon::save_learned_state(path, state_for(2), id, 2, err));
  INFO(err);
  CHECK(err.find(path + ".tmp") == 0);
  CHECK(err.find("symbolic link") != std::string::npos);
  CHECK(err.find("remove it") != std::string::npos);
  CHECK(read_file(decoy) == decoy_bytes);
  CHECK(read_file(path) == old);
  struct stat st {};
  REQUIRE(::lstat((path + ".tmp").c_str(), &st) == 0);
  CHECK(S_ISLNK(st.st_mode));  // not ours to remove
  // A dangling link is refused as well: the exclusive open would otherwise create its target.
  std::remove((path + ".tmp").c_str());
  REQUIRE(::symlink((dir + "/created").c_str(), (path + ".tmp").c_str()) == 0);
  CHECK_FALSE(daemon::save_learned_state(path, state_for(2), id, 2, err));
  CHECK(::access((dir + "/created").c_str(), F_OK) != 0);
  CHECK(read_file(path) == old);
  remove_dir(dir);
}

TEST_CASE(
    "a leftover temporary file is removed and the save proceeds; a hard link there "
    "leaves its other name untouched",
    "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  // A crash between open and rename leaves a partial temporary file.
  write_file(path + ".tmp", {'h', 'a', 'l', 'f'});
  REQUIRE(daemon::save_learned_state(path, state_for(4), id, 4, err));
  auto l = daemon::load_learned_state(path, id);
  CHECK(l.status == daemon::LearnedStateStatus::kRestored);
  CHECK(consistent(l.state, 4));
  CHECK(list_dir(dir).size() == 1);
  // A second name of another file: unlink(2) removes the name, the file keeps its bytes.
  const std::string other = dir + "/other";
  const std::vector<char> other_bytes = {'o', 't', 'h', 'e', 'r'};
  write_file(other, other_bytes);
  REQUIRE(::link(other.c_str(), (path + ".tmp").c_str()) == 0);
  REQUIRE(daemon::save_learned_state(path, state_for(5), id, 5, err));
  CHECK(read_file(other) == other_bytes);
  l = daemon::load_learned_state(path, id);
  CHECK(consistent(l.state, 5));
  CHECK(list_dir(dir).size() == 2);
  remove_dir(dir);
}
