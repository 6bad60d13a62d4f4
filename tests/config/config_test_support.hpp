// What the configuration tests share: the example configuration and its DBC, edits of its
// text, the position of a line, the one error a mistake gives, a temporary folder.
#pragma once

#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"

using tcestd::config::load_config;
using tcestd::config::load_config_text;
using tcestd::est::Role;

namespace {

const std::string kExample = TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml";

inline std::string example_text() {
  std::ifstream f(kExample);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The example with `from` replaced by `to` (which must occur).
inline std::string mutate(const std::string& from, const std::string& to) {
  std::string t = example_text();
  const auto pos = t.find(from);
  REQUIRE(pos != std::string::npos);
  t.replace(pos, from.size(), to);
  return t;
}

// `text` with `from` replaced by `to` (which must occur).
inline std::string replace_in(std::string t, const std::string& from, const std::string& to) {
  const auto pos = t.find(from);
  REQUIRE(pos != std::string::npos);
  t.replace(pos, from.size(), to);
  return t;
}

inline int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  REQUIRE(pos != std::string::npos);
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

// Exactly one error, containing `what`; returns it.
inline tcestd::config::ConfigError one_error(const std::string& text, const std::string& what) {
  const auto res = load_config_text(text, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 1);
  const auto& e = res.errors.front();
  INFO(e.to_string());
  REQUIRE(e.to_string().find(what) != std::string::npos);
  REQUIRE(e.file == kExample);
  return e;
}

// A fresh folder under the system's temporary folder, removed with its contents.
class TempDir {
 public:
  TempDir() {
    std::string name = (std::filesystem::temp_directory_path() / "tcestd-config-XXXXXX").string();
    REQUIRE(::mkdtemp(name.data()) != nullptr);
    path_ = name;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string path() const { return path_.string(); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // A sparse file of `bytes` bytes: the size check must refuse it without reading it.
  std::string sparse(const std::string& name, std::uintmax_t bytes) const {
    const std::string p = write(name, "");
    std::filesystem::resize_file(p, bytes);
    return p;
  }

 private:
  std::filesystem::path path_;
};

// The example's DBC by its absolute path, for configurations written elsewhere.
const std::string kExampleDbc = TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc";

}  // namespace
