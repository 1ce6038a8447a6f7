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

The sums run over the straight segments of the body (:mod:`.geometry`): on segment s the element
velocity is ``(a, b) = (gt_s . q, (gn0_s + u_e gn1_s) . q)``, and ``Phi`` gathers
``gt_s sum f_t ds + gn0_s sum f_n ds + gn1_s sum f_n u ds``. :func:`medium_pass` evaluates it
and keeps the law's Jacobian per element; :func:`medium_jacobian` assembles ``dPhi/dq`` from
moments of it (only where Newton needs a next step); :func:`generalised_force` is both, for the
outputs and the batched entry points.

The pieces receive arrays, not bundles, and make no calls: numba then needs no reference
counting in them (a function that receives a bundle and calls further pays two atomic operations
per array of it at each call).
"""

from __future__ import annotations


from numba import njit

from .bundles import MEDIUM_VISCOUS
from .geometry import chain_geometry, se2_step
from .laws import granular_law, viscous_law
from .terms import add_terms


@njit(cache=True, error_model="numpy")
def set_geometry(body, alpha, ws):
    """Geometry (per segment) of shape ``alpha`` into the workspace."""
    chain_geometry(alpha, body, ws.chain, ws.dchain, ws.backbone, ws.frame_pose, ws.seg, ws.frame)


@njit(cache=True, error_model="numpy")
def shape_velocity_part(prescribed, target, seg, segv):
    """``segv`` (S, 3): the part of ``(gt . q, gn0 . q, gn1 . q)`` from a prescribed shape
    velocity ``target`` (fixed during the solve), or 0 (compliant step: the shape velocity is an
    unknown)."""
    nseg, npar = seg.shape[1], seg.shape[2]
    for sg in range(nseg):
        a = 0.0
        b0 = 0.0
        b1 = 0.0
        if prescribed:
            for j in range(npar - 3):
                u = target[j]
                a += seg[0, sg, 3 + j] * u
                b0 += seg[1, sg, 3 + j] * u
                b1 += seg[2, sg, 3 + j] * u
        segv[sg, 0] = a
        segv[sg, 1] = b0
        segv[sg, 2] = b1


@njit(cache=True, error_model="numpy")
def medium_pass(kind, c, creep, seg, segv, ds, offsets, starts, x, r, n, lj):
    """The medium's generalised force ``r[:n] = Phi[:n]`` (law ``kind`` with coefficients ``c``,
    creep multiplier ``creep``) at unknowns ``x[:n]`` plus the fixed part ``segv``; keeps in
    ``lj`` (4, E) the lengths times the law's Jacobian (j_tt, j_tn, j_nt, j_nn) for
    :func:`medium_jacobian`. Returns the dissipation (W)."""
    nseg = seg.shape[1]
    viscous = kind == MEDIUM_VISCOUS
    c0, c1 = c[0], c[1]
    c2 = c[2] if not viscous else 0.0
    c3 = c[3] if not viscous else 0.0
    v0 = c[4] * creep if not viscous else 0.0
    for p in range(n):
        r[p] = 0.0
    diss = 0.0
    for sg in range(nseg):
        a = segv[sg, 0]
        b0 = segv[sg, 1]
        b1 = segv[sg, 2]
        for p in range(n):
            xp = x[p]
            a += seg[0, sg, p] * xp
            b0 += seg[1, sg, p] * xp
            b1 += seg[2, sg, p] * xp
        st = 0.0
        sn = 0.0
        snu = 0.0
        for e in range(starts[sg], starts[sg + 1]):
            u = offsets[e]
            b = b0 + u * b1
            if viscous:
                ft, fn, jtt, jtn, jnt, jnn = viscous_law(c0, c1, a, b)
            else:
                ft, fn, jtt, jtn, jnt, jnn = granular_law(c0, c1, c2, c3, v0, a, b)
            w = ds[e]
            wft = w * ft
            wfn = w * fn
            st += wft
            sn += wfn
            snu += wfn * u
            lj[0, e] = w * jtt
            lj[1, e] = w * jtn
            lj[2, e] = w * jnt
            lj[3, e] = w * jnn
        for p in range(n):
            r[p] += seg[0, sg, p] * st + seg[1, sg, p] * sn + seg[2, sg, p] * snu
        diss -= a * st + b0 * sn + b1 * snu  # sum_e ds (f_t a + f_n (b0 + u b1))
    return diss


@njit(cache=True, error_model="numpy")
def medium_jacobian(seg, offsets, starts, lj, n, J):
    """``J[:n, :n] = dPhi/dq`` from the segments and the ``lj`` of the last :func:`medium_pass`:
    with ``gt = g``, ``gn = h0 + u h1`` on a segment, ``sum_e (gt, gn)^T L_e (gt, gn)`` needs the
    moments ``sum l``, ``sum l u``, ``sum l_nn u^2`` of the law's Jacobian ``L_e``."""
    nseg = seg.shape[1]
    for p in range(n):
        for k in range(n):
            J[p, k] = 0.0
    for sg in range(nseg):
        mtt = 0.0
        mtn = 0.0
        mtnu = 0.0
        mnt = 0.0
        mntu = 0.0
        mnn = 0.0
        mnnu = 0.0
        mnnuu = 0.0
        for e in range(starts[sg], starts[sg + 1]):
            u = offsets[e]
            mtt += lj[0, e]
            mtn += lj[1, e]
            mtnu += lj[1, e] * u
            mnt += lj[2, e]
            mntu += lj[2, e] * u
            mnn += lj[3, e]
            mnnu += lj[3, e] * u
            mnnuu += lj[3, e] * u * u
        for p in range(n):
            g = seg[0, sg, p]
            h0 = seg[1, sg, p]
            h1 = seg[2, sg, p]
            cg = g * mtt + h0 * mnt + h1 * mntu
            ch0 = g * mtn + h0 * mnn + h1 * mnnu
            ch1 = g * mtnu + h0 * mnnu + h1 * mnnuu
            for k in range(n):
                J[p, k] += cg * seg[0, sg, k] + ch0 * seg[1, sg, k] + ch1 * seg[2, sg, k]


