#include "tcestd/config/protected_layout.hpp"

#include <stdexcept>

namespace tcestd::config {
namespace {

// Each message keeps every quantity of tcestd's own frame in 52 bits (docs/outputs.md gives
// the steps and ranges; each carries its quantity's needs of "Outputs on the integrator's
// DBC"), except the tick counters, whose place the frame counter takes.
constexpr const char* kText = R"(VERSION "tcestd protected output frames"

BU_: TCESTD

BO_ 0 TCESTD_TORQUE: 8 TCESTD
 SG_ TcTorqueFront : 0|14@1- (0.5,0) [-4095.5|4095.5] "Nm" Vector__XXX
 SG_ TcTorqueFrontSd : 14|10@1+ (1,0) [0|1022] "Nm" Vector__XXX
 SG_ TcTorqueRear : 24|14@1- (0.5,0) [-4095.5|4095.5] "Nm" Vector__XXX
 SG_ TcTorqueTransOut : 38|14@1- (0.5,0) [-4095.5|4095.5] "Nm" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 1 TCESTD_SPEED: 8 TCESTD
 SG_ TcVehicleSpeed : 0|14@1+ (0.01,0) [0|163.82] "m/s" Vector__XXX
 SG_ TcRadiusFront : 14|13@1+ (5E-005,0.2) [0.2|0.6095] "m" Vector__XXX
 SG_ TcRadiusRear : 27|13@1+ (5E-005,0.2) [0.2|0.6095] "m" Vector__XXX
 SG_ TcSlipSpeed : 40|12@1- (1,0) [-2047|2047] "rpm" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 2 TCESTD_CLUTCH: 8 TCESTD
 SG_ TcTouchpoint : 0|14@1+ (0.001,0) [0|16.382] "mm" Vector__XXX
 SG_ TcTouchpointOffset : 14|13@1- (0.002,0) [-8.19|8.19] "mm" Vector__XXX
 SG_ TcFrictionCoeff : 27|11@1+ (0.0005,0) [0|1.023] "" Vector__XXX
 SG_ TcClutchState : 38|2@1+ (1,0) [0|3] "" Vector__XXX
 SG_ TcTouchpointFlags : 40|7@1+ (1,0) [0|127] "" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 3 TCESTD_HEALTH: 8 TCESTD
 SG_ TcValidBits : 0|12@1+ (1,0) [0|4095] "" Vector__XXX
 SG_ TcStatusBits : 12|16@1+ (1,0) [0|65535] "" Vector__XXX
 SG_ TcStaleInputs : 28|16@1+ (1,0) [0|65535] "" Vector__XXX
 SG_ TcBadInputFrames : 44|8@1+ (1,0) [0|255] "" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 4 TCESTD_BUS: 8 TCESTD
 SG_ TcBusState : 0|3@1+ (1,0) [0|7] "" Vector__XXX
 SG_ TcLearnedState : 3|3@1+ (1,0) [0|7] "" Vector__XXX
 SG_ TcBusEvents : 6|6@1+ (1,0) [0|63] "" Vector__XXX
 SG_ TcRxDrops : 12|8@1+ (1,0) [0|255] "" Vector__XXX
 SG_ TcTxDrops : 20|8@1+ (1,0) [0|255] "" Vector__XXX
 SG_ TcLatencyMax : 28|8@1+ (20,0) [0|5100] "us" Vector__XXX
 SG_ TcOverruns : 36|8@1+ (1,0) [0|255] "" Vector__XXX
 SG_ TcLatencyP99 : 44|8@1+ (20,0) [0|5100] "us" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 5 TCESTD_FRICTION: 8 TCESTD
 SG_ TcMuTable : 0|11@1+ (0.0005,0) [0|1.023] "" Vector__XXX
 SG_ TcMuTableSd : 11|13@1+ (0.0001,0) [0|0.819] "" Vector__XXX
 SG_ TcTorqueTable : 24|14@1- (0.5,0) [-4095.5|4095.5] "Nm" Vector__XXX
 SG_ TcTorqueFused : 38|14@1- (0.5,0) [-4095.5|4095.5] "Nm" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 6 TCESTD_COMMAND: 8 TCESTD
 SG_ TcCmdVoltage : 0|13@1- (0.01,0) [-40.95|40.95] "V" Vector__XXX
 SG_ TcCmdFlags : 13|6@1+ (1,0) [0|63] "" Vector__XXX
 SG_ TcCmdRequest : 19|14@1+ (0.001,0) [0|16.382] "mm" Vector__XXX
 SG_ TcCmdTouchpoint : 33|14@1+ (0.001,0) [0|16.382] "mm" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX

BO_ 7 TCESTD_INTEGRITY: 8 TCESTD
 SG_ TcIntegrityFaults : 0|24@1+ (1,0) [0|16777215] "" Vector__XXX
 SG_ TcIntegrityFailures : 24|10@1+ (1,0) [0|1023] "" Vector__XXX
 SG_ TcCounterRepeats : 34|6@1+ (1,0) [0|63] "" Vector__XXX
 SG_ TcCounterJumps : 40|6@1+ (1,0) [0|63] "" Vector__XXX
 SG_ TcLostFrames : 46|6@1+ (1,0) [0|63] "" Vector__XXX
 SG_ TcFrameCounter : 52|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ TcFrameCrc : 56|8@1+ (1,0) [0|255] "" Vector__XXX
)";

}  // namespace

const can::DbcDatabase& protected_layout() {
  static const can::DbcDatabase db = [] {
    can::DbcParseResult r = can::parse_dbc(kText);
    if (!r.ok() || r.db.messages.size() != 8)
      throw std::logic_error("the protected output layout does not parse");
    return std::move(r.db);
  }();
  return db;
}

}  // namespace tcestd::config
