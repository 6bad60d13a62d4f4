// The files: YAML syntax and nesting, what a configuration or DBC path may be and how large,
// keys given twice.
#include "config_test_support.hpp"

TEST_CASE("YAML syntax errors carry their position", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kg: [2949");
  const auto res = load_config_text(t, kExample);
  REQUIRE_FALSE(res.ok());
  REQUIRE(res.errors.front().line > 0);
  REQUIRE(res.errors.front().to_string().find("expected valid YAML") != std::string::npos);
}

TEST_CASE("nesting too deep for the parser is one error at its position", "[config]") {
  const std::string t =
      example_text() + "deep: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  const auto e = one_error(t, "expected valid YAML: nested too deeply");
  CHECK(e.line == line_of(t, "deep: "));
  // Nesting within the parser's limit reaches the loader, which names the key.
  one_error(example_text() + "deep: " + std::string(300, '[') + std::string(300, ']') + "\n",
            "unknown key 'deep' in 'configuration'");
}

TEST_CASE("a missing DBC file and DBC errors are reported", "[config]") {
  one_error(mutate("dbc: example_4wd.dbc", "dbc: nowhere.dbc"), "cannot read DBC file");
}

TEST_CASE("a configuration is read only from a regular file of at most 1 MiB", "[config]") {
  const TempDir tmp;
  const auto only_error = [](const std::string& path) {
    const auto res = load_config(path);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.errors.size() == 1);
    return res.errors.front().to_string();
  };
  CHECK(only_error(tmp.path()) == tmp.path() + ": is a directory, expected a regular file");
  CHECK(only_error("/dev/zero") == "/dev/zero: is a character device, expected a regular file");
  const std::string fifo = tmp.path() + "/fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(only_error(fifo) == fifo + ": is a fifo, expected a regular file");
  const std::string big = tmp.sparse("big.yaml", (1u << 20) + 1);
  CHECK(only_error(big) ==
        big + ": is 1048577 bytes, above the 1 MiB limit for a configuration file");
  // 1 MiB exactly is within the limit.
  std::string text = replace_in(example_text(), "dbc: example_4wd.dbc", "dbc: " + kExampleDbc);
  text += "#" + std::string((1u << 20) - text.size() - 2, '-') + "\n";
  REQUIRE(text.size() == 1u << 20);
  const auto fits = load_config(tmp.write("fits.yaml", text));
  for (const auto& e : fits.errors) UNSCOPED_INFO(e.to_string());
  CHECK(fits.ok());
  // Text already in memory obeys the same limit.
  const auto res = load_config_text(text + "#\n", kExample);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors.front().message ==
        "is 1048578 bytes, above the 1 MiB limit for a configuration file");
}

TEST_CASE("the size limit holds while reading, not only by the file's stated size", "[config]") {
  using tcestd::config::FileText;
  using tcestd::config::read_regular_file;
  // Files of /proc state a size of 0 and yet have contents: what is read counts.
  const FileText whole = read_regular_file("/proc/self/status", tcestd::config::kMaxConfigBytes);
  REQUIRE(whole.ok());
  REQUIRE(whole.text.size() > 64);
  const FileText cut = read_regular_file("/proc/self/status", 64);
  CHECK(cut.outcome == FileText::Outcome::kTooLarge);
  CHECK(cut.why == "grows beyond the 64 bytes limit while being read");
  CHECK(cut.text.empty());
  const FileText missing = read_regular_file("/nonexistent/x.yaml", 64);
  CHECK(missing.outcome == FileText::Outcome::kCannotOpen);
  CHECK(missing.why == "No such file or directory");
}

