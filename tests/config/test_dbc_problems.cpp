// Tolerant DBC reading with a strict core (docs/dbc.md).
#include "config_test_support.hpp"

namespace {

std::string example_dbc_text() {
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The example with a second DBC file beside its own.
std::string with_second_dbc(const std::string& path) {
  return mutate("dbc: example_4wd.dbc", "dbc: [example_4wd.dbc, " + path + "]");
}

struct DbcCase {
  const char* category;
  const char* text;  // messages the example configuration does not use
  std::size_t problems;
  const char* first;  // part of the first warning
};

// One small case per kind of departure real files show (the categories of docs/dbc.md).
const DbcCase kDbcCases[] = {
    {"a name that begins with a digit",
     "BO_ 1275 2017_5: 8 XXX\n SG_ 5_SEC_DISABLE_TIMER : 45|3@0+ (1,0) [0|7] \"\" XXX\n", 2,
     "'2017_5' begins with a digit"},
    {"a signal outside its frame",
     "BO_ 1300 MZ: 8 XXX\n SG_ NEW_SIGNAL_4 : 56|5@0+ (1,0) [0|255] \"\" XXX\n", 1,
     "'NEW_SIGNAL_4' is dropped"},
    {"CM_ and VAL_ about what the file lacks",
     "BO_ 1301 CH: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
     "CM_ SG_ 1492 LEAD_CAR \"x\";\nVAL_ 1301 B 1 \"x\" ;\n",
     2, "no message has id 1492"},
    {"a CM_ without its ';'",
     "BO_ 1302 CMV: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nCM_ SG_ 1302 A \"text\"\n", 1,
     "expected ';' at the end of the CM_ statement"},
    {"a VAL_ without its ';'",
     "BO_ 1303 VV: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nVAL_ 1303 A 0 \"off\" 1 \"on\"\n",
     1, "expected ';' at the end of the VAL_ statement"},
    {"a statement of an unknown keyword",
     "BO_ 1304 UK: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nFOO_ 1304 \"x\";\n", 1,
     "expected a DBC keyword"},
    {"a lowercase multiplexor",
     "BO_ 1305 MX: 8 XXX\n SG_ Mp m : 6|2@1+ (1,0) [0|3] \"\" XXX\n"
     " SG_ Code m2 : 0|6@1+ (1,0) [0|63] \"\" XXX\n",
     1, "a lowercase 'm' without a value is read as 'M'"},
};

}  // namespace

TEST_CASE("a DBC problem no input uses is a warning; strict mode keeps it an error",
          "[config][dbc]") {
  const TempDir tmp;
  for (const DbcCase& k : kDbcCases) {
    INFO(k.category);
    const std::string path = tmp.write("extra.dbc", k.text);
    const std::string t = with_second_dbc(path);
    const auto res = load_config_text(t, kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.ok());
    REQUIRE(res.warnings.size() == k.problems);
    CHECK(res.warnings[0].file == path);
    CHECK(res.warnings[0].line >= 1);
    CHECK(res.warnings[0].message.find(k.first) != std::string::npos);
    REQUIRE(res.config.dbc_warnings.size() == 2);
    CHECK(res.config.dbc_warnings[1].warnings.size() == k.problems);
    CHECK(tcestd::config::dbc_warning_summary(res.config) ==
          std::vector<std::string>{path + ": " + std::to_string(k.problems) + " DBC warning" +
                                   (k.problems == 1 ? "" : "s") + " (check-config lists them)"});
    // --strict-dbc and the configuration key: every problem is an error, as it always was.
    const auto strict = load_config_text(t, kExample, {true});
    CHECK_FALSE(strict.ok());
    CHECK(strict.errors.size() == k.problems);
    CHECK(strict.errors.at(0).message.find(k.first) != std::string::npos);
    CHECK(strict.warnings.empty());
    const auto keyed = load_config_text("strict_dbc: true\n" + t, kExample);
    CHECK(keyed.errors.size() == k.problems);
    CHECK(keyed.config.strict_dbc);
  }
  const auto clean = load_config_text(
      mutate("dbc: example_4wd.dbc", "strict_dbc: false\ndbc: example_4wd.dbc"), kExample);
  CHECK(clean.ok());
  CHECK(clean.warnings.empty());
  CHECK(tcestd::config::dbc_warning_summary(clean.config).empty());
  one_error(mutate("dbc: example_4wd.dbc", "strict_dbc: maybe\ndbc: example_4wd.dbc"),
            "strict_dbc");
}

TEST_CASE("a DBC problem in a message an input or the trigger uses is an error", "[config][dbc]") {
  const TempDir tmp;
  // A dropped signal beside the one the input reads: the message is read strictly.
  std::string dbc = replace_in(example_dbc_text(), " SG_ WHL_SPD_FL :",
                               " SG_ OUTSIDE : 60|8@1+ (1,0) [0|0] \"\" TCESTD\n SG_ WHL_SPD_FL :");
  // A digit name in a message nothing uses: a warning.
  dbc = replace_in(dbc, " SG_ GNSS_SPEED :",
                   " SG_ 9LIVES : 16|8@1+ (1,0) [0|0] \"\" X\n"
                   " SG_ GNSS_SPEED :");
  const std::string path = tmp.write("used.dbc", dbc);
  std::string t = mutate("dbc: example_4wd.dbc", "dbc: " + path);
  auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == path);
  CHECK(res.errors[0].line == line_of(dbc, " SG_ OUTSIDE"));
  CHECK(res.errors[0].message.find("'OUTSIDE' is dropped (in message 'WHEEL_SPEEDS', which the "
                                   "configuration uses)") != std::string::npos);
  REQUIRE(res.warnings.size() == 1);
  CHECK(res.warnings[0].line == line_of(dbc, " SG_ 9LIVES"));

