// Layers: a file over its `base` (docs/configuration.md, "Layers").
#include "config_test_support.hpp"

TEST_CASE("a calibration over its base takes its values and keeps the rest") {
  const TempDir tmp;
  const std::string cal = tmp.write(
      "cal.yaml", "schema_version: 1\nbase: " + kExample +
                      "\nprovenance:\n  tcestd_version: 0.1\n  logs:\n    - {path: cal.log, "
                      "sha256: ab12}\ntires:\n  longitudinal_stiffness_front_n: 1.9e5\n"
                      "estimators:\n  clutch_state:\n    slip_threshold_rpm: 7.5\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& c = res.config;
  CHECK(c.pipeline.ctm.vehicle.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.ekf.model.vehicle.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.clutch.slip_threshold_rpm == 7.5);
  // The rest from the base: its other clutch-state key, its rear stiffness, its DBC.
  const auto base = load_config(kExample);
  REQUIRE(base.ok());
  CHECK(c.pipeline.clutch.hysteresis_rpm == base.config.pipeline.clutch.hysteresis_rpm);
  CHECK(c.pipeline.ekf.model.vehicle.stiffness_rear_n ==
        base.config.pipeline.ekf.model.vehicle.stiffness_rear_n);
  CHECK(c.pipeline.ctm.vehicle.stiffness_front_n !=
        base.config.pipeline.ctm.vehicle.stiffness_front_n);
  // The base names no pair of the speed's own (4.10)-(4.11): the speed follows the torque pair.
  CHECK(c.pipeline.speed.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.speed.stiffness_rear_n == base.config.pipeline.speed.stiffness_rear_n);
  CHECK(c.role(Role::kCamPosition).configured);
  REQUIRE(c.layers.size() == 2);
  CHECK(c.layers[0].path == cal);
  CHECK(c.layers[1].path == kExample);
  CHECK(c.layers[1].provenance.empty());
  const std::vector<std::string> want{"tcestd_version: 0.1", "logs[0].path: cal.log",
                                      "logs[0].sha256: ab12"};
  CHECK(c.layers[0].provenance == want);
  CHECK(base.config.layers.size() == 1);
}

TEST_CASE("an error in a layer names that layer's file and its own line") {
  const TempDir tmp;
  // The base is the example with a bad value; the overlay has its own bad value further down.
  const std::string bad_base =
      replace_in(example_text(), "  rolling_a: 0.0136 ", "  rolling_a: -1 ");
  const std::string base = tmp.write("design.yaml", bad_base);
  std::filesystem::copy_file(TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc",
                             tmp.path() + "/example_4wd.dbc");
  const std::string cal =
      tmp.write("cal.yaml", "base: design.yaml\ntires:\n  longitudinal_stiffness_rear_n: -5\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 2);
  const auto in = [&](const std::string& file) {
    return std::find_if(res.errors.begin(), res.errors.end(),
                        [&](const auto& e) { return e.file == file; });
  };
  REQUIRE(in(base) != res.errors.end());
  CHECK(in(base)->line == line_of(bad_base, "  rolling_a: -1"));
  CHECK(in(base)->message.find("rolling_a") != std::string::npos);
  REQUIRE(in(cal) != res.errors.end());
  CHECK(in(cal)->line == 3);
  CHECK(in(cal)->message.find("longitudinal_stiffness_rear_n") != std::string::npos);
}

TEST_CASE("an unknown or duplicate key in a layer is reported in that layer") {
  const TempDir tmp;
  const std::string cal = tmp.write(
      "cal.yaml", "base: " + kExample + "\ntires:\n  longitudinal_stifness_front_n: 2e5\n");
  const auto res = load_config(cal);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == cal);
  CHECK(res.errors[0].line == 3);
  CHECK(res.errors[0].message.find("unknown key 'longitudinal_stifness_front_n'") !=
        std::string::npos);
  const std::string dup =
      tmp.write("dup.yaml", "base: " + kExample + "\ntires:\n  rolling_x: 1\n  rolling_x: 2\n");
  const auto r2 = load_config(dup);
  REQUIRE(!r2.ok());
  CHECK(r2.errors[0].file == dup);
  CHECK(r2.errors[0].line == 4);
  CHECK(r2.errors[0].message.find("first at line 3") != std::string::npos);
}

TEST_CASE("a chain of bases that returns to itself, a missing base and a bad base are refused") {
  const TempDir tmp;
  const std::string a = tmp.write("a.yaml", "base: b.yaml\n");
  tmp.write("b.yaml", "# the second file\nbase: a.yaml\n");
  auto res = load_config(a);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == tmp.path() + "/b.yaml");
  CHECK(res.errors[0].line == 2);
  CHECK(res.errors[0].message.find("already in this chain of bases") != std::string::npos);

  const std::string self = tmp.write("self.yaml", "base: self.yaml\n");
  CHECK(!load_config(self).ok());

  const std::string missing = tmp.write("m.yaml", "inputs: {}\nbase: nowhere.yaml\n");
  res = load_config(missing);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].line == 2);
  CHECK(res.errors[0].message.find("cannot read base configuration") != std::string::npos);
  CHECK(res.errors[0].message.find("nowhere.yaml") != std::string::npos);

  const std::string list = tmp.write("l.yaml", "base: [x.yaml]\n");
  res = load_config(list);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message == "expected a configuration file name for 'base'");

  const std::string dir = tmp.write("d.yaml", "base: " + tmp.path() + "\n");
  res = load_config(dir);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message.find("expected a regular file") != std::string::npos);

  // Nine files in a chain: one more than kMaxConfigLayers.
  for (int i = 0; i < 9; ++i)
    tmp.write("c" + std::to_string(i) + ".yaml", "base: c" + std::to_string(i + 1) + ".yaml\n");
  res = load_config(tmp.path() + "/c0.yaml");
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message.find("more than 8 files") != std::string::npos);
}