TEST_CASE("a DBC path that is not a regular file of at most 32 MiB is one error", "[config]") {
  const TempDir tmp;
  const std::string dbc_line = "dbc: example_4wd.dbc";
  const auto check = [&](const std::string& path, const std::string& what) {
    const std::string t = mutate(dbc_line, "dbc: " + path);
    // One error at the configuration line that names the file, and no "message not found"
    // for each input that names a message of it.
    const auto e = one_error(t, "DBC file '" + path + "' " + what);
    CHECK(e.line == line_of(t, "dbc: " + path));
    CHECK(e.column == 6);
  };
  check("/dev/zero", "is a character device, expected a regular file");
  check(tmp.path(), "is a directory, expected a regular file");
  const std::string fifo = tmp.path() + "/fifo.dbc";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  check(fifo, "is a fifo, expected a regular file");
  check(tmp.sparse("big.dbc", (std::uintmax_t{32} << 20) + 1),
        "is 33554433 bytes, above the 32 MiB limit");
  // The limit is forty times the largest real DBC file known (0.8 MB): a DBC of 32 MiB exactly
  // is read. A copy of the example padded with a comment reaches it.
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  std::string dbc = s.str();
  dbc += "\nCM_ \"" + std::string((std::size_t{32} << 20) - dbc.size() - 9, 'x') + "\";\n";
  REQUIRE(dbc.size() == std::size_t{32} << 20);
  const std::string full = tmp.write("full.dbc", dbc);
  const auto res = load_config_text(mutate(dbc_line, "dbc: " + full), kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  CHECK(res.ok());
}

TEST_CASE("a key given twice in one mapping is refused with both positions", "[config]") {
  // yaml-cpp keeps both and a lookup finds the first: the -5 would be silently lost.
  std::string t = mutate("  mass_kg: 2949", "  mass_kg: 2949\n  mass_kg: -5");
  const int first = line_of(t, "  mass_kg: 2949");
  auto e = one_error(t, "duplicate key 'mass_kg' in 'vehicle' (first at line " +
                            std::to_string(first) + ", column 3)");
  CHECK(e.line == first + 1);
  CHECK(e.column == 3);
  CHECK(e.to_string() == kExample + ":" + std::to_string(first + 1) +
                             ":3: duplicate key 'mass_kg' in 'vehicle' (first at line " +
                             std::to_string(first) + ", column 3)");
  // At the top, in a flow mapping, and deeper.
  t = example_text() + "tick:\n  period_ms: 20\n";
  e = one_error(t, "duplicate key 'tick' in 'configuration' (first at line " +
                       std::to_string(line_of(t, "tick:")) + ", column 1)");
  CHECK(e.line == line_of(t, "  period_ms: 20") - 1);
  one_error(mutate("{message: WHEEL_SPEEDS, signal: WHL_SPD_FL}",
                   "{message: WHEEL_SPEEDS, signal: WHL_SPD_FL, signal: WHL_SPD_FR}"),
            "duplicate key 'signal' in 'inputs.wheel_speed_fl' (first at line");
  one_error(mutate("    max_gap_s: 0.1", "    max_gap_s: 0.1\n    max_gap_s: 0.2"),
            "duplicate key 'max_gap_s' in 'estimators.ekf_ui'");
}

TEST_CASE("ten thousand duplicate keys are counted, the first twenty listed", "[config]") {
  std::string t = example_text() + "live:\n";
  const int first = static_cast<int>(std::count(t.begin(), t.end(), '\n')) + 1;
  for (int i = 0; i <= 10'000; ++i) t += "  lock_memory: true\n";
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 21);
  for (int i = 0; i < 20; ++i) {
    INFO(res.errors[i].to_string());
    CHECK(res.errors[i].line == first + 1 + i);
    CHECK(res.errors[i].message == "duplicate key 'lock_memory' in 'live' (first at line " +
                                       std::to_string(first) + ", column 3)");
  }
  CHECK(res.errors[20].line == first + 21);
  CHECK(res.errors[20].message ==
        "and 9980 more duplicate keys from here on (the first 20 are listed)");
}

TEST_CASE("duplicates are found once through aliases, and aliases do not multiply the walk",
          "[config]") {
  // Nine levels of ten aliases each: 10^9 paths to a naive walk of the tree, ten nodes a level
  // to a walk that visits each node once.
  std::string t = example_text() + "laughs:\n  - &l0 {k: 1, k: 2}\n";
  for (int level = 1; level <= 9; ++level) {
    t += "  - &l" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) t += (i ? ", *l" : "*l") + std::to_string(level - 1);
    t += "]\n";
  }
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 2);
  CHECK(res.errors[0].message == "duplicate key 'k' in 'laughs[0]' (first at line " +
                                     std::to_string(line_of(t, "{k: 1")) + ", column 10)");
  CHECK(res.errors[1].message.find("unknown key 'laughs'") == 0);
}
