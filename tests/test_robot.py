"""swimkit robot plan / run / compare without hardware: the fake:// emulator under the real SDK."""

import json

import numpy as np
import pytest

pytest.importorskip("dynamixel_sdk")

from swimkit.cli.app import main  # noqa: E402
from swimkit.errors import InputError  # noqa: E402
from swimkit.lab import session as ses  # noqa: E402
from swimkit.lab.axes import resolve_setup  # noqa: E402
from swimkit.lab.plan import PlanRefused, PlanSettings, make_plan, read_plan  # noqa: E402


def write_command(path, amplitude_deg=15.0, period=2.0, n=24):
    t = np.linspace(0.0, period, n + 1)
    with open(path, "w") as f:
        f.write("t_s,psi1_deg,psi2_deg\n")
        for ti in t:
            f.write(f"{ti:.6g},{amplitude_deg * np.cos(2 * np.pi * ti / period):.6g},"
                    f"{amplitude_deg * np.sin(2 * np.pi * ti / period):.6g}\n")
    return path


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    d = tmp_path_factory.mktemp("robot")
    cmd = write_command(d / "command.csv")
    assert main(["robot", "plan", str(cmd), "--G", "0.5", "--out", str(d / "plan.csv"), "--quiet"]) == 0
    return d


def one_line_error(capsys, code, argv):
    assert main(argv) == code
    err = capsys.readouterr().err.strip().splitlines()
    return err[-1]


def test_plan_file_and_sidecar(planned):
    import pandas as pd

    df = pd.read_csv(planned / "plan.csv")
    assert list(df.columns[:3]) == ["t_s", "psi1_deg", "psi2_deg"]
    assert {"axis1_goal_pulses", "axis4_model_tension_N"} <= set(df.columns)
    meta = json.loads((planned / "plan.json").read_text())
    assert meta["rate_hz"] == pytest.approx(12.0) and meta["checks"]["spool_speed_fraction"] < 1.0
    plan = read_plan(planned / "plan.csv")
    # goal = zero + direction x spool angle in pulses
    assert np.allclose(plan.goal - 2048, np.rint(plan.spool * 4096 / (2 * np.pi)))


