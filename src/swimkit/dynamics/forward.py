"""Forward dynamics: from a commanded gait psi(t) to the emergent shape alpha(t) and the pose g(t).

At each instant the N + 2 unknowns ``q = (xi, alpha_dot)`` satisfy the medium's force and torque
balance on the whole body (3 equations) and the joint balance ``torque(alpha, psi) = tau_env``
(N - 1 equations; ``tau_env = -Q``, the virtual-work torque of the medium). Written as
``Phi(q; alpha) + (0, torque(alpha, psi)) + external = 0``.

Time stepping (implicit, for stiff joints): BDF2 by default (backward Euler on the first step),

    alpha_{n+1} = (4 alpha_n - alpha_{n-1}) / 3 + (2 / 3) h alpha_dot_{n+1},

with the balance imposed at ``t_{n+1}`` with the geometry at ``alpha_{n+1}``; the step is solved by
Newton's method on ``q_{n+1}`` whose Jacobian holds the medium's ``dPhi/dq`` and the joint
stiffness term ``-beta h dtau/dalpha`` (the geometric sensitivity is iterated, not linearised).
The pose follows ``g_dot = g xi`` by the trapezoidal exponential
``g_{n+1} = g_n exp(h (xi_n + xi_{n+1}) / 2)``. Rigid joints take the prescribed-shape path.

The step loop is batched: a joint model with B parameter sets (e.g. a sweep over G) and/or B
commands advance together in one vectorised computation.
"""

from __future__ import annotations

import warnings
from typing import Callable

import numpy as np

from ..errors import ConvergenceError, InputError
from ..gaits.base import Gait
from ..geometry import se2
from ..geometry.body import Body
from ..joints.base import JointModel
from ..joints.cable import CableJoints
from ..media.base import Medium
from ..mechanics.balance import DEFAULT_TOL, body_velocity_at, residual_scale
from ..mechanics.forces import generalised_force
from ..mechanics.newton import solve_batched, solve_newton
from ..provenance import provenance
from ..validation import check_finite_result, check_int
from .trajectory import Trajectory

METHODS = ("bdf2", "euler")
ENGINES = ("auto", "numpy", "numba")

#: External generalised-force contributions (e.g. obstacle contact): f(alpha, q) -> (value, dvalue/dq),
#: shapes (B, P) and (B, P, P), added to the balance without touching the solver.
ExternalForce = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def _commands(command: Gait | list[Gait], t: np.ndarray, batch: int) -> tuple[np.ndarray, np.ndarray]:
    """psi and psi_dot (B, n, n_joints) for one command broadcast over the batch, or one per row."""
    if isinstance(command, (list, tuple)):
        if len(command) != batch:
            raise InputError(f"got {len(command)} commands for a batch of {batch}")
        return (np.stack([c.shape(t) for c in command]), np.stack([c.velocity(t) for c in command]))
    psi = command.shape(t)
    return np.broadcast_to(psi, (batch,) + psi.shape).copy(), np.broadcast_to(
        command.velocity(t), (batch,) + psi.shape).copy()


