"""The shared specs of a run: swimmer, joints, gait and run, each field declared once.

Each field is made with :func:`~swimkit.runs.params.param`: its unit, allowed range, default,
command-line flag and help text are written here and nowhere else. The command line builds its
option groups from these declarations (``cli/options.py``), and ``cli/options.DEFAULTS`` is
:func:`cli_defaults`.

- :class:`SwimmerSpec`: the medium and the body (``--medium ... --elements``);
- the joints, one sum type :data:`JointsSpec` = :class:`RigidSpec` | :class:`SpringsSpec` |
  :class:`CablesSpec`, each with one ``build(command, medium, link_length)`` that returns the
  joint model (:mod:`swimkit.joints`);
- :class:`GaitSpec`: the commanded gait (``--gait --amplitude --period --wave-number``);
- :class:`RunSpec`: the time integration (``--cycles ... --prediction-grid``).

The joint specs are the only builders of the joint models of the runs. G is checked here, once,
against the range declared for ``--G`` (:meth:`CablesSpec.__post_init__`).

>>> from swimkit.runs.specs import CablesSpec
>>> CablesSpec(G=(0.0, 0.5)).joint_limit_deg
75.0
>>> CablesSpec(G=-1.0)
Traceback (most recent call last):
...
swimkit.errors.InputError: G (CablesSpec) must be >= 0 dimensionless, got -1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Union

import numpy as np

from ..errors import InputError
from ..gaits.base import Gait
from ..joints import CableJoints, JointModel, LinearSpring, RigidJoints
from ..joints.base import torque_scale
from ..joints.cable import DEFAULT_K_CABLE_REL, DEFAULT_K_SKIN_REL, DEFAULT_SLACK_RATIO
from ..joints.paper_robot import JOINT_LIMIT_DEG
from ..joints.servo import Robot
from ..media.base import Medium
from .params import Param, check_fields, param, params

# ---- medium and body ----------------------------------------------------------------------------


@dataclass(frozen=True)
class SwimmerSpec:
    """The medium and the body (the option group "medium and body").

    Parameters
    ----------
    medium : {"granular", "viscous"}
        RFT medium (default: granular, the paper's 6 mm plastic spheres).
    drag_ratio : float or None
        Viscous ``c_perp / c_par``, dimensionless (None: 2, the slender-body limit).
    drag_coefficient : float or None
        Viscous ``c_par``, N s/m^2 (None: 1).
    head : bool
        T-shaped head element on link 1 (default: on, the paper's robot).
    frame : {"average", "middle", "optimal"}
        Body frame.
    links : int
        Number of links (default 3: 2 joints).
    link_length : float
        Length of each link, m.
    elements : int
        RFT elements per link.
    """

    medium: str = param("granular", flag="--medium", kind="choice", choices=("viscous", "granular"),
                        help="RFT medium: granular (the paper's 6 mm plastic spheres preset) or viscous "
                             "(slender-body drag) (default: {default})")
    drag_ratio: float | None = param(None, flag="--drag-ratio", unit="dimensionless", low=0.0, metavar="R",
                                     default_text="2",
                                     help="viscous only: c_perp / c_par, dimensionless, {range} (default {default}, "
                                          "the slender-body limit; 1 = isotropic, no net motion)")
    drag_coefficient: float | None = param(None, flag="--drag-coefficient", unit="N s/m^2", low=0.0, metavar="C",
                                           default_text="1",
                                           help="viscous only: tangential drag coefficient c_par, {range} (default "
                                                "{default}; kinematics do not depend on it)")
    head: bool = param(True, flag="--head", kind="bool", default_text="on",
                       help="T-shaped head element of length = diameter (0.075 m) on link 1 (default: {default}, "
                            "the paper's robot)")
    frame: str = param("average", flag="--frame", kind="choice", choices=("average", "middle", "optimal"),
                       help="body frame: 'average' (the paper's weighted average of link positions and angles), "
                            "'middle' (middle link) or 'optimal' (minimum-perturbation coordinates on the shape "
                            "grid, an offset from the average frame; docs/geometric_mechanics.md) (default: "
                            "{default})")
    links: int = param(3, flag="--links", kind="integer", low=2, high=12, metavar="N",
                       help="number of links, a count {range} (default {default}, the paper's robot: 2 joints); "
                            "other than 3 only in simulate, sweep and obstacles (with --gait serpenoid; obstacles "
                            "also with --command), optimize, and field (with --plane)")
    link_length: float = param(0.10, flag="--link-length", unit="m", low=0.0, high=10.0, metavar="M",
                               default_text="0.10",
                               help="length of each link, {range} (default {default}; body length BL = --links x "
                                    "this)")
    elements: int = param(12, flag="--elements", kind="integer", low=1, high=10000, metavar="N",
                          help="RFT elements per link, a count {range} (default {default})")

    def __post_init__(self) -> None:
        check_fields(self)


# ---- joints -------------------------------------------------------------------------------------

def command_torque_scale(command: Gait, medium: Medium, link_length: float) -> float:
    """The medium's torque scale ``tau_ref`` (N m) at the command's peak joint-tip speed
    (:func:`swimkit.joints.base.torque_scale`; ``(C_S + C_F) L^2`` for granular media)."""
    speed = float(np.max(np.abs(command.sample(256)[2]))) * link_length
    return torque_scale(medium, link_length, speed)


def _values(x: float | tuple[float, ...]) -> float | tuple[float, ...]:
    return tuple(float(v) for v in x) if isinstance(x, (tuple, list, np.ndarray)) else x


@dataclass(frozen=True)
class RigidSpec:
    """Rigid joints: the shape is the command."""

    kind: ClassVar[str] = "rigid"

    def build(self, command: Gait, medium: Medium, link_length: float) -> RigidJoints:
        """:class:`~swimkit.joints.RigidJoints` (the arguments are not used)."""
        return RigidJoints()


@dataclass(frozen=True)
class SpringsSpec:
    """A linear series spring at every joint.

    Parameters
    ----------
    stiffness : float, tuple of float or None
        Spring stiffness, N m/rad; a tuple runs one batch row per value (a stiffness sweep);
        None: 2 ``tau_ref``, the medium's torque scale at the command's peak speed.
    """

    kind: ClassVar[str] = "spring"
    #: Default stiffness in units of the torque scale tau_ref.
    STIFFNESS_REL: ClassVar[float] = 2.0

    stiffness: float | tuple[float, ...] | None = param(
        None, flag="--stiffness", unit="N m/rad", low=0.0, metavar="NM_PER_RAD",
        default_text="2 tau_ref",
        help="spring only: series spring stiffness, {range} (default {default}, the medium's torque scale: "
             "(C_S + C_F) L^2 for granular media, c_perp v L^2 for viscous media at the command's peak speed v)")

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", _values(self.stiffness))
        if self.stiffness == ():
            raise InputError("stiffness needs at least one value", "stiffness")
        check_fields(self)

    def build(self, command: Gait, medium: Medium, link_length: float) -> LinearSpring:
        """The spring at every joint of ``command``, batched over a tuple of stiffnesses."""
        nj = command.n_joints
        if isinstance(self.stiffness, tuple):
            return LinearSpring(K=np.asarray(self.stiffness)[:, None, None] * np.eye(nj), n_joints=nj)
        if self.stiffness is None:
            K = self.STIFFNESS_REL * command_torque_scale(command, medium, link_length)
        else:
            K = self.stiffness
        return LinearSpring(K=K, n_joints=nj)


@dataclass(frozen=True)
class CablesSpec:
    """The paper's cable scheme with generalized compliance G (:class:`~swimkit.joints.CableJoints`).

    Parameters
    ----------
    G : float or tuple of float
        Generalized compliance, dimensionless, >= 0; a tuple runs one batch row per value (a
        single float: an unbatched model).
    k_skin_rel, k_cable_rel : float
        Skin and taut-cable stiffness in units of the torque scale ``tau_ref`` (0.4 and 50).
    k_skin, k_cable : float or None
        The same in N m/rad; given, they replace ``k_skin_rel tau_ref`` and ``k_cable_rel tau_ref``.
    slack_ratio : float
        Slack ratio ``l0 / r``, > 1.
    joint_limit_deg : float or None
        The robot's hard joint stops at +-this angle, deg (the paper's 75); None: no stops.
    actuator : Robot or None
        How the cables are driven (:class:`~swimkit.joints.servo.Robot`, docs/actuator.md): the
        robot's spool servos and its cable geometry (spool diameter, moment arm); None: ideal
        spools at the default geometry (every cable at its commanded length). The older joint
        torque limit (:class:`~swimkit.joints.TorqueLimited`) is applied by the obstacle run.

    The amplitude ``A_psi`` of the scheme is the peak |psi_i| of the gait given to :meth:`build`
    (:meth:`CableJoints.for_command`): the command, or the emergent gait an optimised command was
    synthesised for.
    """

    kind: ClassVar[str] = "cable"

    G: float | tuple[float, ...] = param(
        0.5, flag="--G", unit="dimensionless", low=0.0, low_open=False, metavar="G",
        help="cable only: generalized compliance, dimensionless, {range} (default {default}; 0 rigid, 0.5 "
             "directionally, 1 bidirectionally compliant)")
    k_skin_rel: float = param(DEFAULT_K_SKIN_REL, flag="", unit="tau_ref", low=0.0, low_open=False,
                              help="skin stiffness in units of the medium's torque scale tau_ref, {range} "
                                   "(default {default})")
    k_cable_rel: float = param(DEFAULT_K_CABLE_REL, flag="", unit="tau_ref", low=0.0,
                               help="taut-cable stiffness in units of the medium's torque scale tau_ref, {range} "
                                    "(default {default})")
    k_skin: float | None = param(None, flag="--k-skin", unit="N m/rad", low=0.0, low_open=False,
                                 metavar="NM_PER_RAD", default_text=f"{DEFAULT_K_SKIN_REL:g} tau_ref",
                                 help="cable only: skin stiffness, {range} (default {default})")
    k_cable: float | None = param(None, flag="--k-cable", unit="N m/rad", low=0.0, metavar="NM_PER_RAD",
                                  default_text=f"{DEFAULT_K_CABLE_REL:g} tau_ref",
                                  help="cable only: stiffness of a taut cable, {range} (default {default})")
    slack_ratio: float = param(DEFAULT_SLACK_RATIO, flag="--slack-ratio", unit="dimensionless", low=1.0,
                               metavar="C", range_override="> 1",
                               help="cable only: slack ratio l0/r, dimensionless, {range} (default {default})")
    joint_limit_deg: float | None = param(
        JOINT_LIMIT_DEG, flag="--joint-limit", unit="deg", low=0.0, high=179.0, metavar="DEG",
        help="the robot's joint range +-DEG, {range} (default {default}, the paper's): the cable scheme's hard "
             "stops, and in optimize the box of the optimum")
    actuator: Robot | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "G", _values(self.G))
        if self.G == ():
            raise InputError("G needs at least one value", "G")
        check_fields(self)
        if self.actuator is not None and not isinstance(self.actuator, Robot):
            raise InputError(f"actuator must be a Robot (swimkit.joints.servo) or None, got "
                             f"{type(self.actuator).__name__}", "actuator")

    @property
    def joint_limit(self) -> float | None:
        """The joint stops in rad (None: no stops)."""
        return None if self.joint_limit_deg is None else math.radians(self.joint_limit_deg)

    def build(self, command: Gait, medium: Medium, link_length: float) -> CableJoints:
        """The cable joints sized on ``command``: ``A_psi`` its peak |psi_i|, the stiffnesses in
        units of the torque scale at its peak speed, batched over a tuple of G."""
        tau = None if self.k_skin is not None and self.k_cable is not None else \
            command_torque_scale(command, medium, link_length)
        k_skin = self.k_skin_rel * tau if self.k_skin is None else self.k_skin
        k_cable = self.k_cable_rel * tau if self.k_cable is None else self.k_cable
        robot = {} if self.actuator is None else self.actuator.cable_kwargs()
        return CableJoints.for_command(command, np.asarray(self.G, float), medium, link_length, k_skin=k_skin,
                                       k_cable=k_cable, slack_ratio=self.slack_ratio, joint_limit=self.joint_limit,
                                       **robot)


#: The joint model of a run: one of the three.
JointsSpec = Union[RigidSpec, SpringsSpec, CablesSpec]

#: ``--compliance`` value -> its joint spec.
JOINT_SPECS: dict[str, type] = {"rigid": RigidSpec, "spring": SpringsSpec, "cable": CablesSpec}


def joints_spec(kind: str, **fields) -> JointsSpec:
    """The joint spec of ``kind`` (``"rigid"``, ``"spring"`` or ``"cable"``) with the fields that
    apply to it (the others must be absent)."""
    if kind not in JOINT_SPECS:
        raise InputError(f"compliance must be one of {tuple(JOINT_SPECS)}, got {kind!r}", "compliance")
    return JOINT_SPECS[kind](**fields)


# ---- gait ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class GaitSpec:
    """The commanded gait (the option group "gait").

    Parameters
    ----------
    gait : {"circle", "serpenoid"}
        Gait family (a CSV gait file is a command-line value, not a family).
    amplitude : float
        Amplitude A, deg.
    period : float
        Period T, s.
    wave_number : float
        Serpenoid wave number K, dimensionless.
    """

    gait: str = param("circle", flag="--gait", kind="choice", choices=("circle", "serpenoid"),
                      metavar="circle|serpenoid|FILE.csv",
                      help="commanded gait; circle: psi1 = A cos(2 pi t/T), psi2 = A sin(2 pi t/T) (3 links); "
                           "serpenoid (simulate, sweep, obstacles): psi_i = A sin(2 pi t/T - 2 pi K (i-1)/N_j), "
                           "joint 1 nearest the head, a wave from head to tail for K > 0 (any --links); FILE.csv "
                           "(simulate with rigid joints): a closed loop sampled evenly in time, columns t_s, "
                           "alpha1_deg, alpha2_deg (swimkit explore exports it) (default: {default})")
    amplitude: float = param(60.0, flag="--amplitude", unit="deg", low=0.0, high=90.0, metavar="DEG",
                             help="circle (or serpenoid) amplitude A, {range} (default {default}, the paper's)")
    period: float = param(10.0, flag="--period", unit="s", low=0.0, high=1e6, metavar="S",
                          help="gait period T, {range} (default {default}, the paper's 0.1 Hz)")
    wave_number: float = param(0.5, flag="--wave-number", unit="dimensionless", low=-100.0, high=100.0,
                               low_open=False, metavar="K",
                               help="serpenoid only (simulate, sweep, obstacles: --gait serpenoid; field: --plane "
                                    "serpenoid): wave number K (wavelengths over the N_j joints), {range}, not a "
                                    "multiple of N_j/2 in field (default {default}: with 3 links the circle, up to "
                                    "phase)")

    def __post_init__(self) -> None:
        check_fields(self)


# ---- run ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RunSpec:
    """The time integration of a compliant run (the option group "run").

    Parameters
    ----------
    cycles, discard : int
        Cycles simulated and dropped as transient (the paper: 7 and 2).
    steps_per_cycle : int
        Implicit time steps per cycle.
    mass : float or None
        Robot mass for the cost of transport, kg (None: no cost of transport).
    prediction_grid : int
        Points per axis of the connection field behind the first-order predictions.
    """

    cycles: int = param(7, flag="--cycles", kind="integer", low=1, high=1000, metavar="N",
                        help="cycles simulated, a count {range} (default {default}, the paper's)")
    discard: int = param(2, flag="--discard", kind="integer", low=0, high=999, metavar="N",
                         help="initial cycles dropped as transient, a count {range} and < --cycles (default "
                              "{default})")
    steps_per_cycle: int = param(200, flag="--steps-per-cycle", kind="integer", low=16, high=100000, metavar="N",
                                 help="implicit time steps per cycle, a count {range} (default {default})")
    mass: float | None = param(None, flag="--mass", unit="kg", low=0.0, high=1e6, metavar="KG",
                               default_text="none, no cost of transport",
                               help="robot mass for the cost of transport, {range} (default: {default})")
    prediction_grid: int = param(41, flag="--prediction-grid", kind="integer", low=9, high=401, metavar="N",
                                 help="points per axis of the connection field behind the first-order predictions "
                                      "of compliant runs, a count {range} (default {default})")

    def __post_init__(self) -> None:
        check_fields(self)
        if self.discard >= self.cycles:
            raise InputError(f"discard must be < cycles ({self.cycles}), got {self.discard}", "discard")


#: Every spec whose fields are options of the command line.
SPECS: tuple[type, ...] = (SwimmerSpec, SpringsSpec, CablesSpec, GaitSpec, RunSpec)


def dest(p: Param) -> str:
    """The option's destination on the command line (``--joint-limit`` -> ``joint_limit``)."""
    return p.flag.lstrip("-").replace("-", "_")


def option(name: str) -> Param:
    """The declaration of the option whose destination is ``name`` (e.g. ``"G"``, ``"joint_limit"``)."""
    for spec in SPECS:
        for p in params(spec).values():
            if p.flag and dest(p) == name:
                return p
    raise KeyError(name)


def cli_defaults() -> dict:
    """The defaults a user meets, keyed by option destination: every declared option whose
    default is a value (not derived at build time)."""
    return {dest(p): p.default for spec in SPECS for p in params(spec).values()
            if p.flag and p.default is not None}
