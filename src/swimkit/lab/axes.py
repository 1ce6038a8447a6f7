"""Which servo axis reels which cable: the robot file's optional ``[[axis]]`` table.

A robot TOML file (:meth:`swimkit.joints.servo.Robot.from_toml`, docs/actuator.md) may add one
``[[axis]]`` table per cable (docs/robot.md)::

    [[axis]]
    id = 1                    # DYNAMIXEL id of the servo axis (0..252)
    joint = 1                 # the joint the cable bounds (1: nearest the head)
    side = "left"             # "left" (bounds the joint from above) or "right"
    zero_offset_pulses = 2048 # Present Position with the cable at its nominal length (alpha = 0)
    direction = 1             # +1: reeling in is increasing position; -1: decreasing

Without it, the paper defaults (:func:`paper_axes`): ids 1, 2 on joint 1 (left, right) and 3, 4 on
joint 2, zero offset 2048 (mid first turn, where an XL430 in extended mode starts) and direction
+1 on every axis. Cables are numbered as in swimkit's trajectories: cable ``2 i - 1`` the left,
``2 i`` the right cable of joint ``i``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..joints.servo import Robot, read_robot_file
from .xl430 import EXTENDED_POSITION_RANGE

SIDES = ("left", "right")
DEFAULT_ZERO_OFFSET = 2048


@dataclass(frozen=True)
class Axis:
    """One servo axis: its bus id, the cable it reels, its zero and its direction."""

    id: int
    joint: int
    side: str
    zero_offset_pulses: int = DEFAULT_ZERO_OFFSET
    direction: int = 1

    @property
    def cable(self) -> int:
        """The cable number, 1-based (``2 joint - 1`` left, ``2 joint`` right)."""
        return 2 * self.joint - (1 if self.side == "left" else 0)

    @property
    def label(self) -> str:
        return f"axis {self.id} (joint {self.joint} {self.side})"

    def describe(self) -> dict:
        return {"id": self.id, "joint": self.joint, "side": self.side, "cable": self.cable,
                "zero_offset_pulses": self.zero_offset_pulses, "direction": self.direction}


def paper_axes(n_joints: int = 2) -> tuple[Axis, ...]:
    """The default wiring: ids 1, 2, ... in cable order (joint 1 left, joint 1 right, joint 2 ...)."""
    return tuple(Axis(id=2 * j + k + 1, joint=j + 1, side=SIDES[k]) for j in range(n_joints) for k in (0, 1))


@dataclass(frozen=True)
class RobotSetup:
    """A :class:`~swimkit.joints.servo.Robot` with its axes (None: the paper defaults)."""

    robot: Robot
    axes: tuple[Axis, ...] | None = None

    def axes_for(self, n_joints: int) -> tuple[Axis, ...]:
        """The axes of ``n_joints`` joints, one per cable, checked."""
        axes = paper_axes(n_joints) if self.axes is None else self.axes
        cables = sorted(a.cable for a in axes)
        if cables != list(range(1, 2 * n_joints + 1)):
            raise InputError(f"the robot's [[axis]] table must give one axis per cable of the {n_joints} joints "
                             f"(joint 1..{n_joints}, left and right); got cables {cables}", "robot")
        return tuple(sorted(axes, key=lambda a: a.cable))

    def describe(self) -> dict:
        return {"robot": self.robot.describe(), "axes": None if self.axes is None else
                [a.describe() for a in self.axes]}


def _axis(entry, where: str, i: int) -> Axis:
    allowed = {"id", "joint", "side", "zero_offset_pulses", "direction"}
    if not isinstance(entry, dict):
        raise InputError(f"robot file {where!r}: [[axis]] entry {i + 1} must be a table", "robot")
    unknown = sorted(set(entry) - allowed)
    if unknown:
        raise InputError(f"robot file {where!r}: unknown key {unknown[0]!r} in [[axis]] (allowed: "
                         f"{', '.join(sorted(allowed))})", "robot")
    for key in ("id", "joint", "side"):
        if key not in entry:
            raise InputError(f"robot file {where!r}: [[axis]] entry {i + 1} needs {key!r}", "robot")

    def integer(key, lo, hi, default=None):
        v = entry.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise InputError(f"robot file {where!r}: [[axis]] entry {i + 1}: {key} must be an integer in "
                             f"[{lo}, {hi}], got {v!r}", "robot")
        return v

    side = entry["side"]
    if side not in SIDES:
        raise InputError(f"robot file {where!r}: [[axis]] entry {i + 1}: side must be left or right, got {side!r}",
                         "robot")
    direction = entry.get("direction", 1)
    if direction not in (1, -1) or isinstance(direction, bool):
        raise InputError(f"robot file {where!r}: [[axis]] entry {i + 1}: direction must be 1 or -1, got "
                         f"{direction!r}", "robot")
    return Axis(id=integer("id", 0, 252), joint=integer("joint", 1, 11), side=side,
                zero_offset_pulses=integer("zero_offset_pulses", -EXTENDED_POSITION_RANGE, EXTENDED_POSITION_RANGE,
                                           DEFAULT_ZERO_OFFSET), direction=int(direction))


def setup_from_toml(path: str | Path) -> RobotSetup:
    """The robot and axes of a robot file (the keys of :meth:`Robot.from_toml` and ``[[axis]]``)."""
    p = Path(path)
    data, where = read_robot_file(p, frozenset({"axis"}))
    entries = data.get("axis")
    axes = None
    if entries is not None:
        if not isinstance(entries, list):
            raise InputError(f"robot file {str(p)!r}: axis must be an array of tables ([[axis]])", "robot")
        axes = tuple(_axis(e, str(p), i) for i, e in enumerate(entries))
        ids = [a.id for a in axes]
        if len(set(ids)) != len(ids):
            raise InputError(f"robot file {str(p)!r}: [[axis]] ids must differ, got {ids}", "robot")
    robot = Robot.from_table(data, where, p.stem)
    return RobotSetup(robot, axes)


def resolve_setup(value: str | Path | RobotSetup | Robot | None) -> RobotSetup:
    """A :class:`RobotSetup` from ``"paper"`` (default), ``"ideal"``, a ``.toml`` path or a Robot."""
    if isinstance(value, RobotSetup):
        return value
    if isinstance(value, Robot):
        return RobotSetup(value)
    text = "paper" if value is None else str(value)
    if text.endswith(".toml"):
        return setup_from_toml(text)
    return RobotSetup(Robot.preset(text))