def simulate(body: Body, medium: Medium, joints: JointModel, command: Gait | list[Gait],
             cycles: int = 7, steps_per_cycle: int = 200, alpha0: np.ndarray | None = None,
             method: str = "bdf2", tol: float = DEFAULT_TOL, batch: int | None = None,
             external: ExternalForce | None = None, progress: Callable[[int, int], None] | None = None,
             engine: str = "auto") -> Trajectory:
    """Simulate a swimmer driven by ``command`` through ``joints`` in ``medium``.

    Parameters
    ----------
    body : Body
        The swimmer (``n_joints`` joints).
    medium : Medium
        The medium.
    joints : JointModel
        Joint model, possibly batched over B parameter sets.
    command : Gait or list of Gait
        Commanded joint angles psi(t) (one, or one per batch row).
    cycles : int
        Number of command periods to simulate (the paper: 7).
    steps_per_cycle : int
        Time steps per period.
    alpha0 : array (n_joints,) or (B, n_joints), optional
        Initial emergent shape, rad; default ``psi(0)``.
    method : {"bdf2", "euler"}
        Implicit time stepper.
    tol : float
        Relative tolerance of each step's nonlinear solve.
    batch : int, optional
        Batch size when neither the joints nor the command list fix it.
    external : callable, optional
        Extra generalised force ``f(alpha, q) -> (value, dvalue/dq)``, e.g. contact.
    progress : callable, optional
        ``progress(step, n_steps)`` called after each step (the compiled engine calls it per chunk
        of steps).
    engine : {"auto", "numpy", "numba"}
        ``"numba"``: the compiled time loop of :mod:`swimkit.kernels` (viscous or granular media,
        linear-spring or cable joints, no external force); ``"numpy"``: the reference path here;
        ``"auto"``: the compiled loop where it applies.

    Returns
    -------
    Trajectory
    """
    check_int("cycles", cycles, 1, 10000)
    check_int("steps_per_cycle", steps_per_cycle, 8, 10**6)
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {ENGINES}, got {engine!r}")
    sizes = {s for s in (joints.batch_size, len(command) if isinstance(command, (list, tuple)) else None, batch)
             if s is not None}
    if len(sizes) > 1:
        raise InputError(f"inconsistent batch sizes {sorted(sizes)}")
    nb = sizes.pop() if sizes else 1
    period = (command[0] if isinstance(command, (list, tuple)) else command).period
    nj = body.n_joints
    n = cycles * steps_per_cycle
    h = period / steps_per_cycle
    t = np.arange(n + 1) * h
    psi, psi_dot = _commands(command, t, nb)
    if psi.shape[-1] != nj:
        raise InputError(f"command has {psi.shape[-1]} joints, body has {nj}")

    alpha = np.empty((nb, n + 1, nj))
    alpha_dot = np.empty((nb, n + 1, nj))
    xi = np.empty((nb, n + 1, 3))
    torques = np.empty((nb, n + 1, nj))
    dissipation = np.empty((nb, n + 1))
    speed = float(np.max(np.abs(psi_dot))) * body.link_length if psi_dot.size else 1.0
    force_scale = residual_scale(body, medium, speed)

    if joints.is_rigid:
        if alpha0 is not None:
            raise InputError("alpha0 cannot be set for rigid joints: the shape is the command")
        geometry = body.geometry(psi.reshape(-1, nj))
        ad = psi_dot.reshape(-1, nj)
        xs = body_velocity_at(body, medium, psi.reshape(-1, nj), ad, tol, engine, geometry=geometry)
        gf = generalised_force(geometry, medium, np.concatenate([xs, ad], axis=1))
        alpha[:], alpha_dot[:], xi[:] = psi, psi_dot, xs.reshape(nb, n + 1, 3)
        torques[:] = -gf.value[:, 3:].reshape(nb, n + 1, nj)
        dissipation[:] = -np.einsum("bek,bek,e->b", gf.element_forces, gf.element_velocities,
                                    geometry.lengths).reshape(nb, n + 1)
    else:
        a0 = psi[:, 0] if alpha0 is None else np.broadcast_to(np.asarray(alpha0, float), (nb, nj))
        alpha[:, 0] = a0
        tau_scale = float(np.max(np.abs(joints.stiffness(a0, psi[:, 0])))) * max(float(np.max(np.abs(psi))), 0.1)
        scale = np.concatenate([force_scale, np.full(nj, max(tau_scale, force_scale[2] * 1e-3))])
    engine_used = "numpy"
    compiled_ok = False
    if not joints.is_rigid and _compiled(engine, medium, joints, external):
        from ..kernels.driver import integrate_compliant

        try:
            qs, torques[:], dissipation[:] = integrate_compliant(body, medium, joints, alpha, psi, psi_dot[:, 0], h,
                                                                 method, tol, force_scale, scale, progress)
            xi[:], alpha_dot[:] = qs[..., :3], qs[..., 3:]
            compiled_ok, engine_used = True, "numba"
        except ConvergenceError as err:
            if engine == "numba":
                raise
            # The compiled loop has continuation in v0 but no substeps; the reference path has both.
            # Its result is as converged; the switch is recorded in the provenance and warned about.
            engine_used = f"numpy (the compiled loop did not converge: {err})"
            warnings.warn(f"simulate: compiled loop did not converge ({err}); rerunning on the numpy "
                          "path with substeps", RuntimeWarning, stacklevel=2)
            alpha[:, 1:] = 0.0
    if not joints.is_rigid and not compiled_ok:
        # Rigid-body guess for the first step: alpha_dot = psi_dot(0).
        q = np.concatenate([body_velocity_at(body, medium, a0, psi_dot[:, 0], tol, "numpy", geometry=body.geometry(a0)),
                            psi_dot[:, 0]], axis=1)
        q_prev = q
        qs = np.empty((nb, n + 1, 3 + nj))
        for k in range(n):
            if method == "euler" or k == 0:
                base, beta = alpha[:, k], 1.0
            else:
                base, beta = (4.0 * alpha[:, k] - alpha[:, k - 1]) / 3.0, 2.0 / 3.0
            q_guess = q if k == 0 else 2 * q - q_prev
            q_prev = q
            try:
                q = _solve_step(body, medium, joints, external, base, beta * h, psi[:, k + 1], q_guess, scale, tol,
                                fallback=q)
                alpha[:, k + 1] = base + beta * h * q[:, 3:]
            except ConvergenceError:
                # A violent event (a cable snapping taut) within one step: cross it with backward-Euler
                # substeps, the command interpolated linearly over the step.
                alpha[:, k + 1], q = _substeps(body, medium, joints, external, alpha[:, k], psi[:, k],
                                               psi[:, k + 1], h, q, scale, tol)
            qs[:, k + 1] = q
            if progress is not None:
                progress(k + 1, n)
        # The balance at an imposed initial shape is not solved on its own (with the cables exactly
        # at their length it is singular); the first instant takes the first step's velocities.
        qs[:, 0] = qs[:, 1]
        xi[:], alpha_dot[:] = qs[..., :3], qs[..., 3:]
        geometry = body.geometry(alpha.reshape(-1, nj))
        gf = generalised_force(geometry, medium, qs.reshape(-1, 3 + nj))
        torques[:] = -gf.value[:, 3:].reshape(nb, n + 1, nj)
        dissipation[:] = -np.einsum("bek,bek,e->b", gf.element_forces, gf.element_velocities,
                                    geometry.lengths).reshape(nb, n + 1)

    check_finite_result("emergent shape", alpha)
    steps = 0.5 * h * (xi[:, :-1] + xi[:, 1:])
    pose = se2.integrate_body_velocity(steps, 1.0)
    engagement = joints.engagement(alpha, psi) if isinstance(joints, CableJoints) else None
    attrs = provenance(body=body, medium=medium, joints=joints,
                       command=[c.describe() for c in command] if isinstance(command, (list, tuple)) else command,
                       cycles=cycles, steps_per_cycle=steps_per_cycle, method=method, tol=tol,
                       frame=body.frame, engine=engine_used)
    return Trajectory(t=t, psi=psi, alpha=alpha, alpha_dot=alpha_dot, xi=xi, pose=pose, joint_torques=torques,
                      dissipation=dissipation, engagement=engagement, period=period,
                      steps_per_cycle=steps_per_cycle, body_length=body.body_length, provenance=attrs, body=body,
                      medium=medium, joints=joints, command=tuple(command) if isinstance(command, list) else command)