@njit(cache=True, error_model="numpy")
def generalised_force(ws, medium, creep, q, phi, dphi, want_jac):
    """The medium's ``phi = Phi`` (P,) at velocity ``q`` (P,) on the workspace's geometry and, with
    ``want_jac``, ``dphi = dPhi/dq`` (P, P); returns the dissipation (W)."""
    npar = phi.shape[0]
    shape_velocity_part(False, q, ws.seg, ws.segv)
    diss = medium_pass(medium.kind, medium.coefficients, creep, ws.seg, ws.segv, ws.ds, ws.offsets, ws.starts, q,
                       phi, npar, ws.lj)
    if want_jac:
        medium_jacobian(ws.seg, ws.offsets, ws.starts, ws.lj, npar, dphi)
    return diss


@njit(cache=True, error_model="numpy")
def pose_in_step(g_prev, xi_prev, hp, x, out):
    """The pose inside the step, ``g_prev exp(hp (xi_prev + xi))``, into ``out`` (3,)."""
    se2_step(g_prev, hp * (xi_prev[0] + x[0]), hp * (xi_prev[1] + x[1]), hp * (xi_prev[2] + x[2]), out)


@njit(cache=True, error_model="numpy")
def step_pose(ctx, x, out):
    """:func:`pose_in_step` of a step context."""
    pose_in_step(ctx.g_prev, ctx.xi_prev, ctx.hp, x, out)


@njit(cache=True, error_model="numpy")
def term_residual(kinds, params, g_prev, xi_prev, hp, time, x, g, tval, tjq, tjg, tja, seg, frame, n_links, L, rr,
                  r, n):
    """Add the force terms at the pose inside the step (into ``g``) on the geometry ``seg``,
    ``frame`` to ``r[:n]``; keeps their values and Jacobians in ``tval``, ``tjq``, ``tjg``,
    ``tja``."""
    npar = tval.shape[0]
    pose_in_step(g_prev, xi_prev, hp, x, g)
    for p in range(npar):
        tval[p] = 0.0
        for k in range(npar):
            tjq[p, k] = 0.0
        for k in range(3):
            tjg[p, k] = 0.0
        for k in range(npar - 3):
            tja[p, k] = 0.0
    add_terms(kinds, params, g, x, time, tval, tjq, tjg, tja, seg, frame, n_links, L, rr)
    for p in range(n):
        r[p] += tval[p]
