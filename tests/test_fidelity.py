"""rotor_gym.fidelity: the presets and `rotor-gym fidelity`."""

import json

import pytest

from rotor_gym.cli import main
from rotor_gym.envs import RotorGroundEffectEnv
from rotor_gym.fidelity import (FIDELITIES, compare, developed_revolutions, measure, measure_against,
                                measured_revolutions, preset)


def test_compare_gives_relative_errors_of_the_increments():
    ref = {"CT_oge": 0.004, "T_over_T_oge": {"1": 1.10, "0.75": 1.20}, "collective_slope": 0.20,
           "sink_rate_response": -0.04}
    m = {"CT_oge": 0.0042, "T_over_T_oge": {"1": 1.05, "0.75": 1.30}, "collective_slope": 0.18,
         "sink_rate_response": 0.02}
    e = compare(m, ref)
    assert e["CT_oge"] == pytest.approx(0.05)
    assert e["increment"]["1"] == pytest.approx(0.05 / 0.10 - 1.0)
    assert e["increment"]["0.75"] == pytest.approx(0.30 / 0.20 - 1.0)
    assert e["collective_slope"] == pytest.approx(-0.1)
    assert e["sink_rate_response"] == pytest.approx(-1.5)


def test_a_preset_measured_against_itself_has_no_error():
    """measure_against on the code path of `rotor-gym fidelity`: a preset measured twice is
    deterministic, so its errors against its own first measurement are exactly zero, and the
    figures it carries are measure's."""
    kwargs = dict(revolutions=1.0, average_revs=0.5, heights=(1.0,))
    ref = measure(FIDELITIES["short-wake"], **kwargs)
    m = measure_against(FIDELITIES["short-wake"], ref, **kwargs)
    assert m["CT_oge"] == ref["CT_oge"] and m["T_over_T_oge"] == ref["T_over_T_oge"]
    assert m["error"] == {"CT_oge": 0.0, "increment": {"1": 0.0}, "collective_slope": 0.0, "sink_rate_response": 0.0}


def test_measure_keeps_every_revolution_mean_and_averages_the_last():
    """The record carries each whole revolution's mean C_T of every run, so that a longer or
    shorter average can be taken from it; the figures are the means of the last ones."""
    import numpy as np

    m = measure(FIDELITIES["short-wake"], revolutions=3.0, average_revs=2.0, heights=(1.0,))
    revs = m["revolution_means"]
    assert set(revs) == {"oge", "1", "slope", "sink"} and all(len(v) == 3 for v in revs.values())
    assert m["CT_oge"] == pytest.approx(np.mean(revs["oge"][-2:]), rel=1e-14)
    assert m["T_over_T_oge"]["1"] == pytest.approx(np.mean(revs["1"][-2:]) / m["CT_oge"], rel=1e-14)
    assert m["collective_slope"] == pytest.approx(np.mean(revs["slope"][-2:]) / m["CT_oge"] - 1.0, rel=1e-12)


def test_presets_keep_their_own_wake_settings_whatever_the_solver_defaults():
    """The presets were chosen, and the shipped policies trained, with the bound filaments'
    core, no core growth and the own term in the stretching; the solver's defaults differ
    (0.05 c grown, no own term), so every preset names these settings itself."""
    for name, settings in FIDELITIES.items():
        assert settings.wake_core_over_chord is None and settings.resolved_core_growth() is False, name
        assert settings.stretching_own_term is True, name


def _young_tip_cores(settings):
    """The cores of the particles younger than a revolution in the tip strip, 1.5
    revolutions into an 8 deg hover."""
    from rotor_gym.geometry.presets import get_rotor
    from rotor_gym.solver.uvlm import Simulation

    sim = Simulation(get_rotor("caradonna-tung"), 8.0, settings)
    sim.run(1.5)
    st = sim.state
    young = (st.step_index - st.p_birth) < sim.steps_per_revolution
    tip = st.p_sigma[(st.p_span == settings.n_spanwise - 1) & young]
    assert tip.size >= sim.steps_per_revolution
    return tip


@pytest.mark.parametrize("name", ["default", "resolved-tip", "half-step", "fine"])
def test_the_accurate_presets_cut_the_tip_strip_by_the_rule_not_the_cap(name):
    """The presets that keep the 1.5 R ground-effect increment (docs/fidelity.md, "The tip
    vortex's resolution") cut the tip strip's rings into particles about as long as they are
    wide, ceil(length / width) of them, without reaching the cap on particles a ring: their
    young tip particles' cores are the same with twice the cap, within 5 % (half-step's 2 a
    ring reach the cap in some of its tip rings, whose cores come out 4 % above the rule's;
    resolved-tip's within 0.3 %), where at coarse-tip's, the default before, doubling the cap
    halves them."""
    import numpy as np

    settings = FIDELITIES[name]
    doubled = settings.with_(max_particles_per_ring=2 * settings.max_particles_per_ring)
    assert np.median(_young_tip_cores(doubled)) == pytest.approx(np.median(_young_tip_cores(settings)), rel=0.05)