#: Continuation in v0 when Newton stalls: stages of v0 * RATIO**k, k = STAGES .. 0.
CONTINUATION_STAGES = 6
CONTINUATION_RATIO = 3.0

#: Substep counts tried, in turn, when a time step's Newton solve fails.
SUBSTEPS = (4, 16, 64)


def _substeps(body: Body, medium: Medium, joints: JointModel, external: ExternalForce | None,
              alpha0: np.ndarray, psi0: np.ndarray, psi1: np.ndarray, h: float, q0: np.ndarray,
              scale: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Advance one step of length h by m backward-Euler substeps (m from :data:`SUBSTEPS`)."""
    for i, m in enumerate(SUBSTEPS):
        a, q = alpha0, q0
        try:
            for k in range(1, m + 1):
                p = psi0 + (k / m) * (psi1 - psi0)
                q = _solve_step(body, medium, joints, external, a, h / m, p, q, scale, tol)
                a = a + (h / m) * q[:, 3:]
            return a, q
        except ConvergenceError:
            if i == len(SUBSTEPS) - 1:
                raise
    raise AssertionError("unreachable")


def _compiled(engine: str, medium: Medium, joints: JointModel, external: ExternalForce | None) -> bool:
    """Whether the compliant time loop runs on the compiled kernels (``engine`` of :func:`simulate`)."""
    if engine == "numpy":
        return False
    from ..kernels.driver import supports

    ok = external is None and supports(medium, joints)
    if engine == "numba" and not ok:
        raise InputError("engine 'numba' supports ViscousMedium or GranularMedium with LinearSpring or "
                         "CableJoints and no external force; use engine='numpy'")
    return ok


def _balance_residual(body: Body, medium: Medium, joints: JointModel, external: ExternalForce | None,
                      alpha: np.ndarray, psi: np.ndarray, q: np.ndarray, dalpha_dq: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Residual of the full balance and its Jacobian in q at shape alpha (alpha moves with q by
    ``dalpha/dalpha_dot = dalpha_dq``)."""
    geometry = body.geometry(alpha)
    gf = generalised_force(geometry, medium, q)
    r = gf.value.copy()
    J = gf.jacobian.copy()
    r[:, 3:] += joints.torque(alpha, psi)
    if dalpha_dq:
        J[:, 3:, 3:] -= dalpha_dq * joints.stiffness(alpha, psi)
    if external is not None:
        ev, ej = external(alpha, q)
        r += ev
        J += ej
    return r, J


def _solve_step(body: Body, medium: Medium, joints: JointModel, external: ExternalForce | None,
                base: np.ndarray, dt: float, psi: np.ndarray,
                q0: np.ndarray, scale: np.ndarray, tol: float, fallback: np.ndarray | None = None) -> np.ndarray:
    """Solve one implicit step: unknown q with alpha = base + dt * alpha_dot."""

    def residual(qr: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a = base[rows] + dt * qr[:, 3:]
        return _balance_residual(body, medium, joints.take(rows), external, a, psi[rows], qr, dt)

    # Starting guesses in turn: the extrapolated one, the previous step's, and rest (q = 0, where
    # the regularised granular law is smooth). Each result is a converged solution.
    guesses = [q0] + ([fallback] if fallback is not None else []) + [np.zeros_like(q0)]
    for guess in guesses:
        try:
            q, _ = solve_batched(residual, guess, scale, tol=tol, what="compliant balance step")
            return q
        except ConvergenceError:
            pass
    # Continuation in the creep speed: the law is smooth for a large v0; shrink it to the medium's.
    v0 = getattr(medium, "v0", None)
    if v0 is None or not hasattr(medium, "with_creep_speed"):
        raise ConvergenceError("compliant balance step: Newton did not converge from any starting guess")
    q = q0
    for k in range(CONTINUATION_STAGES, -1, -1):
        stage = medium.with_creep_speed(v0 * CONTINUATION_RATIO**k)

        def stage_residual(qr: np.ndarray, rows: np.ndarray, stage=stage) -> tuple[np.ndarray, np.ndarray]:
            a = base[rows] + dt * qr[:, 3:]
            return _balance_residual(body, stage, joints.take(rows), external, a, psi[rows], qr, dt)

        q, _ = solve_newton(stage_residual, lambda x, rows, f=stage_residual: f(x, rows)[0], q, scale,
                            tol=tol if k == 0 else max(tol, 1e-6),
                            what="compliant balance step (continuation in v0)")
    return q
