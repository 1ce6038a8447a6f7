"""``fake://``: an emulator of XL430 servo axes on a Protocol 2.0 bus, a simulator for tests and rehearsals.

:class:`EmulatedBus` is a :class:`dynamixel_sdk.PortHandler` whose serial port is replaced by
servos in memory: the vendor's own ``PacketHandler``, ``GroupSyncWrite`` and ``GroupSyncRead``
write instruction packets to it and read its status packets, byte for byte. It implements:

* instruction packets with their CRC-16 (checked; a wrong one gets a status with the CRC error)
  and byte stuffing; ping, read, write, sync read and sync write; status packets with the error
  field (bit 7, alert, while a hardware error is set);
* the control-table addresses swimkit uses (:mod:`.xl430`): operating mode and PWM limit (EEPROM:
  written only with torque off, else an access error), torque enable, hardware error status, goal
  position, present load, velocity and position;
* each axis follows its goal through a proportional loop, rate ``kp x error`` capped at the
  no-load speed scaled by the PWM limit (the model of :class:`~swimkit.joints.servo.SpoolServo`);
* its load is zero, or (``load=``) a function of the axis id and of the clock
  -- ``robot run --port fake://`` takes the plan's model tension, so the log can be set against
  the model (:mod:`.compare`).

Faults to inject (attributes, or the ``fake://`` query): ``absent`` ids that never answer;
``drop`` status packets to lose and ``corrupt`` status packets whose CRC is broken (after
``fault_after`` instructions); ``hardware_error`` ``{id: seconds after torque on}`` (the
overload bit: the axis turns its torque off and flags the alert bit); ``interrupt_after``
instructions, after which a write raises KeyboardInterrupt (a Ctrl-C during the run).

It does not model: the cable, the body or the medium (the load is replayed, not computed from
the spool's motion), the servo's current, temperature or voltage, the bus's timing (answers
come at once), baud-rate mismatches, broadcast ping, bulk instructions or the full control table.
"""

from __future__ import annotations

import math
import time
from urllib.parse import parse_qs, urlparse

from ..errors import InputError
from . import xl430

HEADER = bytes([0xFF, 0xFF, 0xFD, 0x00])
INST_PING, INST_READ, INST_WRITE, INST_STATUS, INST_SYNC_READ, INST_SYNC_WRITE = 1, 2, 3, 0x55, 0x82, 0x83
ERR_CRC, ERR_INSTRUCTION, ERR_ACCESS, ALERT = 3, 2, 7, 0x80
EEPROM_END = 64


def crc16(data: bytes) -> int:
    """CRC-16 of Protocol 2.0 (polynomial 0x8005, initial 0, not reflected)."""
    crc = 0
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def stuff(body: bytes) -> bytes:
    """Byte stuffing: 0xFF 0xFF 0xFD -> 0xFF 0xFF 0xFD 0xFD."""
    out = bytearray()
    for b in body:
        out.append(b)
        if b == 0xFD and out[-3:-1] == b"\xff\xff" and len(out) >= 3:
            out.append(0xFD)
    return bytes(out)


def unstuff(body: bytes) -> bytes:
    out = bytearray()
    i = 0
    while i < len(body):
        out.append(body[i])
        if body[i] == 0xFD and len(out) >= 3 and out[-3:-1] == b"\xff\xff" and i + 1 < len(body) and body[i + 1] == 0xFD:
            i += 1
        i += 1
    return bytes(out)


