"""Two upright-optimize processes on one study: a journal file, and a real PostgreSQL server."""

import os

import optuna
import pytest

from conftest import FAST, journal, start_cli

PG_ENV = "UPRIGHT_TEST_POSTGRES_DSN"


def two_processes(tmp_path, storage_arg: str, study: str, trials: int = 3):
    args = ["--robot", "wolfgang", "--fall", "front", "--sampler", "tpe", "--objectives", "STH",
            "--trials", str(trials), "--workers", "1", "--storage", storage_arg, "--study", study, *FAST]
    procs = [start_cli(args, tmp_path) for _ in range(2)]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, out + err


def check_shared(study, trials_each: int = 3):
    trials = study.trials
    numbers = [t.number for t in trials]
    assert sorted(numbers) == list(range(2 * trials_each)), numbers  # no duplicates, none lost
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
    assert len({t.user_attrs["process_pid"] for t in trials}) == 2, "both processes told trials"
    assert sum("fixed_params" in t.system_attrs for t in trials) == 1, "one seed trial, not one per process"
    # Seeds come from the trial number, so the two processes never repeat a terrain.
    assert len({tuple(t.user_attrs["seeds"]) for t in trials}) == len(trials)


def test_two_processes_share_a_journal_file(tmp_path):
    j = tmp_path / "shared.journal"
    two_processes(tmp_path, str(j), "shared")
    check_shared(optuna.load_study(study_name="shared", storage=journal(j)))


@pytest.mark.skipif(not os.environ.get(PG_ENV) and not os.environ.get("UPRIGHT_REQUIRE_POSTGRES"),
                    reason=f"set {PG_ENV} to a PostgreSQL URL (.ci/run does)")
def test_two_processes_share_a_postgresql_study(tmp_path):
    dsn = os.environ.get(PG_ENV)
    assert dsn, f"UPRIGHT_REQUIRE_POSTGRES is set but {PG_ENV} is not"
    name = f"shared-{os.getpid()}-{tmp_path.name}"
    two_processes(tmp_path, dsn, name)
    from upright_optimize.study import make_storage

    storage = make_storage(dsn)
    try:
        check_shared(optuna.load_study(study_name=name, storage=storage))
    finally:
        optuna.delete_study(study_name=name, storage=storage)
