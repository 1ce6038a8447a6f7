"""N-link bodies through the experiments and the CLI: springs and cables at every joint, --links."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_json
from swimkit.cli import main
from swimkit.errors import InputError
from swimkit.experiments.compliance import CompliantRunConfig, load, run
from swimkit.experiments.prescribed import PrescribedConfig
from swimkit.experiments.prescribed import run as run_rigid
from swimkit.experiments.swimmer import SwimmerConfig

SW = SwimmerConfig(medium="granular", n_links=5, link_length=0.06, elements_per_link=6)
GAIT = dict(gait="serpenoid", amplitude_deg=30.0, wave_number=1.0)


def test_stiff_springs_and_the_rigid_cable_scheme_reproduce_the_rigid_five_link_body(tmp_path):
    rigid = run_rigid(PrescribedConfig(swimmer=SW, **GAIT)).to_dict()["displacement_per_cycle_bl"]
    assert rigid > 0.01  # head first in sand too
    spring = run(CompliantRunConfig(swimmer=SW, compliance="spring", stiffness=(1e3,), cycles=3, discard=1,
                                    steps_per_cycle=100, **GAIT))
    assert spring.displacement_mean[0] == pytest.approx(rigid, rel=2e-3)
    cable = run(CompliantRunConfig(swimmer=SW, compliance="cable", G_values=(0.0, 1.0), cycles=3, discard=1,
                                   steps_per_cycle=100, **GAIT))
    amp = np.degrees(cable.trajectory.emergent_amplitude())
    assert amp.shape == (2, 4)
    np.testing.assert_allclose(amp[0], 30.0, atol=3.0)      # G = 0: every joint follows its command
    assert amp[1].max() > amp[0].max() + 5.0                  # G = 1: compliant, larger emergent swing
    assert cable.displacement_mean[0] == pytest.approx(rigid, rel=0.1)
    assert cable.field is None and np.all(np.isnan(cable.curl_prediction))
    cable.to_netcdf(tmp_path / "c.nc")
    back = load(tmp_path / "c.nc")
    np.testing.assert_array_equal(back.displacement_mean, cable.displacement_mean)
    assert back.config.command().n_joints == 4 and back.field is None


def test_circle_and_optimal_frame_need_three_links():
    with pytest.raises(InputError, match="circle"):
        PrescribedConfig(swimmer=SW)
    with pytest.raises(InputError, match="optimal"):
        SwimmerConfig(n_links=4, frame="optimal")
    with pytest.raises(InputError, match="n_links"):
        SwimmerConfig(n_links=13)


def test_simulate_links_json(capsys):
    d = run_json(capsys, "--links", "4", "--gait", "serpenoid", "--wave-number", "1", "--amplitude", "20",
                 "--medium", "viscous", "--elements", "4", "--no-head")
    assert d["parameters"]["n_links"] == 4 and d["parameters"]["wave_number"] == 1.0
    assert d["height_function_prediction_bl"] is None and d["direction_aware_prediction_bl"] is None
    assert d["displacement_per_cycle_bl"] > 0
    # viscous: the line integral of the (exact, linear) connection equals that of xi
    assert d["line_integral_prediction_bl"] == pytest.approx(d["velocity_line_integral_prediction_bl"], rel=1e-9)
    c = run_json(capsys, "--links", "4", "--gait", "serpenoid", "--wave-number", "1", "--amplitude", "20",
                 "--elements", "4", "--compliance", "spring", "--cycles", "2", "--discard", "1",
                 "--steps-per-cycle", "64")
    assert len(c["emergent_amplitude_deg"]) == 3 and c["height_function_prediction_bl"] is None
    json.dumps(c, allow_nan=False)


def test_three_link_serpenoid_half_wave_matches_the_circle(capsys):
    s = run_json(capsys, "--gait", "serpenoid", "--medium", "viscous", "--elements", "4")
    c = run_json(capsys, "--medium", "viscous", "--elements", "4")
    # the same loop started a quarter period late: the same translation per cycle, the same area integral
    assert s["translation_per_cycle_bl"] == pytest.approx(c["translation_per_cycle_bl"], rel=1e-9)
    assert s["height_function_prediction_bl"] == pytest.approx(c["height_function_prediction_bl"], rel=1e-3)


@pytest.mark.parametrize("argv,needles", [
    (["field", "--links", "5", "--out", "f.nc"], ("--links 5", "field")),
    (["optimize", "--links", "4", "--amplitude", "50"], ("--amplitude", "--links 4")),
    (["optimize", "--links", "4", "--objective", "efficiency"], ("--objective efficiency", "3 links")),
    (["optimize", "--links", "4", "--frame", "optimal"], ("--frame optimal",)),
    (["simulate", "--links", "5"], ("--links 5", "--gait serpenoid")),
    (["simulate", "--wave-number", "2"], ("--wave-number",)),
    (["simulate", "--links", "13"], ("--links",)),
    (["simulate", "--links", "5", "--gait", "serpenoid", "--frame", "optimal"], ("--frame optimal",)),
    (["simulate", "--links", "5", "--gait", "serpenoid", "--trial-out", "t.csv"], ("--trial-out",)),
])
def test_links_refusals(capsys, tmp_path, monkeypatch, argv, needles):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's own range check
        code = e.code
    assert_one_line_error(capsys, code, *needles)
    assert not any(tmp_path.iterdir())


def test_optimize_links_writes_every_joint(capsys, tmp_path):
    """``optimize --links 4``: the N-link optimiser, per-joint Fourier coefficients in the JSON and
    per-joint columns in command.csv (rigid joints: the command is the optimum)."""
    out = tmp_path / "o"
    assert main(["optimize", "--links", "4", "--link-length", "0.075", "--medium", "viscous", "--elements", "2",
                 "--no-head", "--order", "1", "--compliance", "rigid", "--out", str(out), "--json", "--quiet"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["n_links"] == 4 and len(d["max_abs_alpha_deg"]) == 3
    assert len(d["emergent_fourier_deg"]["cos"]) == 3 and len(d["command_fourier_deg"]["sin"]) == 3
    assert max(d["max_abs_alpha_deg"]) <= 75.0 + 1e-9
    assert d["optimal_translation_per_cycle_bl"] >= d["serpenoid_best"]["displacement_per_cycle_bl"]
    assert d["command_displacement_per_cycle_bl"] == pytest.approx(d["optimal_displacement_per_cycle_bl"], rel=1e-3)
    assert d["circle_displacement_per_cycle_bl"] is None and d["circular_command_amplitude_deg"] is None
    header = (out / "command.csv").read_text().splitlines()[0].split(",")
    assert header == ["t_s", "psi1_deg", "psi2_deg", "psi3_deg", "alpha1_target_deg", "alpha2_target_deg",
                      "alpha3_target_deg"]
    assert json.loads((out / "optimize.json").read_text())["n_links"] == 4
    json.dumps(d, allow_nan=False)
