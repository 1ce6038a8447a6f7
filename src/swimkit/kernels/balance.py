"""The balance of generalised forces on the body, and its residual for the Newton solver.

The medium's generalised force is ``Phi = sum_e ds_e G_e^T f(G_e q)`` (net force and torque in
body axes, then the virtual-work torque conjugate to each joint angle); its power drawn from the
body is the dissipation ``-sum_e ds_e f . v``. With inertia negligible the balance is

    Phi(q; alpha) + (0, tau_joint(alpha, psi)) + sum_terms value(g, alpha, q, t) = 0,

for the compliant step (unknown ``q = (xi, alpha_dot)``, ``alpha = base + dt alpha_dot``,
Jacobian ``dPhi/dq - dt [0, 0; 0, K]`` plus the terms'; the geometric sensitivity of ``Phi`` is
iterated, not linearised), or its first three rows with ``alpha_dot`` prescribed (rigid joints;
the body velocity at a state: unknown ``xi`` only, a 3 x 3 system). Force terms see the pose
inside the step, ``g = g_prev exp(hp (xi_prev + xi))``.

:func:`medium_pass` evaluates ``Phi`` element-vectorised and keeps the law's Jacobian per element;
:func:`medium_jacobian` assembles ``dPhi/dq`` from it only where Newton needs a next step.
:func:`generalised_force` is the same sum in one pass, for the outputs and the batched entry
points.

The residual of the Newton solve (:mod:`.newton`) is composed of call-free pieces, each compiled
on its own: :func:`set_geometry`, :func:`medium_residual`, :func:`joint_residual`,
:func:`term_residual`, and the Jacobian of :func:`jacobian`. A compiled function that makes no
call lets numba drop the reference counting of the bundles it receives (two atomic operations
per array otherwise, at every call).
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import MEDIUM_VISCOUS
from .geometry import chain_geometry, se2_step
from .laws import granular_law, joint_torques, medium_law, viscous_law
from .terms import add_terms


@njit(cache=True, error_model="numpy")
def generalised_force(gt, gn, ds, medium, creep, q, phi, dphi, want_jac):
    """Fill ``phi`` (P,) and, with ``want_jac``, ``dphi = dPhi/dq`` (P, P); return the
    dissipation (W)."""
    ne, npar = gt.shape
    for p in range(npar):
        phi[p] = 0.0
        if want_jac:
            for k in range(npar):
                dphi[p, k] = 0.0
    diss = 0.0
    for e in range(ne):
        a = 0.0
        b = 0.0
        for p in range(npar):
            a += gt[e, p] * q[p]
            b += gn[e, p] * q[p]
        ft, fn, jtt, jtn, jnt, jnn = medium_law(medium, creep, a, b)
        w = ds[e]
        diss -= w * (ft * a + fn * b)
        for p in range(npar):
            phi[p] += w * (ft * gt[e, p] + fn * gn[e, p])
        if want_jac:
            for p in range(npar):
                ut = w * (jtt * gt[e, p] + jnt * gn[e, p])
                un = w * (jtn * gt[e, p] + jnn * gn[e, p])
                for k in range(npar):
                    dphi[p, k] += ut * gt[e, k] + un * gn[e, k]
    return diss


@njit(cache=True, error_model="numpy")
def set_geometry(body, alpha, ws):
    """Geometry and projections of shape ``alpha`` into the workspace (not ``ws.jac``)."""
    chain_geometry(alpha, body, ws.chain, ws.dchain, ws.pos, ws.tan, ws.backbone, ws.frame_pose, ws.gt, ws.gn,
                   ws.gtT, ws.gnT, ws.jac, False)


@njit(cache=True, error_model="numpy", inline="always")
def shape_velocity_part(prescribed, target, gtT, gnT, ab0):
    """``ab0`` (2, E): the element velocities' part from a prescribed shape velocity ``target``
    (``a0 = (G^T t)[3:] . target``, ``b0``; fixed during the solve), or 0 (compliant step: the
    shape velocity is an unknown)."""
    npar, ne = gtT.shape
    for e in range(ne):
        ab0[0, e] = 0.0
        ab0[1, e] = 0.0
    if prescribed:
        for j in range(npar - 3):
            u = target[j]
            for e in range(ne):
                ab0[0, e] += gtT[3 + j, e] * u
                ab0[1, e] += gnT[3 + j, e] * u


@njit(cache=True, error_model="numpy", inline="always")
def medium_pass(kind, c, creep, gtT, gnT, ds, ab0, vel, wf, lj, x, r, n):
    """The medium's generalised force ``r[:n] = Phi[:n]`` (law ``kind`` with coefficients ``c``)
    at unknowns ``x[:n]``; the element velocities are ``ab0 + (G^T (t, n))[:n] x``. Keeps in
    ``lj`` (4, E) the lengths times the law's Jacobian (j_tt, j_tn, j_nt, j_nn) for
    :func:`medium_jacobian`. The loops run over elements (vectorised)."""
    ne = gtT.shape[1]
    for e in range(ne):
        vel[0, e] = ab0[0, e]
        vel[1, e] = ab0[1, e]
    for p in range(n):
        xp = x[p]
        for e in range(ne):
            vel[0, e] += gtT[p, e] * xp
            vel[1, e] += gnT[p, e] * xp
    if kind == MEDIUM_VISCOUS:
        cpar, cperp = c[0], c[1]
        for e in range(ne):
            ft, fn, jtt, jtn, jnt, jnn = viscous_law(cpar, cperp, vel[0, e], vel[1, e])
            w = ds[e]
            wf[0, e] = w * ft
            wf[1, e] = w * fn
            lj[0, e] = w * jtt
            lj[1, e] = w * jtn
            lj[2, e] = w * jnt
            lj[3, e] = w * jnn
    else:
        CS, CF, cg, CL, v0 = c[0], c[1], c[2], c[3], c[4] * creep
        for e in range(ne):
            ft, fn, jtt, jtn, jnt, jnn = granular_law(CS, CF, cg, CL, v0, vel[0, e], vel[1, e])
            w = ds[e]
            wf[0, e] = w * ft
            wf[1, e] = w * fn
            lj[0, e] = w * jtt
            lj[1, e] = w * jtn
            lj[2, e] = w * jnt
            lj[3, e] = w * jnn
    for p in range(n):
        acc = 0.0
        for e in range(ne):
            acc += wf[0, e] * gtT[p, e] + wf[1, e] * gnT[p, e]
        r[p] = acc


@njit(cache=True, error_model="numpy", inline="always")
def medium_jacobian(gt, gn, lj, n, J):
    """``J[:n, :n] = dPhi/dq`` from the geometry and ``lj`` of the last :func:`medium_pass`."""
    ne = gt.shape[0]
    for p in range(n):
        for k in range(n):
            J[p, k] = 0.0
    for e in range(ne):
        ltt = lj[0, e]
        ltn = lj[1, e]
        lnt = lj[2, e]
        lnn = lj[3, e]
        for p in range(n):
            ut = ltt * gt[e, p] + lnt * gn[e, p]
            un = ltn * gt[e, p] + lnn * gn[e, p]
            for k in range(n):
                J[p, k] += ut * gt[e, k] + un * gn[e, k]


@njit(cache=True, error_model="numpy", inline="always")
def pose_in_step(g_prev, xi_prev, hp, x, out):
    """The pose inside the step, ``g_prev exp(hp (xi_prev + xi))``, into ``out`` (3,)."""
    se2_step(g_prev, hp * (xi_prev[0] + x[0]), hp * (xi_prev[1] + x[1]), hp * (xi_prev[2] + x[2]), out)


@njit(cache=True, error_model="numpy")
def step_pose(ctx, x, out):
    """:func:`pose_in_step` of a step context."""
    pose_in_step(ctx.g_prev, ctx.xi_prev, ctx.hp, x, out)


@njit(cache=True, error_model="numpy")
def compliant_geometry(base, dt, x, body, alpha, chain, dchain, pos, tan, backbone, frame_pose, gt, gn, gtT, gnT,
                       jac):
    """The shape of a compliant step at unknowns ``x``, ``alpha = base + dt alpha_dot``, and its
    geometry (:func:`~.geometry.chain_geometry`)."""
    for j in range(alpha.shape[0]):
        alpha[j] = base[j] + dt * x[3 + j]
    chain_geometry(alpha, body, chain, dchain, pos, tan, backbone, frame_pose, gt, gn, gtT, gnT, jac, False)


@njit(cache=True, error_model="numpy")
def medium_residual(kind, c, creep, gtT, gnT, ds, ab0, vel, wf, lj, x, r, n):
    """``r[:n] = Phi[:n]`` at ``x`` (:func:`medium_pass`)."""
    medium_pass(kind, c, creep, gtT, gnT, ds, ab0, vel, wf, lj, x, r, n)


@njit(cache=True, error_model="numpy")
def joint_residual(kind, K, G, amplitude, k_skin, k_cable, slack_ratio, stop, stop_stiffness, row, alpha, psi, tau,
                   kmat, r):
    """Add the joint torques at ``alpha`` and command ``psi`` to ``r[3:]`` (compliant step); keeps
    the stiffness in ``kmat`` (:func:`~.laws.joint_torques`)."""
    joint_torques(kind, K, G, amplitude, k_skin, k_cable, slack_ratio, stop, stop_stiffness, row, alpha, psi, tau,
                  kmat)
    for i in range(alpha.shape[0]):
        r[3 + i] += tau[i]


@njit(cache=True, error_model="numpy")
def term_residual(kinds, params, g_prev, xi_prev, hp, time, pos, ds, x, g, tval, tjq, tjg, r, n):
    """Add the force terms at the pose inside the step (into ``g``) to ``r[:n]``; keeps their
    values and Jacobians in ``tval``, ``tjq``, ``tjg``."""
    npar = tval.shape[0]
    pose_in_step(g_prev, xi_prev, hp, x, g)
    for p in range(npar):
        tval[p] = 0.0
        for k in range(npar):
            tjq[p, k] = 0.0
        for k in range(3):
            tjg[p, k] = 0.0
    add_terms(kinds, params, g, pos, ds, x, time, tval, tjq, tjg)
    for p in range(n):
        r[p] += tval[p]


@njit(cache=True, error_model="numpy")
def jacobian(gt, gn, lj, compliant, dt, kmat, nterms, hp, g, tjq, tjg, J, n):
    """``J[:n, :n]`` at the point of the last residual evaluation: ``dPhi/dq`` (from ``lj``),
    ``- dt K`` on the joint rows of a compliant step, the terms' ``jq + jg dg/dq`` with
    ``dg/dxi ~ hp [R(theta), 0; 0, 1]``."""
    medium_jacobian(gt, gn, lj, n, J)
    nj = kmat.shape[0]
    if compliant:
        for i in range(nj):
            for j in range(nj):
                J[3 + i, 3 + j] -= dt * kmat[i, j]
    if nterms > 0:
        cc = math.cos(g[2])
        ss = math.sin(g[2])
        for p in range(n):
            for k in range(n):
                J[p, k] += tjq[p, k]
            J[p, 0] += hp * (tjg[p, 0] * cc + tjg[p, 1] * ss)
            J[p, 1] += hp * (-tjg[p, 0] * ss + tjg[p, 1] * cc)
            J[p, 2] += hp * tjg[p, 2]
