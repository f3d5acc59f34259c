"""The rotor-gym command line."""

import json
import subprocess
import sys

import meshio
import numpy as np
import pytest

from rotor_gym.cli import main

QUICK = ["--revolutions", "1", "--dpsi", "30", "--n-spanwise", "4", "--n-chordwise", "1", "--no-progress"]


def test_rotors_lists_presets(capsys):
    assert main(["rotors", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["caradonna-tung"]["n_blades"] == 2


def test_hover_json_is_one_object_with_the_documented_fields(capsys, tmp_path):
    assert main(["hover", "--rotor", "caradonna-tung", "--collective", "8", *QUICK, "--json", "--vtk", str(tmp_path)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    d = json.loads(out[0])
    for key in ("rotor", "collective_deg", "revolutions", "dpsi_deg", "CT", "CQ", "CP", "FM", "CT_history",
                "spanwise", "tip_vortex", "n_particles", "wall_time_s"):
        assert key in d
    assert len(d["CT_history"]) == 12
    assert set(d["spanwise"]) >= {"r_over_R", "cl", "gamma"}
    assert set(d["tip_vortex"]) == {"wake_age_deg", "r_over_R", "z_over_R"}
    assert set(d["tip_vortex_centroid"]) == {"wake_age_deg", "r_over_R", "z_over_R", "circulation", "peak_strip"}
    blades = meshio.read(tmp_path / "blades.vtu")
    particles = meshio.read(tmp_path / "particles.vtu")
    assert blades.cells[0].type == "quad"
    assert particles.points.shape[0] == d["n_particles"]
    for field in ("alpha", "alpha_magnitude", "sigma", "age_deg", "blade", "span_index", "birth_step"):
        assert field in particles.point_data
    np.testing.assert_allclose(particles.point_data["alpha_magnitude"],
                               np.linalg.norm(particles.point_data["alpha"], axis=1))


def test_bad_input_exits_2_naming_the_field(capsys):
    assert main(["hover", "--collective", "45", *QUICK]) == 2
    err = capsys.readouterr().err
    assert "collective_deg" in err and "[-30.0, 30.0]" in err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "rotor_gym", "rotors"], capture_output=True, text=True, check=True)
    assert "caradonna-tung" in out.stdout


def test_bench_quick_reports_every_section(capsys):
    assert main(["bench", "--quick", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report) >= {"machine", "compile", "kernel", "tree", "hover", "ground_effect_cost", "env", "memory"}
    assert report["kernel"]["production_interactions_per_s"] > 0
    assert all(row["velocity_rms_error"] < 1e-4 for row in report["tree"]["rows"])
    assert abs(report["hover"]["CT_change_vs_direct"]) < 5e-3
    assert report["ground_effect_cost"]["ratio_with_over_without"] > 0.0


def test_ground_effect_command_json_and_plot(capsys, tmp_path):
    png = tmp_path / "ge.png"
    args = ["ground-effect", "--heights", "1,3", "--revolutions", "2", "--average-revolutions", "1", "--dpsi", "30",
            "--n-spanwise", "4", "--n-chordwise", "1", "--no-progress", "--json", "--plot", str(png)]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out.strip())
    assert d["mode"] == "fixed_collective" and len(d["heights"]) == 2
    assert png.stat().st_size > 1000


def test_an_averaging_window_longer_than_the_run_is_refused_by_name(capsys):
    args = ["ground-effect", "--heights", "1", "--revolutions", "2", "--dpsi", "30", "--n-spanwise", "4",
            "--n-chordwise", "1", "--no-progress"]
    assert main(args) != 0  # the default window is 5 revolutions
    assert "average_revolutions" in capsys.readouterr().err


def test_hover_trim_fields_in_json(capsys):
    assert main(["hover", *QUICK, "--height", "1.5", "--thrust-coefficient", "0.004", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["height_over_R"] == 1.5
    assert d["thrust_coefficient_target"] == 0.004
    assert isinstance(d["trim_converged"], bool)


def test_hover_precision_option_reaches_the_solver(capsys):
    args = ["hover", *QUICK, "--json"]
    assert main(args + ["--precision", "float32"]) == 0
    single = json.loads(capsys.readouterr().out)
    assert main(args) == 0
    double = json.loads(capsys.readouterr().out)
    assert single["settings"]["particle_precision"] == "float32"
    assert double["settings"]["particle_precision"] == "float64"
    assert single["CT"] == pytest.approx(double["CT"], rel=1e-4)
    assert main(["hover", "--fidelity", "fast", "--precision", "float64", "--revolutions", "0.5", "--json",
                 "--no-progress"]) == 0
    assert json.loads(capsys.readouterr().out)["settings"]["particle_precision"] == "float64"


def test_a_run_that_ends_in_the_start_up_transient_says_so(capsys):
    """One revolution is the ramp itself: the figures (FM about 2) are not results."""
    assert main(["hover", *QUICK, "--json"]) == 0
    captured = capsys.readouterr()
    d = json.loads(captured.out)
    assert d["transient"] and "start-up ramp" in d["transient"]
    assert "warning: C_T, C_Q and FM are transient" in captured.err
    assert main(["hover", *QUICK]) == 0
    assert "TRANSIENT" in capsys.readouterr().out


def test_transient_reason_follows_the_revolution_means():
    from rotor_gym.solver.result import SETTLED_TOLERANCE, transient_reason

    n = 12
    steady = [1.0] * (4 * n)
    assert transient_reason(steady, n, ramp_steps=n) is None
    assert "2 are needed" in transient_reason(steady[: 2 * n], n, ramp_steps=n)
    drifting = [1.0] * (3 * n) + [1.0 + 2 * SETTLED_TOLERANCE] * n
    assert "changed by 4 %" in transient_reason(drifting, n, ramp_steps=n)


def test_a_diverging_run_exits_3_and_keeps_its_history_in_json(capsys, monkeypatch):
    from rotor_gym.errors import SolverDivergenceError
    from rotor_gym.solver.uvlm import Simulation

    real_step = Simulation.step

    def step(self):
        if self.step_index == 17:
            raise SolverDivergenceError(17, "wake velocity", "max |u| = 3578 m/s")
        return real_step(self)

    monkeypatch.setattr(Simulation, "step", step)
    assert main(["hover", *QUICK[:1], "3", *QUICK[2:], "--json"]) == 3
    captured = capsys.readouterr()
    d = json.loads(captured.out)
    assert d["diverged"] is True and d["failed_step"] == 17 and d["steps_completed"] == 17
    assert len(d["CT_history"]) == 17 and all(np.isfinite(d["CT_history"]))
    assert "solver diverged at step 17" in captured.err and "Traceback" not in captured.err
    assert main(["hover", *QUICK[:1], "3", *QUICK[2:]]) == 3
    assert "after 1.42 revolutions" in capsys.readouterr().err  # 17 steps of 12 a revolution


def test_climb_command_json_plot_and_the_trend(capsys, tmp_path):
    """At fixed collective every model loses thrust as the climb ratio rises (validation.md:
    Caradonna 1999, checked against momentum theory), and the sweep carries its hover."""
    png = tmp_path / "climb.png"
    args = ["climb", "--climb-ratios", "0.04,0.08", "--revolutions", "2", "--dpsi", "30", "--n-spanwise", "4",
            "--n-chordwise", "1", "--no-progress", "--json", "--plot", str(png)]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out.strip())
    rows = d["climb"]
    assert [r["climb_ratio"] for r in rows] == [0.0, 0.04, 0.08]
    for key in ("CT", "bemt_CT", "momentum_CT"):
        values = [r[key] for r in rows]
        assert values[0] > values[1] > values[2] > 0.0, key
    assert rows[0]["CT_lost_over_bemt"] is None and rows[2]["CT_lost_over_bemt"] > 0.0
    assert png.stat().st_size > 1000
    assert main(["climb", "--collective", "5", "--climb-ratios", "0.1", "--no-progress"]) == 2  # no thrust left
    assert "climb_inflow" in capsys.readouterr().err


def test_climb_sweep_averages_the_window_it_is_asked_for():
    """With average_revolutions the sweep's C_T is the mean over that many last revolutions of
    the same run (the converged figure of a long run), and the record says which window."""
    from rotor_gym.geometry.presets import get_rotor
    from rotor_gym.solver.settings import SolverSettings
    from rotor_gym.solver.uvlm import Simulation
    from rotor_gym.studies import climb_sweep

    rotor = get_rotor("caradonna-tung")
    s = SolverSettings(n_chordwise=1, n_spanwise=4, dpsi_deg=30.0)
    sweep = climb_sweep(rotor, [0.05], settings=s, revolutions=3.0, average_revolutions=2.0)
    assert sweep["average_revolutions"] == 2.0
    sim = Simulation(rotor, 12.0, s, climb_velocity_m_s=0.05 * rotor.tip_speed_m_s)
    ct = np.asarray(sim.run(3.0).CT_history)
    assert sweep["climb"][1]["CT"] == pytest.approx(ct[-2 * sim.steps_per_revolution:].mean(), rel=1e-12)
    with pytest.raises(ValueError, match="average_revolutions"):
        climb_sweep(rotor, [0.05], settings=s, revolutions=1.0, average_revolutions=2.0)


def test_path_gap_is_the_largest_depth_difference_up_to_the_age():
    from rotor_gym.studies import path_gap

    ref = {"wake_age_deg": [0.0, 90.0, 180.0, 360.0, 720.0], "z_over_R": [0.0, 0.01, 0.02, 0.2, 0.6]}
    other = {"wake_age_deg": [0.0, 400.0, 720.0], "z_over_R": [0.0, 0.4, 0.72]}  # z = age/1000, then to 0.72
    assert path_gap(ref, ref) == 0.0
    # at the reference's ages up to 360: |age/1000 - z_ref| = 0, 0.08, 0.16, 0.16
    assert path_gap(other, ref) == pytest.approx(0.16, abs=1e-12)
    assert path_gap(other, ref, up_to_deg=90.0) == pytest.approx(0.08, abs=1e-12)


def test_study_core_models_writes_its_tables_and_figure(capsys, tmp_path):
    out = tmp_path / "study"
    args = ["study", "core-models", "--out", str(out), "--collectives", "8", "--cores", "scully,vatistas",
            "--core-sizes", "bound,0.05", "--revolutions", "1", "--dpsi", "30", "--n-spanwise", "4",
            "--n-chordwise", "1", "--no-progress"]
    assert main(args) == 0
    d = json.loads((out / "core_models.json").read_text())
    cases = [(r["model"], r["core"], r["core_over_chord"]) for r in d["runs"]]
    assert cases == [("panel", "scully", None), ("panel", "scully", 0.05), ("panel", "vatistas", None),
                     ("panel", "vatistas", 0.05), ("vorton", "vatistas", 0.05)]  # the vorton wake at the defaults' core
    vorton = [r for r in d["runs"] if r["model"] == "vorton"]
    assert all(r["core_over_chord"] == d["settings"]["wake_core_over_chord"] for r in vorton)
    assert all(len(r["CT_revolutions"]) == 1 and r["wall_time_s"] > 0 and r["tip_vortex"]["z_over_R"]
               for r in d["runs"])
    assert all(r["transient"] for r in d["runs"])  # one revolution: inside the start-up ramp
    assert d["command"].startswith("rotor-gym study core-models") and "git_commit" in d
    table = (out / "core_models.md").read_text()
    assert "## Collective 8 deg" in table and "panel, scully, r_c0 = 0.05 c" in table
    vorton_row = next(line for line in table.splitlines() if line.startswith("| vorton |") and "/" in line)
    assert vorton_row.count("| 0.000 |") == 2  # its tip paths differ from its own by nothing
    assert all(r["tip_vortex_centroid"]["z_over_R"] for r in d["runs"])
    assert (out / "core_models.png").stat().st_size > 1000
    assert main(["study", "core-models", "--out", str(out), "--cores", "rankine", "--no-progress"]) == 2
    assert "core" in capsys.readouterr().err


def test_hover_wake_options_reach_the_solver(capsys):
    assert main(["hover", *QUICK, "--wake-age", "1.5", "--integrator", "ab2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["settings"]["max_wake_age_revs"] == 1.5 and d["settings"]["integrator"] == "ab2"
    assert d["command"].startswith("rotor-gym hover") and "--wake-age 1.5" in d["command"]  # its provenance
    assert "git_commit" in d and "machine" in d
    assert main(["hover", *QUICK, "--wake", "panel", "--core", "scully", "--core-size", "0.08", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["n_particles"] == 0 and d["settings"]["wake_model"] == "panel"
    assert d["settings"]["ring_core_model"] == "scully" and d["settings"]["wake_core_over_chord"] == 0.08
    # the wake's core of before: the bound filaments', without growth
    assert main(["hover", *QUICK, "--core-size", "bound", "--core-growth", "off", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["settings"]["wake_core_over_chord"] is None and d["settings"]["core_growth"] is False
    with pytest.raises(SystemExit):
        main(["hover", *QUICK, "--core-size", "thin"])
    assert "--core-size: expected a number or 'bound', got 'thin'" in capsys.readouterr().err
