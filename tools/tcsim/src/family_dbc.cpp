// The DBC file of a drawn bus (family.hpp write_dbc).
#include "tcestd/tcsim/family.hpp"

#include <cstdio>
#include <string>

#include "family_draw.hpp"

namespace tcestd::sim {

using namespace family;

std::string write_dbc(std::uint64_t n, const BusLayout& bus) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "VERSION \"tcsim vehicle %llu\"\n\n",
                static_cast<unsigned long long>(n));
  out += line;
  out += "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\nBS_:\n\n";
  out += "BU_: ABS ECM TCM TCCM TPMS TCESTD TQSENS GNSS\n";
  const auto dbc_id = [](const BusMessage& m) {
    return static_cast<unsigned long long>(m.extended ? (m.id | 0x80000000u) : m.id);
  };
  for (const BusMessage& m : bus.messages) {
    std::snprintf(line, sizeof line, "\nBO_ %llu %s: 8 %s\n", dbc_id(m), m.name.c_str(),
                  m.sender.c_str());
    out += line;
    for (const BusSignal& s : m.signals) {
      std::snprintf(
          line, sizeof line, " SG_ %s : %d|%d@%c%c (%.10g,%.10g) [%.10g|%.10g] \"%s\" TCESTD\n",
          s.name.c_str(), s.start_bit, s.bits, m.motorola ? '0' : '1', s.is_signed ? '-' : '+',
          s.factor, s.offset, s.minimum(), s.maximum(), s.unit.c_str());
      out += line;
    }
  }
  std::snprintf(line, sizeof line,
                "\nCM_ \"tcsim vehicle %llu: drawn by tcsim --vehicle %llu (docs/tcsim.md, The "
                "vehicle family).\";\n",
                static_cast<unsigned long long>(n), static_cast<unsigned long long>(n));
  out += line;
  for (const BusMessage& m : bus.messages) {
    if (m.name == "TC_TORQUE_SENSOR" || m.name == "GNSS_REF") {
      std::snprintf(line, sizeof line,
                    "CM_ BO_ %llu \"Reference instrument of a calibration car. Not an estimator "
                    "input.\";\n",
                    dbc_id(m));
      out += line;
    }
  }
  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const BusMessage& m : bus.messages) {
    std::snprintf(line, sizeof line, "BA_ \"GenMsgCycleTime\" BO_ %llu %d;\n", dbc_id(m),
                  m.period_ms);
    out += line;
  }
  for (const BusMessage& m : bus.messages)
    if (m.name == "ENGINE") {
      std::snprintf(line, sizeof line, "VAL_ %llu GEAR 0 \"neutral\" 15 \"invalid\" ;\n",
                    dbc_id(m));
      out += line;
    }
  return out;
}

}  // namespace tcestd::sim
