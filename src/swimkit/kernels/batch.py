"""Batched entry points of the laws and the geometry, for the friendly objects that wrap them.

Each loops over a flat batch (M states) and fills preallocated outputs; the functions that may
run on threads release the GIL.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .balance import generalised_force, set_geometry
from .geometry import chain_geometry, element_geometry
from .laws import cable_region, joint_energy_law, joint_law, medium_law
from .linalg import solve_small
from .stepper import workspace
from .terms import add_terms


@njit(cache=True, nogil=True)
def geometry_batch(alphas, body, pos, tan, jac, backbone, frame_pose):
    """Chain geometry of shapes (M, nj) into (M, E, 2), (M, E, 2), (M, E, 2, P), (M, N + 1, 2), (M, 3)."""
    ws = workspace(body, 1.0)
    for m in range(alphas.shape[0]):
        chain_geometry(alphas[m], body, ws.chain, ws.dchain, backbone[m], frame_pose[m], ws.seg, ws.frame)
        element_geometry(ws.seg, ws.frame, ws.offsets, ws.starts, pos[m], tan[m], jac[m])


@njit(cache=True)
def medium_law_batch(medium, creep, a, b, out):
    """The medium's law at velocities (a, b) (M,), into ``out`` (6, M): f_t, f_n, j_tt, j_tn, j_nt, j_nn."""
    for m in range(a.shape[0]):
        ft, fn, jtt, jtn, jnt, jnn = medium_law(medium, creep, a[m], b[m])
        out[0, m] = ft
        out[1, m] = fn
        out[2, m] = jtt
        out[3, m] = jtn
        out[4, m] = jnt
        out[5, m] = jnn


@njit(cache=True)
def joint_law_batch(joints, rows, alpha, psi, tau, kmat):
    """Joint torque (M, nj) and stiffness (M, nj, nj) of states (M, nj) in batch rows ``rows`` (M,)."""
    for m in range(alpha.shape[0]):
        joint_law(joints, rows[m], alpha[m], psi[m], tau[m], kmat[m])


@njit(cache=True)
def joint_energy_batch(joints, rows, alpha, psi, act, energy):
    """Elastic energy (M,) J and actuator torques (M, n_act) N m of states (M, nj) in batch rows ``rows``."""
    for m in range(alpha.shape[0]):
        energy[m] = joint_energy_law(joints, rows[m], alpha[m], psi[m], act[m])


@njit(cache=True)
def cable_region_batch(G, amplitude, slack_ratio, psi, lo, hi):
    """Compliant regions (M, nj) of commands ``psi`` (M, nj) at compliances ``G`` (M,)."""
    for m in range(psi.shape[0]):
        for i in range(psi.shape[1]):
            lo[m, i], hi[m, i] = cable_region(G[m], amplitude[i], slack_ratio, psi[m, i])


@njit(cache=True)
def terms_batch(terms, body, g, alpha, q, t, value, jq, jg):
    """Force terms at poses (M, 3), shapes (M, nj), velocities (M, P), times (M,): value (M, P),
    jq (M, P, P), jg (M, P, 3)."""
    ws = workspace(body, 1.0)
    for m in range(alpha.shape[0]):
        set_geometry(body, alpha[m], ws)
        value[m] = 0.0
        jq[m] = 0.0
        jg[m] = 0.0
        add_terms(terms.kinds, terms.params, g[m], q[m], t[m], value[m], jq[m], jg[m])


@njit(cache=True, nogil=True)
def generalised_force_batch(b0, b1, body, medium, alphas, qs, phi, dphi, diss, want_jac):
    """The medium's generalised force (M, P), its Jacobian (M, P, P) and dissipation (M,)."""
    ws = workspace(body, 1.0)
    for m in range(b0, b1):
        set_geometry(body, alphas[m], ws)
        diss[m] = generalised_force(ws, medium, 1.0, qs[m], phi[m], dphi[m], want_jac)


@njit(cache=True, nogil=True)
def linear_connection(b0, b1, body, medium, alphas, A, status):
    """For a linear medium: ``A = -M_xixi^-1 M_xialpha`` (M, 3, nj) from the drag matrix
    ``M = dPhi/dq`` at each shape; status 1 where ``M_xixi`` is singular."""
    nj = alphas.shape[1]
    npar = 3 + nj
    ws = workspace(body, 1.0)
    q = np.zeros(npar)
    M3 = np.empty((3, 3))
    col = np.empty(3)
    out = np.empty(3)
    lu = np.empty((3, 3))
    x = np.empty(3)
    for m in range(b0, b1):
        set_geometry(body, alphas[m], ws)
        generalised_force(ws, medium, 1.0, q, ws.r, ws.J, True)
        for i in range(3):
            for k in range(3):
                M3[i, k] = ws.J[i, k]
        status[m] = 0
        for j in range(nj):
            for i in range(3):
                col[i] = -ws.J[i, 3 + j]
            if not solve_small(M3, col, out, lu, x, 3):
                status[m] = 1
            for i in range(3):
                A[m, i, j] = out[i]
