// The DBC reader on real files: the Ford and Toyota DBCs of opendbc, and every file of the
// corpus and of the real data with the count of warnings tests/dbc/corpus_warnings.txt holds.
#include <catch2/catch.hpp>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "dbc_test_helpers.hpp"
#include "tcestd/can/dbc.hpp"

using namespace dbc_test;

TEST_CASE("the Ford DBC from opendbc loads completely", "[dbc][real]") {
  const std::string text = real_dbc("ford_lincoln_base_pt.dbc");
  const DbcParseResult r = parse_dbc(text);
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  // The file defines 331 BO_ lines and 2150 SG_ lines (grep -c '^BO_ ', grep -c '^ SG_ ');
  // shared/data/real/README.md says 368 and 7,770, which matches no count of definitions in it.
  CHECK(r.db.messages.size() == 331);
  CHECK(r.db.signal_count() == 2150);

  const DbcMessage* wheels = r.db.find_message(535, false);
  REQUIRE(wheels != nullptr);
  CHECK(wheels->name == "WheelSpeed");
  CHECK(wheels->length == 8);
  CHECK(wheels->transmitter == "ABS_ESC");
  CHECK(wheels->cycle_time_ms == 10);  // BA_ "GenMsgCycleTime" BO_ 535 10;
  const DbcSignal* fl = wheels->find_signal("WhlFl_W_Meas");
  REQUIRE(fl != nullptr);
  CHECK(fl->layout.start_bit == 6);
  CHECK(fl->layout.length == 15);
  CHECK(fl->layout.order == ByteOrder::kMotorola);
  CHECK_FALSE(fl->layout.is_signed);
  CHECK(fl->layout.factor == 0.01);
  CHECK(fl->layout.offset == 0.0);
  CHECK(fl->maximum == 327.65);
  CHECK(fl->unit == "rad/s");
  CHECK(fl->receivers.size() == 9);

  const DbcMessage* brake = r.db.find_message("BrakeSysFeatures");
  REQUIRE(brake != nullptr);
  CHECK(brake->id == 1045);
  CHECK(brake->cycle_time_ms == 20);  // BA_ "GenMsgCycleTime" BO_ 1045 20;
  const DbcSignal* fluid = brake->find_signal("BrkFluidLvl_D_Stat");
  REQUIRE(fluid != nullptr);
  CHECK(fluid->value_descriptions.size() == 4);
  CHECK(fluid->value_descriptions.at(1) == "Low");

  // BO_ 2612224016 = 0x9BB36010: an extended id.
  const DbcMessage* ext = r.db.find_message("PARSEDPushPCMtoGWM_ECG");
  REQUIRE(ext != nullptr);
  CHECK(ext->extended);
  CHECK(ext->id == 0x1BB36010u);

  const DbcMessage* edge = r.db.find_message(133, false);
  REQUIRE(edge != nullptr);
  CHECK(edge->comment == "Seen on Ford Edge MK2");

  std::size_t with_cycle_time = 0;
  for (const DbcMessage& m : r.db.messages) with_cycle_time += m.cycle_time_ms > 0 ? 1 : 0;
  CHECK(with_cycle_time > 100);

  SECTION("and survives format_dbc unchanged") {
    const DbcParseResult again = parse_dbc(format_dbc(r.db));
    INFO(describe(again.errors));
    REQUIRE(again.ok());
    check_same(again.db, r.db);
  }
}

TEST_CASE("the Toyota DBCs from opendbc load without errors", "[dbc][real]") {
  struct Expected {
    const char* file;
    std::size_t messages;
    std::size_t signals;
  };
  for (const Expected& e :
       {Expected{"_toyota_2017.dbc", 50, 310}, Expected{"_toyota_adas_standard.dbc", 5, 36},
        Expected{"toyota_new_mc_pt.dbc", 3, 7}, Expected{"toyota_2017_ref_pt.dbc", 143, 1315}}) {
    INFO(e.file);
    const DbcParseResult r = parse_dbc(real_dbc(e.file));
    INFO(describe(r.errors));
    CHECK(r.ok());
    CHECK(r.db.messages.size() == e.messages);
    CHECK(r.db.signal_count() == e.signals);
    const DbcParseResult again = parse_dbc(format_dbc(r.db));
    CHECK(again.ok());
    check_same(again.db, r.db);
  }

  const DbcParseResult toyota = parse_dbc(real_dbc("_toyota_2017.dbc"));
  const DbcMessage* wheels = toyota.db.find_message("WHEEL_SPEEDS");
  REQUIRE(wheels != nullptr);
  CHECK(wheels->id == 170);
  const DbcSignal* fr = wheels->find_signal("WHEEL_SPEED_FR");
  REQUIRE(fr != nullptr);
  CHECK(fr->layout.start_bit == 6);
  CHECK(fr->layout.length == 15);
  CHECK(fr->layout.order == ByteOrder::kMotorola);
  CHECK(fr->layout.factor == 0.01);
  CHECK(fr->layout.offset == -67.67);
  CHECK(fr->unit == "km/h");

  // Ids above 0x7FF without the extended flag (0x4014xxxx, Toyota's gateway frames) are kept as
  // written, as opendbc and cantools do.
  const DbcParseResult ref = parse_dbc(real_dbc("toyota_2017_ref_pt.dbc"));
  const DbcMessage* gateway = ref.db.find_message("BDB1F01_14");
  REQUIRE(gateway != nullptr);
  CHECK(gateway->id == 1075054137u);
  CHECK_FALSE(gateway->extended);
  const DbcMessage* engine = ref.db.find_message(705, false);
  REQUIRE(engine != nullptr);
  const DbcSignal* torque = engine->find_signal("ETQREAL");
  REQUIRE(torque != nullptr);
  CHECK(torque->layout.is_signed);
  CHECK(torque->layout.factor == 0.03125);
  CHECK(torque->unit == "Nm");
}

TEST_CASE("every DBC of the corpus and of the real data loads with its counted warnings",
          "[dbc][real]") {
  // tests/dbc/corpus_warnings.txt: the committed count per file; a file of the corpus missing
  // from it fails too.
  std::ifstream table(std::string(TCESTD_SOURCE_DIR) + "/tests/dbc/corpus_warnings.txt");
  REQUIRE(table.good());
  std::map<std::string, std::size_t> expected;
  std::string line;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string file;
    std::size_t count = 0;
    REQUIRE(ss >> file >> count);
    expected[file] = count;
  }
  std::size_t corpus_files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(TCESTD_SHARED_DIR) + "/data/dbc-corpus")) {
    if (entry.path().extension() != ".dbc") continue;
    ++corpus_files;
    CHECK(expected.count("dbc-corpus/" + entry.path().filename().string()) == 1);
  }
  CHECK(corpus_files == 42);
  for (const auto& [file, count] : expected) {
    const DbcParseResult r = parse_dbc(read_text(std::string(TCESTD_SHARED_DIR) + "/data/" + file));
    INFO(file << ":\n" << describe(r.errors));
    CHECK(r.errors.size() == count);
    CHECK(!r.db.messages.empty());
    // What was kept never reads past its frame.
    for (const DbcMessage& m : r.db.messages)
      for (const DbcSignal& s : m.signals)
        CHECK(tcestd::can::layout_error(s.layout, m.length) == nullptr);
  }
}
