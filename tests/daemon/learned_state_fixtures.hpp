// Shared by the learned-state tests: states whose every value follows from their sequence,
// temporary folders, files read and written whole.
#pragma once

#include <catch2/catch.hpp>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "tcestd/daemon/learned_state_file.hpp"

namespace fixture {

using namespace tcestd;

inline std::string temp_dir() {
  char tmpl[] = "/tmp/tcestd-state-XXXXXX";
  REQUIRE(::mkdtemp(tmpl) != nullptr);
  return tmpl;
}

// A state whose every value follows from its sequence number, so a mixed file shows.
inline est::PipelineLearnedState state_for(std::uint64_t seq, std::size_t nodes = 4) {
  est::PipelineLearnedState s;
  s.touchpoint.theta_nm = 1.0 + double(seq);
  s.touchpoint.samples = static_cast<std::uint32_t>(seq);
  s.touchpoint.valid = true;
  s.table.node_count = nodes;
  for (std::size_t k = 0; k < nodes; ++k) {
    s.table.nodes_rpm[k] = 5.0 * double(k);
    s.table.theta[k] = 0.1 + 1e-6 * double(seq) + double(k);
    s.table.r_diag[k] = 2.0 + double(seq);
    s.table.r_off[k] = k + 1 < nodes ? 0.5 : 0.0;
    s.table.counts[k] = static_cast<std::uint32_t>(seq + k);
  }
  s.table.residual_var = 1e-4;
  s.table.updates = seq * 10;
  s.engagements = seq;
  s.fusion_mean_square_nm2 = 100.0 + double(seq);
  s.has_backstepping = true;
  s.backstepping.theta_nm = -1.0 - double(seq);
  s.backstepping.p_cov = 0.01 + 1e-3 * double(seq);
  s.backstepping.prior_gain = 0.5;
  s.backstepping.last_a = 0.99;
  for (std::size_t l = 0; l < 5; ++l) {
    s.backstepping.coef_sum[l] = 1e-3 * double(seq + l);
    s.backstepping.resid_cov[l] = 1e-9 * double(seq + 2 * l);
  }
  s.backstepping.samples = static_cast<std::uint32_t>(3 * seq);
  s.backstepping.valid = true;
  return s;
}

inline bool consistent(const est::PipelineLearnedState& s, std::uint64_t seq) {
  const est::PipelineLearnedState e = state_for(seq);
  if (s.table.node_count != e.table.node_count || s.engagements != seq) return false;
  for (std::size_t k = 0; k < e.table.node_count; ++k)
    if (s.table.theta[k] != e.table.theta[k] || s.table.counts[k] != e.table.counts[k])
      return false;
  return s.touchpoint.theta_nm == e.touchpoint.theta_nm &&
         s.fusion_mean_square_nm2 == e.fusion_mean_square_nm2 && s.has_backstepping &&
         s.backstepping.theta_nm == e.backstepping.theta_nm &&
         s.backstepping.p_cov == e.backstepping.p_cov &&
         s.backstepping.coef_sum == e.backstepping.coef_sum &&
         s.backstepping.resid_cov == e.backstepping.resid_cov &&
         s.backstepping.samples == e.backstepping.samples && s.backstepping.valid;
}

inline std::vector<char> read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline void write_file(const std::string& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), std::streamsize(b.size()));
}
inline std::vector<std::string> list_dir(const std::string& d) {
  std::vector<std::string> out;
  DIR* dir = ::opendir(d.c_str());
  while (dirent* e = ::readdir(dir))
    if (e->d_name[0] != '.') out.emplace_back(e->d_name);
  ::closedir(dir);
  return out;
}
inline void remove_dir(const std::string& d) {
  for (const auto& n : list_dir(d)) std::remove((d + "/" + n).c_str());
  ::rmdir(d.c_str());
}

inline est::AdaptiveTableParams axis4() {
  est::AdaptiveTableParams p;
  for (std::size_t k = 0; k < 4; ++k) p.nodes_rpm[k] = 5.0 * double(k);
  return p;
}

// An older schema rebuilt from a current encoding: schema 4 is schema 5 without its
// provenance block, schema 3 is schema 4's payload under a CRC over bytes 0..39 and the
// payload, schema 2 is schema 3 without the backstepping block, schema 1 is schema 2 without
// the fusion's m (the last f64).
inline std::vector<std::uint8_t> as_schema(std::vector<std::uint8_t> b, std::uint32_t version,
                                           std::size_t drop) {
  REQUIRE(b.size() > daemon::kLearnedStateHeaderSize + drop);
  b.resize(b.size() - drop);
  auto put_u32 = [&b](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put_u32(8, version);
  put_u32(12, static_cast<std::uint32_t>(b.size() - daemon::kLearnedStateHeaderSize));
  put_u32(40, 0);
  put_u32(40, daemon::learned_state_crc(b.data(), b.size(), version));
  return b;
}

}  // namespace fixture