  // The tick trigger uses the message too.
  t = replace_in(t, "  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: GNSS_REF}");
  res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 2);
  CHECK(res.errors[1].message.find("in message 'GNSS_REF', which the configuration uses") !=
        std::string::npos);
  CHECK(res.warnings.empty());
}

TEST_CASE("a calibration reference into a message with a DBC problem is refused", "[config][dbc]") {
  const TempDir tmp;
  const std::string dbc = replace_in(example_dbc_text(), " SG_ GNSS_SPEED :",
                                     " SG_ 9LIVES : 16|8@1+ (1,0) [0|0] \"\" X\n SG_ GNSS_SPEED :");
  const std::string path = tmp.write("ref.dbc", dbc);
  const auto res = load_config_text(mutate("dbc: example_4wd.dbc", "dbc: " + path), kExample);
  REQUIRE(res.ok());
  REQUIRE(res.warnings.size() == 1);
  std::string why;
  CHECK_FALSE(tcestd::config::find_dbc_signal(res.config, "GNSS_REF", "GNSS_SPEED", why));
  CHECK(why.find(path + ":" + std::to_string(line_of(dbc, " SG_ 9LIVES")) + ":6: ") == 0);
  CHECK(why.find("in message 'GNSS_REF', which the reference uses") != std::string::npos);
  CHECK(tcestd::config::find_dbc_signal(res.config, "TC_TORQUE_SENSOR", "FRONT_SHAFT_TORQUE", why));
}

TEST_CASE("every DBC of the corpus loads beside the example, with its counted warnings",
          "[config][dbc][real]") {
  // The counts are those of tests/dbc/corpus_warnings.txt; the inputs name the example's DBC,
  // so messages of the same name in a corpus file do not make them ambiguous.
  std::ifstream table(TCESTD_SOURCE_DIR "/tests/dbc/corpus_warnings.txt");
  REQUIRE(table.good());
  std::string t = example_text();
  for (auto pos = t.find("{message: "); pos != std::string::npos;
       pos = t.find("{message: ", pos + 1))
    t.replace(pos, 10, "{dbc: example_4wd.dbc, message: ");
  std::string line;
  std::size_t files = 0;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string file;
    std::size_t count = 0;
    REQUIRE(ss >> file >> count);
    const std::string path = TCESTD_SHARED_DIR "/data/" + file;
    INFO(path);
    const auto res = load_config_text(
        replace_in(t, "dbc: example_4wd.dbc", "dbc: [example_4wd.dbc, " + path + "]"), kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    CHECK(res.ok());
    CHECK(res.warnings.size() == count);
    ++files;
  }
  CHECK(files >= 42);
}
