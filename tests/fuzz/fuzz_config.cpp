// libFuzzer: the configuration loader, on text in memory and on the same text read from a
// file. Both run in a temporary folder that holds a copy of the example's DBC, so that the
// example and its mutations resolve `dbc: example_4wd.dbc` there and a relative DBC name
// reaches nothing of the source tree. Every outcome is a list of errors or a configuration;
// nothing may escape as an exception or crash, and reading from a file must change nothing.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tcestd/config/config.hpp"

namespace {

std::filesystem::path g_dir;

void remove_dir() {
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
}

bool same(const tcestd::config::ConfigError& a, const tcestd::config::ConfigError& b) {
  return a.file == b.file && a.line == b.line && a.column == b.column && a.message == b.message;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string name = (std::filesystem::temp_directory_path() / "fuzz_config-XXXXXX").string();
  if (::mkdtemp(name.data()) == nullptr) std::abort();
  g_dir = name;
  std::atexit(remove_dir);
  std::filesystem::copy_file(TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc",
                             g_dir / "example_4wd.dbc");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = (g_dir / "fuzz.yaml").string();
  const tcestd::config::LoadResult r = tcestd::config::load_config_text(text, path);
  for (const auto& e : r.errors)
    if (e.message.empty()) std::abort();
  // What a configuration that loads guarantees the loop (tick.period_ms in [0.5, 1000]).
  if (r.ok() && (r.config.interfaces.empty() || r.config.tick.period_ns < 500'000 ||
                 r.config.tick.period_ns > 1'000'000'000))
    std::abort();

  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  const tcestd::config::LoadResult f = tcestd::config::load_config(path);
  if (f.errors.size() != r.errors.size()) std::abort();
  for (std::size_t i = 0; i < r.errors.size(); ++i)
    if (!same(f.errors[i], r.errors[i])) std::abort();
  return 0;
}
