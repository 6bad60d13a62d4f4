// What the tcsim tests share: the example configuration and a scenario from YAML text.
#pragma once

#include <catch2/catch.hpp>

#include <string>

#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/scenario.hpp"

namespace tcsim_test {

inline const tcestd::config::Config& config() {
  static const auto cfg =
      tcestd::config::load_config(TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml");
  REQUIRE(cfg.ok());
  return cfg.config;
}

inline tcestd::sim::Scenario inline_scenario(const std::string& yaml) {
  const auto s = tcestd::sim::load_scenario_text(yaml, "test.yaml");
  for (const auto& e : s.errors) INFO(e.to_string());
  REQUIRE(s.ok());
  return s.scenario;
}

}  // namespace tcsim_test