def test_coarse_tips_cap_sets_its_tip_cores_at_30_deg():
    """At coarse-tip's 30 deg step its cap of 2 particles a ring binds in the tip strip:
    doubling the cap halves the young tip particles' cores (0.37 R to 0.18 R)."""
    import numpy as np

    coarse = FIDELITIES["coarse-tip"]
    capped = np.median(_young_tip_cores(coarse))
    finer = np.median(_young_tip_cores(coarse.with_(max_particles_per_ring=4)))
    assert finer == pytest.approx(capped / 2, rel=0.05)


def test_presets_run_long_enough_for_the_start_up_transient():
    for name, settings in FIDELITIES.items():
        revolutions, average = developed_revolutions(settings)
        assert revolutions >= 20.0 and revolutions - average >= 10.0, name
        # the measurement averages six times as long after the same start-up
        run, mean_of = measured_revolutions(settings)
        assert run - mean_of == revolutions - average and mean_of == 6 * average, name
    with pytest.raises(ValueError, match="fidelity"):
        preset("ultra")


def test_fidelity_command_against_a_stored_reference(tmp_path, capsys):
    reference = {"reference": {"CT_oge": 0.0046, "T_over_T_oge": {"1.5": 1.03, "1": 1.12, "0.75": 1.19, "0.6": 1.27},
                               "collective_slope": 0.21, "sink_rate_response": -0.04}, "git_commit": "abc"}
    path = tmp_path / "ref.json"
    path.write_text(json.dumps(reference))
    png = tmp_path / "fidelity.png"
    assert main(["fidelity", "--presets", "short-wake", "--reference-json", str(path), "--json", "--plot", str(png)]) == 0
    table = json.loads(capsys.readouterr().out)
    row = table["presets"]["short-wake"]
    assert row["env_steps_per_s"] > 0 and png.stat().st_size > 0
    # the step's flight time is the environment's own, and the real-time factor counts it
    assert row["env_step_s"] == RotorGroundEffectEnv(fidelity="short-wake").sim_dt
    assert row["real_time_factor"] == pytest.approx(row["env_steps_per_s"] * row["env_step_s"], rel=1e-12)
    assert table["reference_source"]["git_commit"] == "abc"
    assert table["command"].startswith("rotor-gym fidelity --presets short-wake") and "git_commit" in table
    # the table's errors are those of its own figures against the reference
    assert row["error"]["CT_oge"] == pytest.approx(row["CT_oge"] / 0.0046 - 1.0)
    # a wake that ends about 0.6 R below the disk: a vortex cylinder of length L induces
    # L / sqrt(L^2 + R^2) of a semi-infinite one's velocity at the disk centre (0.5 for
    # L = 0.6 R), so the inflow is much too small and the thrust too large, and the wake
    # never reaches the ground, so the ground effect is too weak (measured: an increment of
    # 0.064 at z/R = 1 against the defaults' 0.125)
    assert row["CT_oge"] > 1.2 * 0.0046
    assert row["T_over_T_oge"]["1"] - 1.0 < 0.7 * (1.12 - 1.0)
    # the record draws again without running anything; --replot without --plot is refused
    record = tmp_path / "fidelity.json"
    record.write_text(json.dumps(table))
    again = tmp_path / "again.png"
    assert main(["fidelity", "--replot", str(record), "--plot", str(again)]) == 0 and again.stat().st_size > 0
    assert main(["fidelity", "--replot", str(record)]) == 2
    assert main(["fidelity", "--replot", str(path), "--plot", str(again)]) == 2
    assert "replot" in capsys.readouterr().err


def test_fidelity_command_refuses_a_reference_without_ct(tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"something": 1}))
    assert main(["fidelity", "--presets", "short-wake", "--reference-json", str(path)]) == 2
    assert "reference_json" in capsys.readouterr().err


@pytest.mark.parametrize("name, ct, increment, slope", [("default", 0.05, 0.15, 0.10), ("fast", 0.10, 0.30, None)])
def test_the_target_presets_keep_their_accuracy_against_the_solver_at_its_defaults(name, ct, increment, slope):
    """`default` and `fast` measured as `rotor-gym fidelity` measures them (70 revolutions,
    the mean of 11-70) against the committed reference, the solver at its defaults: within
    the issue's targets on C_T out of ground effect, the ground-effect increment at z/R 1.5,
    1.0 and 0.75 and (default) the collective slope. A change to the solver that moves a
    preset off the physics it was chosen to carry fails here; a change of the defaults needs
    a new reference (benchmarks/fidelity_reference.py), which this checks by its settings."""
    from pathlib import Path

    from rotor_gym.solver.settings import SolverSettings

    record = json.loads((Path(__file__).resolve().parents[1] / "benchmarks" / "results"
                         / "fidelity_reference.json").read_text())
    defaults = SolverSettings()
    assert all(getattr(defaults, k) == v for k, v in record["change"].items()), "the defaults moved from the reference's"
    m = measure_against(FIDELITIES[name], record["reference"])
    e = m["error"]
    assert abs(e["CT_oge"]) < ct, e
    assert all(abs(e["increment"][h]) < increment for h in ("1.5", "1", "0.75")), e
    if slope is not None:
        assert abs(e["collective_slope"]) < slope, e