class EmulatedServo:
    """One XL430 axis: a control table and a position that follows the goal."""

    def __init__(self, dxl_id: int, position: int, no_load_speed: float, gain: float, model_number: int = 1090):
        self.id = dxl_id
        self.table = bytearray(147)
        self.table[0:2] = model_number.to_bytes(2, "little")
        self.table[6] = 52  # firmware version
        self.table[7] = dxl_id
        self.table[11] = 3  # factory: position mode
        self.table[36:38] = xl430.PWM_LIMIT_MAX.to_bytes(2, "little")
        self.position = float(position)
        self.goal = float(position)
        self.velocity = 0.0  # pulses/s
        self.load = 0.0      # 0.1 % units
        self.no_load_speed = no_load_speed
        self.gain = gain
        self.torque_on_at = None
        self.first_goal_at = None

    def reg(self, addr: int, n: int) -> int:
        return int.from_bytes(self.table[addr:addr + n], "little")

    def step(self, dt: float) -> None:
        if not self.table[xl430.ADDR_TORQUE_ENABLE] or dt <= 0:
            self.velocity = 0.0
            return
        vmax = xl430.rad_to_pulses(self.no_load_speed) * self.reg(xl430.ADDR_PWM_LIMIT, 2) / xl430.PWM_LIMIT_MAX
        err = self.goal - self.position
        v = max(-vmax, min(vmax, self.gain * err))
        move = v * dt
        if abs(move) > abs(err):
            move = err
        self.position += move
        self.velocity = move / dt

    def refresh(self) -> None:
        t = self.table
        t[xl430.ADDR_PRESENT_POSITION:xl430.ADDR_PRESENT_POSITION + 4] = xl430.to_unsigned(
            round(self.position), 4).to_bytes(4, "little")
        vel = round(self.velocity * 60.0 / xl430.PULSES_PER_REV / xl430.VELOCITY_UNIT_RPM)
        t[xl430.ADDR_PRESENT_VELOCITY:xl430.ADDR_PRESENT_VELOCITY + 4] = xl430.to_unsigned(vel, 4).to_bytes(4, "little")
        t[xl430.ADDR_PRESENT_LOAD:xl430.ADDR_PRESENT_LOAD + 2] = xl430.to_unsigned(
            max(-1000, min(1000, round(self.load))), 2).to_bytes(2, "little")

    def write(self, addr: int, data: bytes) -> int:
        """Apply a write; returns the status error (0, or the access error)."""
        if addr < EEPROM_END and self.table[xl430.ADDR_TORQUE_ENABLE]:
            return ERR_ACCESS
        if addr + len(data) > len(self.table):
            return ERR_ACCESS
        self.table[addr:addr + len(data)] = data
        if addr <= xl430.ADDR_TORQUE_ENABLE < addr + len(data):
            if self.table[xl430.ADDR_TORQUE_ENABLE] and self.table[xl430.ADDR_HARDWARE_ERROR]:
                self.table[xl430.ADDR_TORQUE_ENABLE] = 0  # an axis in error refuses torque
                return ALERT
            self.goal = self.position
        if addr <= xl430.ADDR_GOAL_POSITION < addr + len(data):
            self.goal = float(xl430.signed(self.reg(xl430.ADDR_GOAL_POSITION, 4), 4))
        return 0


def _port_base():
    from .session import import_sdk

    return import_sdk().PortHandler


def make_bus(*args, **kwargs):
    """An :class:`EmulatedBus` (a PortHandler of the installed dynamixel_sdk)."""
    Base = _port_base()

    class EmulatedBus(_EmulatedBusMixin, Base):
        pass

    bus = EmulatedBus.__new__(EmulatedBus)
    Base.__init__(bus, "fake://")
    _EmulatedBusMixin.setup(bus, *args, **kwargs)
    return bus


