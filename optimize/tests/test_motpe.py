"""A short MOTPE study on Wolfgang front, end to end."""

import json

import optuna
import pytest

from conftest import FAST, journal, run_cli


def test_short_motpe_study_runs_end_to_end(tmp_path, binary):
    j = tmp_path / "j.log"
    p = run_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "motpe", "--objectives", "STH",
                 "--trials", "6", "--workers", "2", "--startup-trials", "3", "--storage", str(j),
                 "--study", "m", "--plots", str(tmp_path / "plots"), "--json", str(tmp_path / "s.json"),
                 "--seed", "1", *FAST], tmp_path)
    study = optuna.load_study(study_name="m", storage=journal(j))
    assert len(study.directions) == 3
    trials = study.trials
    assert len(trials) == 6 and all(t.state.name == "COMPLETE" for t in trials)
    for t in trials:
        assert len(t.values) == 3 and all(0 <= v <= 100 for v in t.values)
        assert {"s", "t", "p", "h", "success_rate", "time_to_stand_s", "reasons"} <= set(t.user_attrs)
    from upright_optimize.study import search_space
    from upright_optimize.upright import read_params

    current = {p.name: p.value for p in search_space(read_params(binary, "wolfgang", "front"), "trajectory")[0]}
    assert trials[0].params == current  # the study starts from motions.toml (the paper's seed trial)
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["completed"] == 6 and "TTS" in p.stdout
    assert (tmp_path / "plots" / "m-history.png").stat().st_size > 1000
    assert (tmp_path / "plots" / "m-pareto.png").stat().st_size > 1000


@pytest.mark.needs_tuned_motions
def test_short_motpe_study_finds_a_success(tmp_path, binary):
    """Issue 6: a short MOTPE study on Wolfgang front finds a successful trial (the study starts
    from the tuned values in robots/wolfgang/motions.toml), with the default guards: no phase
    faster than the servos, no self-collision."""
    j = tmp_path / "j.log"
    p = run_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "motpe", "--objectives", "STH",
                 "--trials", "12", "--workers", "2", "--repetitions", "1", "--terrain-cm", "1",
                 "--storage", str(j), "--study", "m", "--json", str(tmp_path / "s.json"), "--quiet"],
                tmp_path)
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["tts"] is not None, p.stdout


def test_stabilizer_stage_searches_only_the_gains_on_a_fixed_trajectory(tmp_path):
    j = tmp_path / "j.log"
    run_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "random", "--trials", "2",
             "--workers", "2", "--no-enqueue-current", "--storage", str(j), "--study", "traj", *FAST], tmp_path)
    run_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "tpe", "--stage", "stabilizer",
             "--base-study", "traj", "--trials", "2", "--workers", "2", "--storage", str(j),
             "--study", "stab", *FAST], tmp_path)
    from upright_optimize.scoring import best_trial

    base = best_trial(optuna.load_study(study_name="traj", storage=journal(j)).trials)
    stab = optuna.load_study(study_name="stab", storage=journal(j))
    assert stab.user_attrs["stage"] == "stabilizer"
    for t in stab.trials:
        assert t.params and all(k.startswith("stabilizer.") for k in t.params)
        assert t.state.name == "COMPLETE"
        assert t.user_attrs["fixed"] == base.params  # the trajectory of the base study's best trial
    assert not any(k.startswith("stabilizer.") for k in base.params)