def test_run_log_compare(planned, capsys):
    log = planned / "trial.nc"
    assert main(["robot", "run", str(planned / "plan.csv"), "--port", "fake://", "--log", str(log), "--quiet"]) == 0
    import xarray as xr

    ds = xr.load_dataset(log, engine="h5netcdf")
    assert ds["present_spool_angle"].attrs["units"] == "rad" and ds["load"].attrs["units"] == "percent"
    assert ds.sizes["time"] == 24 and ds.attrs["stop"] == "completed"
    assert ds.attrs["achieved_update_rate_hz"] == pytest.approx(12.0, rel=0.05)  # timing
    capsys.readouterr()
    assert main(["robot", "compare", str(log), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in ("spool_tracking_rms_deg", "stall_fraction_measured", "stall_fraction_model", "load_vs_model_corr",
                "spool_lag_s", "peak_tension_measured_n", "peak_tension_model_n"):
        assert key in rec
    assert rec["load_vs_model_corr"] > 0.95 and rec["stall_fraction_model"] == 0.0


def test_dry_run_moves_nothing(planned, capsys):
    assert main(["robot", "run", str(planned / "plan.csv"), "--port", "fake://", "--dry-run", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["dry_run"] and len(rec["axes"]) == 4


def test_refusals(tmp_path, capsys, planned):
    fast = write_command(tmp_path / "fast.csv", period=0.4)
    line = one_line_error(capsys, 2, ["robot", "plan", str(fast), "--G", "0.5", "--out", str(tmp_path / "p.csv")])
    assert "plan refused" in line and "axis" in line and "t =" in line and "no-load speed" in line
    line = one_line_error(capsys, 2, ["robot", "plan", str(planned / "command.csv"), "--G", "0.5", "--tension-limit",
                                      "0.01", "--out", str(tmp_path / "p.csv")])
    assert "stall tension" in line and "axis" in line and "t =" in line
    toml = tmp_path / "far.toml"
    toml.write_text("name = 'far'\n[servo]\nmodel = 'xl430'\n" + "".join(
        f"[[axis]]\nid = {2 * j + k + 1}\njoint = {j + 1}\nside = '{s}'\nzero_offset_pulses = 1048575\n"
        for j in range(2) for k, s in enumerate(("left", "right"))))
    line = one_line_error(capsys, 2, ["robot", "plan", str(planned / "command.csv"), "--robot", str(toml), "--G", "0.5",
                                      "--out", str(tmp_path / "p.csv")])
    assert "extended position range" in line and "axis" in line
    assert not (tmp_path / "p.csv").exists()


def test_absent_axis_refused_before_moving(planned, capsys):
    line = one_line_error(capsys, 2, ["robot", "run", str(planned / "plan.csv"), "--port", "fake://?absent=3",
                                      "--log", str(planned / "absent.nc")])
    assert "axis 3" in line and "nothing moved" in line
    assert not (planned / "absent.nc").exists()


def _session(planned, **faults):
    plan = read_plan(planned / "plan.csv")
    setup = resolve_setup("paper")
    from swimkit.lab.emulator import make_bus

    bus = make_bus([a.id for a in plan.axes], **faults)
    bus.openPort()
    return plan, setup, bus


def test_lost_packet_and_crc_error_are_retried(planned):
    plan, setup, bus = _session(planned, drop=1, corrupt=1, fault_after=40)
    r = ses.run_trial(bus, plan, setup)
    assert r.stop == "completed" and r.recorder.comm_retries >= 1 and len(r.recorder) == 24
    assert bus.drop == 0 and bus.corrupt == 0  # both faults were met, and retried


def test_persistent_loss_stops_cleanly(planned):
    plan, setup, bus = _session(planned, drop=1000, fault_after=60)
    r = ses.run_trial(bus, plan, setup)
    assert r.stop == "communication"
    assert "no status packet" in r.message.lower()


def test_hardware_error_safe_state(planned, capsys):
    plan, setup, bus = _session(planned, hardware_error={2: 0.5})
    r = ses.run_trial(bus, plan, setup)
    assert r.stop == "hardware" and "axis 2" in r.message and "overload" in r.message
    assert all(s.table[64] == 0 for s in bus.servos.values())  # torque off everywhere
    # the CLI: one line, log kept
    log = planned / "hw.nc"
    line = one_line_error(capsys, 1, ["robot", "run", str(planned / "plan.csv"), "--port",
                                      "fake://?hardware_error=3@1.2", "--log", str(log)])
    assert "hardware error" in line and "torque off" in line
    import xarray as xr

    assert xr.load_dataset(log, engine="h5netcdf").attrs["stop"] == "hardware"


def test_ctrl_c_safe_state(planned):
    plan, setup, bus = _session(planned, interrupt_after=80)
    r = ses.run_trial(bus, plan, setup)
    assert r.stop == "interrupted" and len(r.recorder) > 0
    assert all(s.table[64] == 0 for s in bus.servos.values())
    held = [s.goal for s in bus.servos.values()]
    assert np.allclose(held, [s.position for s in bus.servos.values()], atol=30)


def test_missing_sdk_one_line(monkeypatch, planned, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "dynamixel_sdk", None)
    with pytest.raises(InputError, match="pip install 'swimkit\\[robot\\]'"):
        ses.import_sdk()
    line = one_line_error(capsys, 2, ["robot", "run", str(planned / "plan.csv"), "--port", "fake://", "--log",
                                      str(planned / "x.nc")])
    assert "pip install" in line


def test_library_refusal_type(planned):
    with pytest.raises(PlanRefused):
        make_plan(planned / "command.csv", resolve_setup("paper"), PlanSettings(G=0.5, tension_limit=0.01))
