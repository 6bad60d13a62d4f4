# The example configuration turned into a bench configuration in control mode
# (docs/touchpoint.md "Control mode"): the backstepping scheme with `control: true`, and the
# clutch position request by hand layout on 0x0C8 (10 Hz, 1 um). Used by tests/daemon/control_mode.sh
# and the vm scenario tests/vm/scenarios/control.sh: `sed -f control-mode.sed example_4wd.yaml`.
s/^    scheme: adaptive /    scheme: backstepping /
s/^      control: false /      control: true /
s/^\(  brake_switch:\)$/  clutch_position_request: {id: 0x0C8, start_bit: 0, length: 16, byte_order: intel, signed: false, factor: 0.001, offset: 0, unit: mm, period_ms: 100, timeout_ms: 300}\n\1/
