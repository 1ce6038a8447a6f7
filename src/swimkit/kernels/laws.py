"""The constitutive laws, written once: the media's resistive forces and the joints' torques.

Media act per element in the element's (t, n) basis: ``a = v . t``, ``b = v . n`` (m/s, ``n``
the tangent turned by +90 degrees); the law returns the force per length ``(f_t, f_n)`` (N/m) on
the body and its Jacobian ``(j_tt, j_tn, j_nt, j_nn)`` (N s/m^2).

* viscous RFT: ``f_t = -c_par a``, ``f_n = -c_perp b``;
* granular RFT (Maladen et al. 2009, rate independent), with ``rho = |v|``, creep-regularised by
  ``s = sqrt(rho^2 + v0^2)``, ``c = cot gamma0`` and ``q = sqrt(rho^2 + c^2 b^2)``:
  ``f_t = -C_F a / s - C_L a |a| / ((rho + |b|) s)`` and ``f_n = -C_F b / s - C_S c b rho / (s q)``.

The creep speed used is ``v0 * creep`` (``creep`` > 1 during continuation, 1 otherwise).

Joints return the torque each joint delivers in the +alpha sense (N m) and the stiffness
``-d tau / d alpha`` (N m/rad): a linear series spring ``K (psi - alpha)``, or the paper's cable
scheme (skin ``-k_skin alpha`` plus one-sided cable springs past the compliant region
``[alpha_min(psi), alpha_max(psi)]``), either with optional hard stops at ``+-stop`` and an
optional actuator torque limit ``tau_max`` (:func:`torque_limit`); :func:`joint_energy` is the
potential of the same laws (the elastic energy of springs, skin, cables and stops) and the
actuators' torques conjugate to the command, for the energetics (without the torque limit).

The media's laws are scalar functions of plain numbers (:func:`viscous_law`, :func:`granular_law`),
inlined into the element loops of the balance; :func:`joint_torques` takes the joint bundle's
fields; :func:`medium_law` and :func:`joint_law` read the bundles. No division can
meet a zero denominator (``s >= v0 > 0``, the others are floored), hence ``error_model="numpy"``.
"""

from __future__ import annotations

import math

from numba import njit

from .bundles import JOINT_SPRING, MEDIUM_VISCOUS

_TINY = 1e-150
_TINY2 = _TINY * _TINY


@njit(cache=True, error_model="numpy", inline="always")
def viscous_law(c_par, c_perp, a, b):
    """``(f_t, f_n, j_tt, j_tn, j_nt, j_nn)`` of viscous RFT at element velocity (a, b)."""
    return -c_par * a, -c_perp * b, -c_par, 0.0, 0.0, -c_perp


@njit(cache=True, error_model="numpy", inline="always")
def granular_law(CS, CF, cg, CL, v0, a, b):
    """``(f_t, f_n, j_tt, j_tn, j_nt, j_nn)`` of granular RFT (``cg = cot gamma0``, ``v0`` the creep
    speed in use) at element velocity (a, b)."""
    rho2 = a * a + b * b
    s2 = rho2 + v0 * v0
    inv_s = 1.0 / math.sqrt(s2)
    inv_s2 = 1.0 / s2
    w = CF * inv_s
    ft = -w * a
    fn = -w * b
    w3 = w * inv_s2
    ab = w3 * a * b
    jtt = -w + w3 * a * a
    jtn = ab
    jnt = ab
    jnn = -w + w3 * b * b
    if CS > 0:
        rho = math.sqrt(rho2)
        q2 = max(rho2 + (cg * cg) * (b * b), _TINY2)
        inv_q2 = 1.0 / q2
        base = (CS * cg) * rho * inv_s * math.sqrt(inv_q2)
        Cg = base * b
        inv_rho2 = 1.0 / max(rho2, _TINY2)
        common = inv_rho2 - inv_s2 - inv_q2
        fn = fn - Cg
        jnt = jnt - Cg * a * common
        jnn = jnn - base - Cg * b * (common - (cg * cg) * inv_q2)
    if CL > 0:
        rho = math.sqrt(rho2)
        rho_safe = max(rho, _TINY)
        absb = abs(b)
        den = max(rho + absb, _TINY)
        k = a * abs(a) / (den * math.sqrt(s2))
        sb = 1.0 if b > 0 else (-1.0 if b < 0 else 0.0)
        dk_da = 2.0 * abs(a) * inv_s / den - k * (a / rho_safe) / den - k * a * inv_s2
        dk_db = -k * (b / rho_safe + sb) / den - k * b * inv_s2
        ft = ft - CL * k
        jtt = jtt - CL * dk_da
        jtn = jtn - CL * dk_db
    return ft, fn, jtt, jtn, jnt, jnn


