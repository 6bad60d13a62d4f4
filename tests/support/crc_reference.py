"""CRCs written from their definitions, bit by bit, for tests that check tcestd's (Boost.CRC's)
against an independent computation (tests/daemon/integrity_replay.py, tests/vm/check.py,
tests/daemon/output_mapping.py)."""


def _crc8(data, poly):
    """An 8-bit CRC with init 0xFF and xor-out 0xFF, most significant bit first."""
    reg = 0xFF
    for b in data:
        reg ^= b
        for _ in range(8):
            reg = ((reg << 1) ^ poly) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


def crc8_sae_j1850(data):
    """CRC-8 SAE J1850: poly 0x1D, init 0xFF, xor-out 0xFF, most significant bit first."""
    return _crc8(data, 0x1D)


def crc8_h2f(data):
    """CRC-8H2F (AUTOSAR E2E profile 2): poly 0x2F, init 0xFF, xor-out 0xFF, MSB first."""
    return _crc8(data, 0x2F)
