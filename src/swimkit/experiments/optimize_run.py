"""``swimkit optimize``: the optimal emergent gait and the command that realises it at one
compliance setting, with the predicted and the simulated displacement.

The joint model is the cable scheme at one G (default), a linear series spring, or rigid joints.
The command is synthesised by :func:`swimkit.optimize.commands.synthesize_commands` (inverse
dynamics for springs, learning by shooting for the cable scheme), and optionally improved by the
end-to-end route (:func:`swimkit.optimize.commands.optimize_command_end_to_end`) for comparison.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis.energetics import CycleEnergetics, gait_energetics
from ..errors import InputError
from ..joints import JointModel, LinearSpring, RigidJoints
from ..joints.base import torque_scale
from ..optimize.commands import (EndToEndResult, SynthesisResult, SynthesisSettings, cable_joints_for_target,
                                 optimize_command_end_to_end, synthesize_commands)
from ..optimize.emergent import EmergentOptimum, EmergentProblem, optimize_emergent_gait
from ..provenance import provenance
from ..validation import check_nonnegative
from .swimmer import SwimmerConfig

COMPLIANCE = ("rigid", "spring", "cable")


@dataclass(frozen=True)
class OptimizeConfig:
    """Parameters of ``swimkit optimize`` (SI inside; degrees only for ``joint_limit_deg``)."""

    swimmer: SwimmerConfig = field(default_factory=lambda: SwimmerConfig(medium="granular"))
    compliance: str = "cable"
    G: float = 1.0
    stiffness: float | None = None
    k_skin: float | None = None
    k_cable: float | None = None
    slack_ratio: float = 1.5
    joint_limit_deg: float = 75.0
    problem: EmergentProblem = field(default_factory=lambda: EmergentProblem(grid_points=31, refine_iterations=15))
    synthesis: SynthesisSettings = field(default_factory=lambda: SynthesisSettings(iterations=15))
    end_to_end: bool = False
    stops: bool = True

    def __post_init__(self) -> None:
        if self.compliance not in COMPLIANCE:
            raise InputError(f"compliance must be one of {COMPLIANCE}, got {self.compliance!r}", "compliance")
        check_nonnegative("G", self.G)
        if self.end_to_end and self.compliance == "rigid":
            raise InputError("end_to_end needs compliant joints (compliance 'spring' or 'cable'), got "
                             "compliance 'rigid'", ("end_to_end", "compliance"))


@dataclass(frozen=True)
class OptimizeResult:
    """Optimum, synthesised command, its verification, and (optionally) the end-to-end route.

    ``provenance``: config, body, medium, joints, frame, swimkit version (no time stamp);
    ``joints``: the joint model the command was synthesised for.
    """

    config: OptimizeConfig
    optimum: EmergentOptimum
    synthesis: SynthesisResult
    end_to_end: EndToEndResult | None
    elapsed_s: float
    provenance: dict
    joints: JointModel | None = None
    optimum_energetics: CycleEnergetics | None = None

    def to_dict(self) -> dict:
        """The ``--json`` object (keys documented in the README)."""
        o, s = self.optimum, self.synthesis
        g, c = o.gait, s.commands[0]
        out = {
            "optimal_displacement_per_cycle_bl": o.score.exact_bl,
            "optimal_first_order_displacement_per_cycle_bl": o.score.first_order_bl,
            "optimal_rotation_per_cycle_rad": o.score.rotation_rad,
            "fast_objective": o.fast_objective,
            **({"optimal_direction_aware_prediction_bl": o.score.first_order_bl}
               if o.fast_objective == "direction-aware" else {}),
            "stage1_displacement_per_cycle_bl": o.stage1_score.exact_bl,
            "stage1_first_order_displacement_per_cycle_bl": o.stage1_score.first_order_bl,
            "stage1_elapsed_s": o.stage1_elapsed_s,
            "command_displacement_per_cycle_bl": float(s.displacement_mean[0]),
            "command_displacement_per_cycle_std_bl": float(s.displacement_std[0]),
            "command_rotation_per_cycle_rad": float(s.rotation[0]),
            "shape_rms_error_deg": float(s.rms_error_deg[0]),
            "max_abs_alpha_deg": [math.degrees(a) for a in o.max_abs_alpha],
            "objective": self.config.problem.objective,
            **({"optimal_work_per_cycle_j": float(self.optimum_energetics.work_per_cycle_j[0]),
                "optimal_towing_efficiency": float(self.optimum_energetics.towing_efficiency[0]),
                "energetics_pacing": self.optimum_energetics.pacing} if self.optimum_energetics is not None else {}),
            "circle_displacement_per_cycle_bl": o.circle.exact_bl,
            "square_displacement_per_cycle_bl": o.square.exact_bl,
            "synthesis_method": s.method,
            "emergent_fourier_deg": _fourier_dict(g),
            "command_fourier_deg": _fourier_dict(c),
            "compliance": self.config.compliance,
            "G": self.config.G if self.config.compliance == "cable" else None,
            "elapsed_s": self.elapsed_s,
        }
        if self.end_to_end is not None:
            e = self.end_to_end
            inside = bool(e.inside_box[0])
            # Only a gait inside the box is a result; outside it the displacement is not reported.
            out["end_to_end_displacement_per_cycle_bl"] = float(e.displacement_mean[0]) if inside else None
            out["end_to_end_inside_box"] = inside
            out["end_to_end_max_abs_alpha_deg"] = float(e.max_abs_alpha_deg[0])
            out["end_to_end_joint_limit_tolerance_deg"] = e.tolerance_deg
            out["end_to_end_shape_rms_error_deg"] = float(e.rms_error_deg[0])
        out["provenance"] = self.provenance
        return out


def _fourier_dict(g) -> dict:
    return {"period_s": g.period, "constant": np.degrees(g.constant).tolist(),
            "cos": np.degrees(g.cos_coefficients).tolist(), "sin": np.degrees(g.sin_coefficients).tolist()}


def run(config: OptimizeConfig, progress=None) -> OptimizeResult:
    """Optimise the emergent gait, synthesise its command, verify it (and the end-to-end route).

    ``progress``, if given, has ``stage(name, total)`` (called as each stage starts) and is called
    ``progress(done, total)`` within a stage (e.g. :class:`swimkit.cli.progress.Progress`).
    """
    t0 = time.perf_counter()
    stage = progress.stage if progress is not None else (lambda name, total=0: None)
    stage("optimal emergent gait")
    body, medium = config.swimmer.build()
    limit = math.radians(config.joint_limit_deg)
    problem = config.problem if config.problem.joint_limit == limit else _with_limit(config.problem, limit)
    optimum = optimize_emergent_gait(body, medium, problem)
    energetics = gait_energetics(body, medium, optimum.gait, n_steps=128)
    if config.compliance == "cable":
        joints = cable_joints_for_target(optimum.gait, config.G, medium, body.link_length, k_skin=config.k_skin,
                                         k_cable=config.k_cable, slack_ratio=config.slack_ratio,
                                         joint_limit=limit if config.stops else None)
    elif config.compliance == "spring":
        speed = float(np.max(np.abs(optimum.gait.sample(256)[2]))) * body.link_length
        K = 2.0 * torque_scale(medium, body.link_length, speed) if config.stiffness is None else config.stiffness
        joints = LinearSpring(K=K)
    else:
        joints = RigidJoints()
    stage("command synthesis", config.synthesis.iterations)
    synth = synthesize_commands(body, medium, joints, optimum.gait, config.synthesis, progress=progress)
    e2e = None
    if config.end_to_end:
        stage("end-to-end command optimisation")
        e2e = optimize_command_end_to_end(body, medium, joints, synth.commands, order=2, joint_limit=limit,
                                          steps_per_cycle=config.synthesis.steps_per_cycle, target=optimum.gait,
                                          verify_cycles=config.synthesis.verify_cycles,
                                          verify_discard=config.synthesis.discard)
    record = provenance(config=config, body=body, medium=medium, joints=joints, frame=body.frame)
    return OptimizeResult(config, optimum, synth, e2e, time.perf_counter() - t0, record, joints, energetics)


def _with_limit(problem: EmergentProblem, limit: float) -> EmergentProblem:
    from dataclasses import replace

    return replace(problem, joint_limit=limit)


def write_outputs(result: OptimizeResult, out_dir) -> list:
    """Write the command (samples, deg) and, for the cable scheme, the robot's cable commands."""
    import csv
    from pathlib import Path

    from ..robot import robot_commands

    out_dir = Path(out_dir)
    cmd = result.synthesis.commands[0]
    n = result.config.synthesis.steps_per_cycle
    t = np.arange(n + 1) * cmd.period / n
    path = out_dir / "command.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "psi1_deg", "psi2_deg", "alpha1_target_deg", "alpha2_target_deg"])
        psi = np.degrees(cmd.shape(t))
        target = np.degrees(result.optimum.gait.shape(t))
        for k in range(t.size):
            w.writerow([f"{t[k]:.6g}"] + [f"{v:.6g}" for v in (*psi[k], *target[k])])
    paths = [path]
    if result.config.compliance == "cable":
        joints = result.joints
        if joints is None:
            body, medium = result.config.swimmer.build()
            joints = cable_joints_for_target(result.optimum.gait, result.config.G, medium, body.link_length,
                                             slack_ratio=result.config.slack_ratio)
        cable_path = out_dir / "cable_commands.csv"
        robot_commands(joints, cmd, samples_per_cycle=n).to_csv(str(cable_path))
        paths.append(cable_path)
    return paths


