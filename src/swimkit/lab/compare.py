"""``swimkit robot compare``: a logged motor trial against the model run of the same plan.

The log carries the plan's model prediction at each logged instant (``model_*``), so the trial
file alone is compared (docs/robot.md):

* ``spool_tracking_rms_deg``: RMS of commanded minus present spool angle, over axes and time;
* ``spool_lag_s``: the delay that best aligns the present with the commanded spool angles
  (cross-correlation over whole samples), and ``model_spool_lag_s`` the same for the model;
* ``load_vs_model_corr``: correlation of the estimated cable tension with the model's tension;
* ``peak_tension_measured_n`` / ``peak_tension_model_n``;
* ``stall_fraction_measured``: share of the samples with at least one axis stalled (estimated
  tension at or past ``(1 - band)`` x the stall tension while the spool lags behind a reel-in,
  the model's definition, :mod:`swimkit.dynamics.actuation`); ``stall_fraction_model``.
"""

from __future__ import annotations

import json

import numpy as np


def _lag_samples(cmd: np.ndarray, got: np.ndarray, max_lag: int) -> int:
    best, best_err = 0, np.inf
    for lag in range(0, max_lag + 1):
        a = cmd[: len(cmd) - lag] if lag else cmd
        b = got[lag:]
        if len(a) < 2:
            break
        err = float(np.mean((a - b) ** 2))
        if err < best_err:
            best, best_err = lag, err
    return best


def _corr(a: np.ndarray, b: np.ndarray):
    a, b = a.ravel(), b.ravel()
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 or np.std(a[ok]) == 0 or np.std(b[ok]) == 0:
        return None
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


def compare(ds) -> dict:
    """The comparison record of a trial log (a dataset of :mod:`.trial_log`)."""
    cmd = ds["commanded_spool_angle"].values
    got = ds["present_spool_angle"].values
    n = cmd.shape[0]
    meta = json.loads(ds.attrs.get("plan_json", "{}")) if isinstance(ds.attrs.get("plan_json"), str) else {}
    stall_tension = float(ds.attrs.get("stall_tension_n", np.nan))
    band = float(ds.attrs.get("servo_band", 0.05))
    rate = float(ds.attrs.get("achieved_update_rate_hz", 0.0))
    dt = float(ds.attrs.get("plan_dt_s", 1.0 / rate if rate else np.nan))
    err = np.degrees(cmd - got)
    tension = ds["cable_tension_estimate"].values
    model_t = ds["model_tension"].values
    model_spool = ds["model_spool_angle"].values
    max_lag = max(1, n // 4)
    lag = _lag_samples(cmd, got, max_lag) if n > 2 else 0
    mlag = _lag_samples(cmd, model_spool, max_lag) if n > 2 and np.all(np.isfinite(model_spool)) else None
    stalled = (tension >= (1.0 - band) * stall_tension) & (cmd - got > 0.0)
    per_axis = []
    for k, aid in enumerate(ds["axis_id"].values):
        per_axis.append({"axis_id": int(aid), "cable": int(ds["cable"].values[k]),
                         "tracking_rms_deg": float(np.sqrt(np.mean(err[:, k] ** 2))) if n else None,
                         "peak_tension_measured_n": float(np.max(tension[:, k])) if n else None,
                         "peak_tension_model_n": float(np.nanmax(model_t[:, k])) if n else None,
                         "load_vs_model_corr": _corr(tension[:, k], model_t[:, k])})
    return {
        "samples": int(n), "stop": ds.attrs.get("stop", "unknown"), "achieved_update_rate_hz": rate,
        "plan_rate_hz": float(ds.attrs.get("plan_rate_hz", np.nan)),
        "spool_tracking_rms_deg": float(np.sqrt(np.mean(err ** 2))) if n else None,
        "spool_tracking_max_deg": float(np.max(np.abs(err))) if n else None,
        "spool_lag_s": lag * dt if n else None,
        "model_spool_lag_s": None if mlag is None else mlag * dt,
        "model_spool_tracking_rms_deg": float(np.sqrt(np.mean(np.degrees(cmd - model_spool) ** 2)))
        if n and np.all(np.isfinite(model_spool)) else None,
        "load_vs_model_corr": _corr(tension, model_t),
        "peak_tension_measured_n": float(np.max(tension)) if n else None,
        "peak_tension_model_n": float(np.nanmax(model_t)) if n else None,
        "stall_tension_n": stall_tension,
        "stall_fraction_measured": float(np.mean(np.any(stalled, axis=1))) if n else None,
        "stall_fraction_model": float(np.mean(np.any(ds["model_stalled"].values > 0, axis=1))) if n else None,
        "axes": per_axis,
    }
