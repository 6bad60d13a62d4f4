# The example vehicle with its outputs placed on an integrator's communication matrix
# (gateway.dbc): identifiers, layouts, byte orders, lengths and periods unlike tcestd's own
# frames, a CRC-8 SAE J1850 (E2E profile 1 style) and a CRC-8H2F with data-ID list (E2E
# profile 2) with their counters.
schema_version: 1
base: ../../../config/examples/example_4wd.yaml
dbc: [../../../config/examples/example_4wd.dbc, gateway.dbc]
outputs:
  dbc: gateway.dbc
  bitrate: 500000
  bus_load_limit_percent: 10
  messages:
    - message: GW_TC_TORQUE                     # every 20 ms (GenMsgCycleTime)
      signals:
        GwClutchTorque: TcTorqueFront
        GwClutchTorqueSd: TcTorqueFrontSd
        GwClutchTorqueValid: TcTorqueFront.valid
        GwRearTorque: TcTorqueRear
      counter: {signal: GwTorqueCounter, wrap: 14}
      checksum: {algorithm: crc8_sae_j1850, signal: GwTorqueCrc, data_id: 0x1A1}
    - message: GW_TC_CLUTCH                     # every 100 ms (GenMsgCycleTime)
      signals:
        GwTouchpoint: TcTouchpoint
        GwTouchpointValid: TcTouchpoint.valid
        GwClutchState: TcClutchState
        GwFrictionCoeff: TcFrictionCoeff
        GwMuTable: TcMuTable
        GwTableTorque: TcTorqueTable
      counter: {signal: GwClutchCounter}
      checksum: {algorithm: crc8_h2f, signal: GwClutchCrc,
                 data_id_list: [0x10, 0x13, 0x16, 0x19, 0x1C, 0x1F, 0x22, 0x25,
                                0x28, 0x2B, 0x2E, 0x31, 0x34, 0x37, 0x3A, 0x3D]}
    - message: GW_TC_SPEED
      period_ms: 40                             # given: over the DBC's 50 ms
      signals: {GwVehicleSpeed: TcVehicleSpeed, GwSlipSpeed: TcSlipSpeed,
                GwRadiusFront: TcRadiusFront}
    - message: GW_TC_HEALTH                     # on change, at most every 50 ms, at least every 500 ms
      on_change: true
      min_interval_ms: 50
      period_ms: 500
      signals: {GwValidBits: TcValidBits, GwStatusBits: TcStatusBits,
                GwStaleInputs: TcStaleInputs, GwBadFrames: TcBadInputFrames}