TEST_CASE("a schema_version newer than this tcestd reads is refused, never misread") {
  auto e = one_error("schema_version: 2\n" + example_text(), "written for a newer tcestd");
  CHECK(e.line == 1);
  e = one_error("schema_version: one\n" + example_text(), "expected a whole number from 1");
  CHECK(e.line == 1);
  const auto res = load_config_text("schema_version: 1\n" + example_text(), kExample);
  CHECK(res.ok());
  // In a base too, named with its file.
  const TempDir tmp;
  const std::string base = tmp.write("base.yaml", "schema_version: 7\nbase: " + kExample + "\n");
  const std::string top = tmp.write("top.yaml", "base: base.yaml\n");
  const auto r2 = load_config(top);
  REQUIRE(r2.errors.size() == 1);
  CHECK(r2.errors[0].file == base);
  CHECK(r2.errors[0].line == 1);
}

TEST_CASE("a base's DBC file is found beside the base, wherever the overlay lies") {
  const TempDir tmp;
  std::filesystem::create_directory(tmp.path() + "/vehicle");
  const std::string dbc = TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc";
  std::filesystem::copy_file(dbc, tmp.path() + "/vehicle/example_4wd.dbc");
  tmp.write("vehicle/design.yaml", example_text());
  const std::string cal = tmp.write("cal.yaml", "base: vehicle/design.yaml\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  REQUIRE(res.config.dbc_paths.size() == 1);
  CHECK(res.config.dbc_paths[0] == tmp.path() + "/vehicle/example_4wd.dbc");
  // An overlay that names a DBC names it beside itself.
  const std::string cal2 =
      tmp.write("cal2.yaml", "base: vehicle/design.yaml\ndbc: example_4wd.dbc\n");
  const auto r2 = load_config(cal2);
  REQUIRE(!r2.ok());
  CHECK(r2.errors[0].file == cal2);
  CHECK(r2.errors[0].message.find(tmp.path() + "/example_4wd.dbc") != std::string::npos);
}