@njit(cache=True, error_model="numpy")
def medium_law(medium, creep, a, b):
    """``(f_t, f_n, j_tt, j_tn, j_nt, j_nn)`` of the medium for one element velocity (a, b)."""
    c = medium.coefficients
    if medium.kind == MEDIUM_VISCOUS:
        return viscous_law(c[0], c[1], a, b)
    return granular_law(c[0], c[1], c[2], c[3], c[4] * creep, a, b)


@njit(cache=True, error_model="numpy", inline="always")
def cable_region(G, amplitude, slack_ratio, psi):
    """Compliant region ``(alpha_min, alpha_max)`` rad of one joint at command ``psi`` (rad):
    ``gamma = (2 G - 1) A_psi``, ``m = min(A_psi, gamma)``, ``c = l0 / r``;
    ``alpha_min = psi if psi >= gamma else m - c (gamma - psi)`` and
    ``alpha_max = psi if psi <= -gamma else -m + c (gamma + psi)`` (the paper's Eq. gcable)."""
    g = (2.0 * G - 1.0) * amplitude
    m = min(amplitude, g)
    lo = psi if psi >= g else m - slack_ratio * (g - psi)
    hi = psi if psi <= -g else -m + slack_ratio * (g + psi)
    return lo, hi


@njit(cache=True, error_model="numpy")
def spring_torques(K, row, alpha, psi, tau, kmat):
    """The linear series springs of batch row ``row``: ``tau = K (psi - alpha)``, ``kmat = K``."""
    nj = alpha.shape[0]
    for i in range(nj):
        acc = 0.0
        for j in range(nj):
            acc += K[row, i, j] * (psi[j] - alpha[j])
            kmat[i, j] = K[row, i, j]
        tau[i] = acc


@njit(cache=True, error_model="numpy")
def cable_torques(G, amplitude, k_skin, k_cable, slack_ratio, row, alpha, psi, tau, kmat):
    """The cable scheme of batch row ``row``: skin ``-k_skin alpha`` plus a one-sided cable spring
    ``k_cable`` outside the compliant region of :func:`cable_region`."""
    nj = alpha.shape[0]
    ks, kc = k_skin, k_cable
    Gr = G[row]
    for i in range(nj):
        for j in range(nj):
            kmat[i, j] = 0.0
        lo, hi = cable_region(Gr, amplitude[i], slack_ratio, psi[i])
        al = alpha[i]
        tau[i] = -ks * al + kc * max(lo - al, 0.0) - kc * max(al - hi, 0.0)
        k = ks
        if al < lo:
            k += kc
        if al > hi:
            k += kc
        kmat[i, i] = k


@njit(cache=True, error_model="numpy")
def joint_stops(stop, stop_stiffness, alpha, tau, kmat):
    """Hard stops at ``+-stop`` rad (``stop`` > 0): one-sided springs of ``stop_stiffness``."""
    for i in range(alpha.shape[0]):
        al = alpha[i]
        if al > stop:
            tau[i] -= stop_stiffness * (al - stop)
            kmat[i, i] += stop_stiffness
        elif al < -stop:
            tau[i] += stop_stiffness * (-stop - al)
            kmat[i, i] += stop_stiffness


#: The saturation is exact below ``(1 - SAT_BAND) tau_max`` (:func:`torque_limit`).
SAT_BAND = 0.05


@njit(cache=True, error_model="numpy", inline="always")
def saturate(x):
    """Smooth unit saturation ``(S(x), S'(x))``: ``S = x`` for ``|x| <= 1 - SAT_BAND``, beyond it
    ``sign(x) (1 - SAT_BAND exp(-(|x| - 1 + SAT_BAND) / SAT_BAND))`` (C1, tends to +-1)."""
    x0 = 1.0 - SAT_BAND
    ax = abs(x)
    if ax <= x0:
        return x, 1.0
    e = math.exp(-(ax - x0) / SAT_BAND)
    v = 1.0 - SAT_BAND * e
    return (v if x > 0 else -v), e


