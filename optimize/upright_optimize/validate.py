"""A parameter set checked on held-out seeds: one `upright eval` attempt per seed, on seeds that
no trial of a study used, with the study's options (terrain, randomization, early termination,
single attempts). A study's best time is the best of many trials, each judged on a few
repetitions, so it favours the trial whose terrains happened to suit it; the held-out success
rate and median say how the set does on terrains it was not picked on.

A repetition succeeds as in the study (`scoring.score`: the simulator's verdict, and no more
self-collision ticks than the study allows). Times in s.
"""

from __future__ import annotations

import statistics
from collections import Counter

from . import scoring
from .study import Config, eval_request, worker_timeout_s
from .upright import UsageError
from .workers import Job, Pool, WorkerBroken

# Held-out seeds start this far above the study's --seed-base: a study would need a billion
# trials' seeds to reach them (and the experiment's runs are 10**6 apart).
HELD_OUT_SEED_OFFSET = 10**9


def check_seed_count(n: int) -> None:
    """A `--validate N` out of range is a usage error."""
    if not 0 <= n <= 10000:
        raise UsageError(f"--validate must be 0 to 10000 seeds, got {n}")


def validate(cfg: Config, values: dict[str, float], seeds: list[int]) -> dict:
    """Runs `values` once on each of `seeds` (a side fall: each seed on both sides) on a pool of
    `cfg.workers` workers; returns the runs, how many stood, their median time to stand and the
    failures' reasons."""
    try:
        pool = Pool(cfg.binary, max(1, min(cfg.workers, len(seeds))), lambda r: worker_timeout_s(cfg, r),
                    cfg.retries, cfg.log)
    except WorkerBroken as e:
        raise UsageError(str(e)) from e
    answers = []
    try:
        for s in seeds:
            pool.submit(Job(key=s, request=eval_request(cfg, f"held-out {s}", values, [s])))
        for _ in seeds:
            answers.append(pool.results.get())
    finally:
        pool.close()
    runs, times, failures = 0, [], Counter()
    for job, ans in sorted(answers, key=lambda ja: ja[0].key):
        if not ans.get("ok"):
            raise UsageError(f"held-out seed {job.key}: {ans.get('error')}")
        sc = scoring.score(ans, cfg.objectives, cfg.max_self_collision_ticks)
        runs += sc.repetitions
        for rep, reason in zip(ans["repetitions"], sc.reasons):
            if reason == "stood" and rep.get("success"):
                times.append(float(rep["time_to_stand_s"]))
            else:
                failures[reason] += 1
    return {"seeds": [seeds[0], seeds[-1]] if seeds else [], "runs": runs, "stood": len(times),
            "success_rate": len(times) / runs if runs else 0.0,
            "median_time_to_stand_s": statistics.median(times) if times else None,
            "failures": dict(sorted(failures.items()))}
