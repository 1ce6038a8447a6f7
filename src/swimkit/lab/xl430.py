"""The XL430-W250 control table (Protocol 2.0) and its units, as swimkit's robot session uses them.

Addresses and units from the ROBOTIS e-manual (XL430-W250 / 2XL430-W250 control table); each
axis of a 2XL430 is its own id with this table.
"""

from __future__ import annotations

import math

PROTOCOL = 2.0
DEFAULT_BAUD = 57600                 # factory baud rate of the XL430
MODEL_NUMBERS = {1060: "XL430-W250", 1090: "2XL430-W250"}

# EEPROM (written only with torque off)
ADDR_OPERATING_MODE = 11             # 1 byte; 4 = extended position control
ADDR_PWM_LIMIT = 36                  # 2 bytes; 0..885 (885 = 100 %)
ADDR_VELOCITY_LIMIT = 44             # 4 bytes; 0.229 rpm
# RAM
ADDR_TORQUE_ENABLE = 64              # 1 byte
ADDR_HARDWARE_ERROR = 70             # 1 byte, bit field
ADDR_GOAL_POSITION = 116             # 4 bytes, signed, pulses
ADDR_PRESENT_LOAD = 126              # 2 bytes, signed, 0.1 % of the maximum torque
ADDR_PRESENT_VELOCITY = 128          # 4 bytes, signed, 0.229 rpm
ADDR_PRESENT_POSITION = 132          # 4 bytes, signed, pulses
LEN_GOAL_POSITION = 4
#: Present Load, Present Velocity and Present Position are contiguous: one sync read of 10 bytes.
READ_START, READ_LENGTH = ADDR_PRESENT_LOAD, 10

EXTENDED_POSITION_MODE = 4
PWM_LIMIT_MAX = 885
PULSES_PER_REV = 4096
#: The extended position mode's range, pulses (+-256 revolutions).
EXTENDED_POSITION_RANGE = 1_048_575
VELOCITY_UNIT_RPM = 0.229
LOAD_UNIT_PERCENT = 0.1

#: Hardware Error Status bits (address 70).
HARDWARE_ERROR_BITS = {0: "input voltage", 2: "overheating", 3: "motor encoder", 4: "electrical shock",
                       5: "overload"}


def rad_to_pulses(angle_rad):
    """Spool angle, rad -> pulses (4096 per revolution), not rounded."""
    return angle_rad * (PULSES_PER_REV / (2.0 * math.pi))


def pulses_to_rad(pulses):
    return pulses * (2.0 * math.pi / PULSES_PER_REV)


def velocity_to_rad_s(units):
    return units * VELOCITY_UNIT_RPM * 2.0 * math.pi / 60.0


def signed(value: int, nbytes: int) -> int:
    """The two's-complement value of an unsigned register of ``nbytes``."""
    bits = 8 * nbytes
    return value - (1 << bits) if value >= 1 << (bits - 1) else value


def to_unsigned(value: int, nbytes: int) -> int:
    return int(value) & ((1 << (8 * nbytes)) - 1)


def hardware_error_text(status: int) -> str:
    names = [name for bit, name in HARDWARE_ERROR_BITS.items() if status & (1 << bit)]
    return ", ".join(names) if names else f"0x{status:02x}"
