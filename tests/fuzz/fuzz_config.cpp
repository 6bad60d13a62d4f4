// libFuzzer: the configuration loader (YAML and the DBC files it names, relative to the
// example folder so that the example's DBC resolves). Every outcome is a list of errors or
// a configuration; nothing may escape as an exception or crash.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "tcestd/config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const tcestd::config::LoadResult r =
      tcestd::config::load_config_text(text, TCESTD_SOURCE_DIR "/config/examples/fuzz.yaml");
  for (const auto& e : r.errors)
    if (e.message.empty()) std::abort();
  if (r.ok() && (r.config.interfaces.empty() || r.config.tick.period_ns <= 0)) std::abort();
  return 0;
}