@njit(cache=True, error_model="numpy")
def torque_limit(kind, k_skin, tau_max, alpha, tau, kmat):
    """Saturate the torque the actuators deliver at ``tau_max`` N m (in place): the series servo of
    a position-controlled motor in its stiff limit delivers ``tau_max S(tau_motor / tau_max)``
    (:func:`saturate`). The motor's share is the whole torque of a series spring and the cable
    part of the cable scheme (the skin ``-k_skin alpha`` acts between the links, beside it)."""
    nj = alpha.shape[0]
    for i in range(nj):
        skin = -k_skin * alpha[i] if kind != JOINT_SPRING else 0.0
        kskin = k_skin if kind != JOINT_SPRING else 0.0
        tm = tau[i] - skin
        sv, ds = saturate(tm / tau_max)
        tau[i] = skin + tau_max * sv
        for j in range(nj):
            km = kmat[i, j] - (kskin if i == j else 0.0)
            kmat[i, j] = km * ds + (kskin if i == j else 0.0)


@njit(cache=True, error_model="numpy")
def joint_torques(kind, K, G, amplitude, k_skin, k_cable, slack_ratio, stop, stop_stiffness, row, alpha, psi,
                  tau, kmat, tau_max=0.0):
    """Torque ``tau`` (nj,) N m and stiffness ``kmat`` (nj, nj) N m/rad of batch row ``row`` of the
    joint law with the fields of :class:`~swimkit.kernels.bundles.JointSpec`."""
    if kind == JOINT_SPRING:
        spring_torques(K, row, alpha, psi, tau, kmat)
    else:
        cable_torques(G, amplitude, k_skin, k_cable, slack_ratio, row, alpha, psi, tau, kmat)
    if tau_max > 0.0:
        torque_limit(kind, k_skin, tau_max, alpha, tau, kmat)
    if stop > 0.0:
        joint_stops(stop, stop_stiffness, alpha, tau, kmat)


@njit(cache=True, error_model="numpy")
def joint_law(joints, row, alpha, psi, tau, kmat):
    """Torque ``tau`` (nj,) N m and stiffness ``kmat`` (nj, nj) N m/rad of batch row ``row``."""
    joint_torques(joints.kind, joints.K, joints.G, joints.amplitude, joints.k_skin, joints.k_cable,
                  joints.slack_ratio, joints.stop, joints.stop_stiffness, row, alpha, psi, tau, kmat, joints.tau_max)


@njit(cache=True, error_model="numpy")
def joint_energy(kind, K, G, amplitude, k_skin, k_cable, slack_ratio, stop, stop_stiffness, row, alpha, psi,
                 act):
    """Elastic energy (J) stored in the joints of batch row ``row`` at ``alpha``, ``psi``, and the
    actuators' generalised torques ``act`` (N m), each conjugate to its joint's command.

    The potential ``E(alpha, psi)`` of the torque law of :func:`joint_torques`
    (``tau = -dE/dalpha``): a linear spring ``E = (psi - alpha) . K (psi - alpha) / 2`` (K
    symmetric), with one actuator per joint, ``act_i = (K (psi - alpha))_i``; the cable scheme
    ``E = sum_i k_skin alpha_i^2 / 2 + k_cable (x_l^2 + x_r^2) / 2`` with the taut cables'
    stretches ``x_l = max(alpha - alpha_max, 0)``, ``x_r = max(alpha_min - alpha, 0)``, two
    actuators per joint (left ``act[2 i]``, right ``act[2 i + 1]``), ``act = dE_cable/dpsi``:
    ``-k_cable x_l d alpha_max/d psi`` and ``k_cable x_r d alpha_min/d psi`` (the slopes are 1 on
    the exact branch of Eq. gcable and the slack ratio on the paid-out one). Stops add
    ``stop_stiffness (|alpha| - stop)^2 / 2`` past them (passive). The actuators' power is
    ``act . psi_dot = dE/dt + tau . alpha_dot``."""
    nj = alpha.shape[0]
    energy = 0.0
    if kind == JOINT_SPRING:
        for i in range(nj):
            acc = 0.0
            for j in range(nj):
                acc += K[row, i, j] * (psi[j] - alpha[j])
            act[i] = acc
            energy += 0.5 * (psi[i] - alpha[i]) * acc
    else:
        Gr = G[row]
        for i in range(nj):
            lo, hi = cable_region(Gr, amplitude[i], slack_ratio, psi[i])
            g = (2.0 * Gr - 1.0) * amplitude[i]
            d_lo = 1.0 if psi[i] >= g else slack_ratio
            d_hi = 1.0 if psi[i] <= -g else slack_ratio
            al = alpha[i]
            xl = max(al - hi, 0.0)
            xr = max(lo - al, 0.0)
            act[2 * i] = -k_cable * xl * d_hi
            act[2 * i + 1] = k_cable * xr * d_lo
            energy += 0.5 * k_skin * al * al + 0.5 * k_cable * (xl * xl + xr * xr)
    if stop > 0.0:
        for i in range(nj):
            over = abs(alpha[i]) - stop
            if over > 0.0:
                energy += 0.5 * stop_stiffness * over * over
    return energy


