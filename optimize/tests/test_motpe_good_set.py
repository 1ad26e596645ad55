"""scripts/motpe_good_set.py: the good sets behind the README's MOTPE-against-TPE paragraph."""
import subprocess
import sys

import optuna

from upright_optimize.study import make_storage
from upright_optimize.upright import REPO_ROOT

SCRIPT = REPO_ROOT / "scripts" / "motpe_good_set.py"


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)


def test_good_sets_spread_and_front_of_a_study_where_slower_standing_trials_hold_the_head_higher(tmp_path):
    journal = tmp_path / "studies.journal"
    study = optuna.create_study(storage=make_storage(str(journal)), study_name="s",
                                directions=["minimize"] * 3)
    study.set_user_attr("objectives", "STH")
    dists = {"x": optuna.distributions.FloatDistribution(0.0, 1.0)}
    for i in range(20):  # standing, 2.0-3.9 s, each slower one with its head 0.1 mm higher
        study.add_trial(optuna.trial.create_trial(params={"x": i / 20}, distributions=dists,
                                                  values=[0.0, 20.0 + i, 24.3 - 0.01 * i]))
    for _ in range(10):
        study.add_trial(optuna.trial.create_trial(params={"x": 0.99}, distributions=dists,
                                                  values=[100.0, 100.0, 30.0]))
    r = run(journal, "s")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "s: 30 completed trials"
    # 10 % of 30 trials, picked from the 20-trial Pareto front; the sum's 3 lowest are the fastest.
    assert lines[1].startswith("  MOTPE's good set: 3 trials,") and lines[1].endswith("3 all standing")
    assert lines[2] == "  TPE's on the sum: 3 trials, T median 2.10 s, max 2.20 s"
    assert lines[3] == "  20 trials all standing; T sd 5.77, H sd 0.06"
    assert lines[4].startswith("  Pareto front (20 trials, STH): [(0.0, 20.0, 24.3), (0.0, 21.0, 24.29)")


def test_an_unknown_study_is_named_in_the_error(tmp_path):
    journal = tmp_path / "studies.journal"
    optuna.create_study(storage=make_storage(str(journal)), study_name="s", directions=["minimize"] * 2)
    r = run(journal, "s", "no-such-study")
    assert r.returncode == 1
    assert "no-such-study: no such study" in r.stderr