class _EmulatedBusMixin:
    def setup(self, ids, positions=None, no_load_speed: float = 57.0 * 2 * math.pi / 60, gain: float = 22.0,
              load=None, clock=time.monotonic, absent=(), drop: int = 0, corrupt: int = 0, fault_after: int = 0,
              hardware_error=None, interrupt_after: int | None = None):
        positions = positions or {}
        self.servos = {i: EmulatedServo(i, positions.get(i, 2048), no_load_speed, gain) for i in ids}
        self.load_fn = load
        self.clock = clock
        self.absent = set(absent)
        self.drop, self.corrupt, self.fault_after = drop, corrupt, fault_after
        self.hardware_error = dict(hardware_error or {})
        self.interrupt_after = interrupt_after
        self.instructions = 0
        self.crc_errors_seen = 0
        self.rx = bytearray()
        self._last = clock()
        self.sync_writes = []  # (clock, {id: goal})

    # -- the PortHandler interface ------------------------------------------------------------
    def openPort(self):
        self.is_open = True
        return self.setBaudRate(self.baudrate)

    def closePort(self):
        self.is_open = False

    def clearPort(self):
        self.rx.clear()

    def setBaudRate(self, baudrate):
        self.baudrate = baudrate
        self.tx_time_per_byte = (1000.0 / baudrate) * 10.0
        return True

    def getBytesAvailable(self):
        return len(self.rx)

    def readPort(self, length):
        out = bytes(self.rx[:length])
        del self.rx[:length]
        return out

    def writePort(self, packet):
        packet = bytes(packet)
        self.instructions += 1
        if self.interrupt_after is not None and self.instructions > self.interrupt_after:
            self.interrupt_after = None
            raise KeyboardInterrupt
        self._advance()
        self._handle(packet)
        return len(packet)

    # -- the servos ---------------------------------------------------------------------------
    def _advance(self) -> None:
        now = self.clock()
        dt, self._last = now - self._last, now
        for s in self.servos.values():
            s.step(dt)
            if s.torque_on_at is not None and s.id in self.hardware_error and \
                    now - s.torque_on_at >= self.hardware_error[s.id]:
                s.table[xl430.ADDR_HARDWARE_ERROR] |= 1 << 5  # overload
                s.table[xl430.ADDR_TORQUE_ENABLE] = 0
                del self.hardware_error[s.id]
            if self.load_fn is not None:
                s.load = float(self.load_fn(s.id, now))
            s.refresh()

    def _status(self, dxl_id: int, error: int = 0, params: bytes = b"") -> None:
        if dxl_id in self.absent:
            return
        s = self.servos.get(dxl_id)
        if s is not None and s.table[xl430.ADDR_HARDWARE_ERROR]:
            error |= ALERT
        tail = stuff(bytes([INST_STATUS, error]) + params)
        stuffed = HEADER + bytes([dxl_id]) + (len(tail) + 2).to_bytes(2, "little") + tail
        crc = crc16(stuffed)
        if self.instructions > self.fault_after and self.drop > 0:
            self.drop -= 1
            return
        if self.instructions > self.fault_after and self.corrupt > 0:
            self.corrupt -= 1
            crc ^= 0x5A5A
        self.rx += stuffed + crc.to_bytes(2, "little")

    def _handle(self, packet: bytes) -> None:
        if len(packet) < 10 or packet[:4] != HEADER:
            return
        dxl_id = packet[4]
        length = int.from_bytes(packet[5:7], "little")
        if len(packet) != 7 + length:
            return
        if crc16(packet[:-2]) != int.from_bytes(packet[-2:], "little"):
            self.crc_errors_seen += 1
            if dxl_id in self.servos:
                self._status(dxl_id, ERR_CRC)
            return
        inst = packet[7]
        params = unstuff(packet[8:-2])
        if inst == INST_SYNC_WRITE:
            addr, n = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            goals = {}
            for k in range(4, len(params), n + 1):
                s = self.servos.get(params[k])
                if s is not None and params[k] not in self.absent:
                    s.write(addr, params[k + 1:k + 1 + n])
                    if addr == xl430.ADDR_GOAL_POSITION:
                        goals[s.id] = s.goal
                        if s.first_goal_at is None:
                            s.first_goal_at = self.clock()
            if goals:
                self.sync_writes.append((self.clock(), goals))
            return
        if inst == INST_SYNC_READ:
            addr, n = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            for i in params[4:]:
                s = self.servos.get(i)
                if s is not None:
                    self._status(i, 0, bytes(s.table[addr:addr + n]))
            return
        s = self.servos.get(dxl_id)
        if s is None:
            return
        if inst == INST_PING:
            self._status(dxl_id, 0, bytes(s.table[0:2]) + bytes([s.table[6]]))
        elif inst == INST_READ:
            addr, n = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            self._status(dxl_id, 0, bytes(s.table[addr:addr + n]))
        elif inst == INST_WRITE:
            addr = int.from_bytes(params[0:2], "little")
            was_on = s.table[xl430.ADDR_TORQUE_ENABLE]
            err = s.write(addr, params[2:])
            if not was_on and s.table[xl430.ADDR_TORQUE_ENABLE]:
                s.torque_on_at = self.clock()
            self._status(dxl_id, err)
        else:
            self._status(dxl_id, ERR_INSTRUCTION)


def parse_fake_url(url: str) -> dict:
    """The faults of a ``fake://?absent=2&hardware_error=3@0.5&drop=1&corrupt=1&fault_after=20`` URL."""
    q = parse_qs(urlparse(url).query)
    allowed = {"absent", "drop", "corrupt", "fault_after", "hardware_error", "interrupt_after"}
    bad = sorted(set(q) - allowed)
    if bad:
        raise InputError(f"port {url}: unknown emulator option {bad[0]!r} (allowed: {', '.join(sorted(allowed))})",
                         "port")
    out: dict = {}
    try:
        if "absent" in q:
            out["absent"] = [int(v) for v in q["absent"][0].split(",")]
        for key in ("drop", "corrupt", "fault_after", "interrupt_after"):
            if key in q:
                out[key] = int(q[key][0])
        if "hardware_error" in q:
            out["hardware_error"] = {int(a): float(b) for a, b in (v.split("@") for v in q["hardware_error"][0].split(","))}
    except ValueError:
        raise InputError(f"port {url}: emulator options are integers (hardware_error=ID@SECONDS)", "port") from None
    return out