@njit(cache=True, error_model="numpy")
def joint_energy_law(joints, row, alpha, psi, act):
    """:func:`joint_energy` of batch row ``row`` with the fields of the joint bundle."""
    return joint_energy(joints.kind, joints.K, joints.G, joints.amplitude, joints.k_skin, joints.k_cable,
                        joints.slack_ratio, joints.stop, joints.stop_stiffness, row, alpha, psi, act)


# --- spool servos: each cable reeled by its own position-controlled, non-back-drivable motor ---

#: Iterations of the spool's local backward-Euler solve (safeguarded Newton; 3 to 6 are typical).
SPOOL_MAX_ITER = 60


@njit(cache=True, error_model="numpy", inline="always")
def soft_relu(x, eps):
    """C1 rounded ``max(x, 0)`` and its slope: exact outside ``|x| < eps``, ``(x + eps)^2 / (4 eps)``
    inside."""
    if x >= eps:
        return x, 1.0
    if x <= -eps:
        return 0.0, 0.0
    return (x + eps) * (x + eps) / (4.0 * eps), (x + eps) / (2.0 * eps)


@njit(cache=True, error_model="numpy", inline="always")
def spool_rate(s, alpha, s_cmd, k_cable, servo):
    """Pay-out rate ``v`` (rad/s) of a spool whose cable bounds the joint from above at ``s`` (the
    cable is taut for ``alpha > s``; reeling in lowers ``s``), commanded to ``s_cmd``; returns
    ``(v, dv/ds, dv/dalpha, tension torque)``.

    The position loop asks ``u = w S(kp (s_cmd - s) / w)`` (:func:`saturate`, ``w`` the no-load
    rate); the motor's envelope allows no rate below the floor ``v_f(tau) = -w (1 - tau /
    tau_stall)_+ + (tau - tau_bd)_+ / c_bd`` of the cable's torque ``tau = k_cable (alpha - s)_+``:
    the torque-speed line while reeling in, holding (stalled) between stall and back-drive, paid
    out past back-drive. ``v = max(u, v_f)``, C1: the corners of ``v_f`` rounded over ``band``
    of their torque, the max by a one-sided ramp of width ``band w`` (exactly ``v_f`` wherever the
    envelope binds; ``u - band w / 2`` wherever the loop is free)."""
    w = servo[0]
    ts = servo[1]
    tb = servo[2]
    cb = servo[3]
    kp = servo[4]
    band = servo[5]
    sv, ds = saturate(kp * (s_cmd - s) / w)
    u = w * sv
    du_ds = -kp * ds
    stretch = alpha - s
    taut = stretch > 0.0
    tau = k_cable * stretch if taut else 0.0
    f1, d1 = soft_relu(1.0 - tau / ts, band)
    f2, d2 = soft_relu((tau - tb) / tb, band)
    vf = -w * f1 + (tb / cb) * f2
    dvf = w * d1 / ts + d2 / cb
    # v = v_f + rho(u - v_f), rho the C1 ramp: 0 below 0 (the envelope binds: exactly v_f, so a
    # stalled spool holds without creep), x^2 / (2 eps) up to eps, x - eps / 2 beyond (tracking,
    # offset by eps / 2: the position loop then settles eps / (2 kp) from its command)
    eps = band * w
    d = u - vf
    if d >= eps:
        v, a = u - 0.5 * eps, 1.0
    elif d <= 0.0:
        v, a = vf, 0.0
    else:
        v = vf + d * d / (2.0 * eps)
        a = d / eps
    dtau = k_cable if taut else 0.0
    return v, a * du_ds - (1.0 - a) * dvf * dtau, (1.0 - a) * dvf * dtau, tau