OUTPUTS = ("command.csv", "cable_commands.csv")


def format_summary(result: OptimizeResult) -> str:
    """Readable summary (BL per cycle, degrees)."""
    d = result.to_dict()
    lines = [f"optimal emergent gait ({d['objective']}): {d['optimal_displacement_per_cycle_bl']:.4f} BL/cycle exact "
             f"({d['optimal_first_order_displacement_per_cycle_bl']:.4f} first order), peak |alpha| "
             f"{', '.join(f'{a:.1f}' for a in d['max_abs_alpha_deg'])} deg; circle {d['circle_displacement_per_cycle_bl']:.4f}, "
             f"square {d['square_displacement_per_cycle_bl']:.4f}",
             f"  work into the medium {d['optimal_work_per_cycle_j']:.4g} J per cycle, towing efficiency "
             f"{d['optimal_towing_efficiency']:.4f}",
             f"command ({d['synthesis_method']}): {d['command_displacement_per_cycle_bl']:.4f} BL/cycle simulated, "
             f"shape RMS error {d['shape_rms_error_deg']:.2f} deg"]
    if "end_to_end_inside_box" in d:
        peak = (f"peak |alpha| {d['end_to_end_max_abs_alpha_deg']:.2f} deg (box {result.config.joint_limit_deg:g} "
                f"+ {d['end_to_end_joint_limit_tolerance_deg']:g} deg), shape RMS error "
                f"{d['end_to_end_shape_rms_error_deg']:.2f} deg")
        if d["end_to_end_inside_box"]:
            lines.append(f"end-to-end route: {d['end_to_end_displacement_per_cycle_bl']:.4f} BL/cycle simulated, {peak}")
        else:
            lines.append(f"end-to-end route: no command found inside the joint box; {peak}")
    for name, key in (("emergent", "emergent_fourier_deg"), ("command", "command_fourier_deg")):
        f = d[key]
        lines.append(f"{name} Fourier (deg): constant {np.round(f['constant'], 2).tolist()}")
        for j in range(len(f["cos"])):
            lines.append(f"  joint {j + 1} cos {np.round(f['cos'][j], 2).tolist()}")
            lines.append(f"  joint {j + 1} sin {np.round(f['sin'][j], 2).tolist()}")
    lines.append(f"({d['elapsed_s']:.1f} s)")
    return "\n".join(lines)
