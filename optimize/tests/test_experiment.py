"""The paper's experiment script at --quick size."""

import json

from upright_optimize import experiment


def test_quick_experiment_writes_table_and_plots(tmp_path):
    out = tmp_path / "exp"
    assert experiment.main(["--quick", "--out", str(out), "--workers", "2", "--speed-guard", "reject"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert [(r["sampler"], r["objectives"]) for r in res["rows"]] == [("motpe", "STH"), ("tpe", "STH")]
    assert "mean TTS" in (out / "table.md").read_text()
    # From scratch: no study starts from the tuned motions.toml values (that would make TTS 1).
    import optuna
    from upright_optimize.study import make_storage
    storage = make_storage(str(out / "studies.journal"))
    for s in optuna.get_all_study_summaries(storage):
        assert not optuna.load_study(study_name=s.study_name, storage=storage).trials[0].system_attrs.get(
            "fixed_params"), s.study_name
    assert (out / "history-wolfgang-front-motpe-STH.png").stat().st_size > 1000
    assert all(r["held_out"] == [None] for r in res["rows"])  # no --validate: no check
    # Rerunning resumes the finished studies instead of adding trials.
    assert experiment.main(["--quick", "--out", str(out), "--workers", "2", "--speed-guard", "reject"]) == 0


def test_each_runs_best_trial_is_checked_on_held_out_seeds(tmp_path):
    out = tmp_path / "exp"
    # Wolfgang's back: 4 trials from scratch rarely stand up, so the best trial is mostly a
    # failure; whatever it is, its 3 held-out runs are counted and reported per run.
    assert experiment.main(["--quick", "--out", str(out), "--workers", "2", "--speed-guard", "off",
                            "--falls", "back", "--samplers", "random", "--validate", "3"]) == 0
    (row,) = json.loads((out / "results.json").read_text())["rows"]
    (held,) = row["held_out"]
    assert held["runs"] == 3 and held["seeds"] == [10**9, 10**9 + 2], held
    assert held["stood"] + sum(held["failures"].values()) == 3, held
    table = (out / "table.md").read_text()
    assert "best trial on held-out seeds" in table and f"{held['stood']}/3" in table


def test_a_resumed_study_draws_new_trials_not_its_first_ones_again(tmp_path):
    import optuna
    from upright_optimize.study import make_storage
    out = tmp_path / "exp"
    args = ["--quick", "--out", str(out), "--workers", "1", "--speed-guard", "off", "--falls", "back",
            "--samplers", "random"]
    assert experiment.main([*args, "--trials", "3"]) == 0
    # The same command with more trials resumes the run's study (same name, same sampler seed).
    assert experiment.main([*args, "--trials", "6"]) == 0
    storage = make_storage(str(out / "studies.journal"))
    (summary,) = optuna.get_all_study_summaries(storage)
    trials = optuna.load_study(study_name=summary.study_name, storage=storage).trials
    assert len(trials) == 6
    draws = [tuple(sorted(t.params.items())) for t in trials]
    assert len(set(draws)) == 6, "the resumed run repeated its first draws"


def test_a_trial_failed_by_an_interruption_is_redone_when_the_run_resumes(tmp_path):
    import optuna
    from optuna.trial import TrialState
    from upright_optimize.study import make_storage
    out = tmp_path / "exp"
    args = ["--quick", "--out", str(out), "--workers", "1", "--speed-guard", "off", "--falls", "back",
            "--samplers", "random", "--trials", "2"]
    assert experiment.main(args) == 0
    storage = make_storage(str(out / "studies.journal"))
    (summary,) = optuna.get_all_study_summaries(storage)
    study = optuna.load_study(study_name=summary.study_name, storage=storage)
    # What an interrupted run leaves: a trial told FAIL (the Runner's Ctrl-C handling).
    study.tell(study.ask(), state=TrialState.FAIL)
    assert experiment.main(args) == 0
    states = [t.state for t in study.trials]
    assert states.count(TrialState.COMPLETE) == 2 and states.count(TrialState.FAIL) == 1
    assert experiment.main([*args[:-1], "3"]) == 0
    assert [t.state for t in study.trials].count(TrialState.COMPLETE) == 3