@njit(cache=True, error_model="numpy")
def spool_step(s0, hs, alpha, s_cmd, k_cable, servo):
    """One backward-Euler step of length ``hs`` (s) of an upper-bound spool from ``s0`` (rad) at
    joint angle ``alpha`` and command ``s_cmd``: the root of ``R(s) = s - s0 - hs v(s)``, which
    increases with ``s`` (``dR/ds >= 1``), by Newton kept inside a bracket. Returns ``(s, ds/dalpha,
    tension torque)``; ``hs`` = 0 keeps ``s0``."""
    if hs <= 0.0:
        v, dvs, dva, tau = spool_rate(s0, alpha, s_cmd, k_cable, servo)
        return s0, 0.0, tau
    v0, dvs, dva, tau = spool_rate(s0, alpha, s_cmd, k_cable, servo)
    w = servo[0]
    lo = s0 - 1.5 * hs * w
    hi = s0 + hs * max(v0, 0.0) + 1e-12 * (1.0 + abs(s0))
    s = min(max(s0 + hs * v0, lo), hi)
    tol = 1e-14 * (1.0 + abs(s0) + hs * w)
    for _ in range(SPOOL_MAX_ITER):
        v, dvs, dva, tau = spool_rate(s, alpha, s_cmd, k_cable, servo)
        r = s - s0 - hs * v
        dr = 1.0 - hs * dvs
        if r > 0.0:
            hi = s
        else:
            lo = s
        if abs(r) <= tol:
            break
        nxt = s - r / dr
        if nxt <= lo or nxt >= hi:
            nxt = 0.5 * (lo + hi)
        s = nxt
    v, dvs, dva, tau = spool_rate(s, alpha, s_cmd, k_cable, servo)
    return s, hs * dva / (1.0 - hs * dvs), tau


@njit(cache=True, error_model="numpy")
def servo_cable_torques(G, amplitude, k_skin, k_cable, slack_ratio, servo, row, alpha, psi, spool0, hs, spool,
                        tau, kmat):
    """The cable scheme of batch row ``row`` with each cable reeled by a spool servo: skin
    ``-k_skin alpha`` plus each taut cable's one-sided spring ``k_cable`` against its spool's bound,
    the spools advanced by one backward-Euler step of ``hs`` s from ``spool0`` (2 nj,) toward the
    commanded bounds of :func:`cable_region` (:func:`spool_step`); the new bounds into ``spool``:
    ``spool[2 i]`` the upper bound (left cable), ``spool[2 i + 1]`` the lower (right cable), rad.
    ``kmat`` includes the spools' response to the joint angle (the consistent tangent)."""
    nj = alpha.shape[0]
    Gr = G[row]
    for i in range(nj):
        for j in range(nj):
            kmat[i, j] = 0.0
        lo, hi = cable_region(Gr, amplitude[i], slack_ratio, psi[i])
        al = alpha[i]
        # the upper-bound (left) cable
        su, dsu, tu = spool_step(spool0[2 * i], hs, al, hi, k_cable, servo)
        # the lower-bound (right) cable, mirrored: s' = -s, alpha' = -alpha
        sl, dsl, tl = spool_step(-spool0[2 * i + 1], hs, -al, -lo, k_cable, servo)
        spool[2 * i] = su
        spool[2 * i + 1] = -sl
        tau[i] = -k_skin * al - tu + tl
        k = k_skin
        if al > su:
            k += k_cable * (1.0 - dsu)
        if -al > sl:
            k += k_cable * (1.0 - dsl)
        kmat[i, i] = k
