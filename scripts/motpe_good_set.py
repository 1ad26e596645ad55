#!/usr/bin/env python3
"""What MOTPE learns from, against what TPE would: the "good" trials of finished studies.

Usage: scripts/motpe_good_set.py STORAGE STUDY [STUDY ...]
STORAGE is a journal file, SQLite file or database URL as `upright-optimize --storage` takes it;
each STUDY a multi-objective study of `upright-optimize` whose objectives start with S and T
(e.g. the experiment's exp-wolfgang-front-motpe-STH-run0). TPE's Parzen estimators model two sets of trials, the good
and the rest. For a multi-objective study Optuna 5 takes 10 % of the completed trials as good,
picked by Pareto rank with a hypervolume tie-break; a single-objective study at most 25, the
lowest values. Per study this prints both sets as they would be at its last trial (the
single-objective one taken on the sum of the objectives, as `--sampler tpe` minimizes) with
their times to stand in s (T / 10), the spread of T and of the other objectives among the trials
standing in all repetitions (S = 0), and the Pareto front. Needs the optimizer's environment
(`pip install ./optimize`); it reads Optuna's TPE split, a private function of the pinned 5.1.
"""
import argparse
import statistics
import sys

import optuna
from optuna.samplers._tpe.sampler import (
    _split_complete_trials_multi_objective,
    default_gamma,
    default_gamma_multiobjective,
)

from upright_optimize.study import make_storage


def times_s(trials) -> str:
    t = sorted(tr.values[1] / 10.0 for tr in trials)
    return f"{len(t)} trials, T median {statistics.median(t):.2f} s, max {t[-1]:.2f} s"


def report(study: optuna.Study) -> None:
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    letters = str(study.user_attrs.get("objectives", ""))
    if len(study.directions) < 2 or not letters.startswith("ST") or len(done) < 2:
        print(f"{study.study_name}: not a multi-objective S, T, ... study with trials, skipped")
        return
    good, _ = _split_complete_trials_multi_objective(done, study, default_gamma_multiobjective(len(done)))
    by_sum = sorted(done, key=lambda t: sum(t.values))[: default_gamma(len(done))]
    print(f"{study.study_name}: {len(done)} completed trials")
    print(f"  MOTPE's good set: {times_s(good)}, {sum(t.values[0] == 0 for t in good)} all standing")
    print(f"  TPE's on the sum: {times_s(by_sum)}")
    standing = [t for t in done if t.values[0] == 0]
    if len(standing) >= 2:
        spread = ", ".join(f"{c} sd {statistics.pstdev(t.values[i] for t in standing):.2f}"
                           for i, c in enumerate(letters) if i > 0)
        print(f"  {len(standing)} trials all standing; {spread}")
    front = sorted(tuple(round(v, 2) for v in t.values) for t in study.best_trials)
    print(f"  Pareto front ({len(front)} trials, {letters}): {front}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("storage")
    ap.add_argument("studies", nargs="+")
    a = ap.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = make_storage(a.storage)
    for name in a.studies:
        try:
            study = optuna.load_study(study_name=name, storage=storage)
        except KeyError:
            print(f"{name}: no such study in {a.storage}", file=sys.stderr)
            return 1
        report(study)
    return 0


if __name__ == "__main__":
    sys.exit(main())
