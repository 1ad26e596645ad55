"""From `upright eval` answers to trial values, and from trials to the paper's figures.

Objectives (paper eq. 5-8, each scaled to [0, 100] by the simulator, all minimized):
S success (0 success, 100 failure), T time to stand, P minimal |fused pitch|, H 100 - head
height in cm. A repetition counts as a failure when the simulator says so, when it ended early
(early termination), or when it had self-collisions beyond the allowed number of ticks; a
failure scores S = 100 and T = 100. The trial's objectives are the means over the
repetitions (paper V-A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

LETTERS = "STPH"
WORST = 100.0


def parse_objectives(text: str) -> str:
    t = text.strip().upper()
    if not t or any(c not in LETTERS for c in t) or len(set(t)) != len(t):
        raise ValueError(f"objectives {text!r}: expected a combination of S, T, P, H without repeats (e.g. STH)")
    return t


@dataclass
class Score:
    values: list[float]  # per objective letter, in the order asked
    means: dict[str, float]  # s, t, p, h
    successes: int
    repetitions: int
    time_to_stand_s: float  # mean over repetitions (failures count as 10 s)
    reasons: list[str]
    self_collision_ticks: list[int]
    rejected: str | None = None

    @property
    def success_rate(self) -> float:
        return self.successes / self.repetitions if self.repetitions else 0.0


def score(answer: dict[str, Any], objectives: str, max_self_collision_ticks: int | None = 0,
          too_fast: bool = False) -> Score:
    """Scores an ok answer of `upright eval`. `max_self_collision_ticks` None: no limit.
    `too_fast`: the speed guard failed the trial, so no repetition counts as standing (P and H
    are kept: they still tell the sampler how close it came)."""
    reps = answer["repetitions"]
    sums = dict.fromkeys("stph", 0.0)
    successes, times, reasons, ticks = 0, [], [], []
    for r in reps:
        ob = {k: _num(r["objectives"].get(k)) for k in "stph"}
        n_ticks = int(r.get("self_collision_ticks") or 0)
        ok = bool(r.get("success"))
        reason = str(r.get("reason"))
        if ok and max_self_collision_ticks is not None and n_ticks > max_self_collision_ticks:
            ok, reason = False, "self_collision"
        if ok and too_fast:
            ok, reason = False, "too_fast"
        if not ok:
            ob["s"], ob["t"] = WORST, WORST
        t = _num(r.get("time_to_stand_s"), 10.0) if ok else 10.0
        successes += ok
        times.append(t)
        reasons.append(reason)
        ticks.append(n_ticks)
        for k in "stph":
            sums[k] += ob[k]
    n = len(reps)
    means = {k: sums[k] / n for k in "stph"}
    return Score([means[c.lower()] for c in objectives], means, successes, n,
                 sum(times) / n, reasons, ticks)


def rejected(objectives: str, repetitions: int, why: str) -> Score:
    """A trial refused before simulating (a guard): every repetition a failure, worst values."""
    means = dict.fromkeys("stph", WORST)
    return Score([WORST] * len(objectives), means, 0, repetitions, 10.0,
                 [why] * repetitions, [0] * repetitions, rejected=why)


def _num(v, default: float = WORST) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return default
    return f if math.isfinite(f) else default


# --- per-study figures -------------------------------------------------------------------

def completed(trials) -> list:
    from optuna.trial import TrialState

    return sorted((t for t in trials if t.state == TrialState.COMPLETE), key=lambda t: t.number)


def tts(trials) -> int | None:
    """Trials to success: the 1-based position (by trial number, among finished trials) of the
    first trial where at least one repetition stood up; None if none did."""
    for i, t in enumerate(completed(trials), 1):
        if t.user_attrs.get("successes", 0) >= 1:
            return i
    return None


def best_time(trials) -> float | None:
    """The best mean time to stand of a trial whose repetitions all succeeded."""
    times = [t.user_attrs["time_to_stand_s"] for t in completed(trials)
             if t.user_attrs.get("success_rate", 0) >= 1.0 and "time_to_stand_s" in t.user_attrs]
    return min(times) if times else None


def best_trial(trials):
    """Paper V-B: first the success rate over all repetitions, then the time; ties by the sum
    of the objectives, then the earlier trial."""
    done = [t for t in completed(trials) if "success_rate" in t.user_attrs]
    if not done:
        return None
    return min(done, key=lambda t: (-t.user_attrs["success_rate"], t.user_attrs["time_to_stand_s"],
                                    sum(t.values), t.number))
