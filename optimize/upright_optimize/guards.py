"""Sim-to-real guards (paper VI, VII): no phase faster than the servos can move, no
self-collisions.

Minimum phase durations. The motions are rest-to-rest quintic splines (zero velocity and
acceleration at every keyframe), whose peak speed over a phase of duration T that moves a
joint by Δq is 15/8·|Δq|/T. A phase is therefore too short when, for some joint,

    15/8 · |Δq| / T  >  factor · ω_no_load(joint servo)

i.e. T_min(phase) = max over joints of 15/8·|Δq|/(factor·ω_no_load). Δq is taken from the
joint goals of the sampled parameters (`upright trajectory`, 200 Hz) between the ends of
consecutive phases, so the bound follows the actual kinematics of the trial instead of a
guess from the parameter ranges.

Jumps. A goal can also move faster than its servo inside a phase that is long enough: the IK
switching branches from one tick to the next (a shoulder turning 4.8 rad in 5 ms). The servo
would swing at full speed the long way round. So every tick's speed |Δq|/Δt is checked against
factor · ω_no_load too; its violation is the time the move needs at that speed minus the tick.

A trial whose trajectory cannot be computed is not rejected here; the simulator judges it.
"""

from __future__ import annotations

from dataclasses import dataclass

QUINTIC_PEAK = 15.0 / 8.0


@dataclass
class PhaseCheck:
    phase: str
    duration_s: float
    min_duration_s: float
    joint: str

    @property
    def too_fast(self) -> bool:
        return self.duration_s + 1e-9 < self.min_duration_s


def phase_checks(header: list[str], rows: list[list], speeds: dict[str, float],
                 factor: float = 1.0) -> list[PhaseCheck]:
    """One check per phase of a joint trajectory (header: t_s, phase, roles...)."""
    runs: list[list] = []  # [phase, last row index]
    for i, r in enumerate(rows):
        if runs and runs[-1][0] == r[1]:
            runs[-1][1] = i
        else:
            runs.append([r[1], i])
    checks = []
    start = rows[0]
    for phase, last in runs:
        end = rows[last]
        T = end[0] - start[0]
        worst, joint = 0.0, ""
        for j in range(2, len(header)):
            w = speeds.get(header[j])
            if not w:
                continue
            need = QUINTIC_PEAK * abs(end[j] - start[j]) / (factor * w)
            if need > worst:
                worst, joint = need, header[j]
        if T > 0 or worst > 0:
            checks.append(PhaseCheck(phase, T, worst, joint))
        start = end
    return checks


def too_fast(checks: list[PhaseCheck]) -> list[PhaseCheck]:
    return [c for c in checks if c.too_fast]


@dataclass
class TickCheck:
    """The fastest goal between two ticks of a joint trajectory."""
    t_s: float
    phase: str
    joint: str
    speed_rad_s: float
    ratio: float  # speed / (factor * no-load speed)
    violation_s: float  # time the move needs at factor * no-load speed, minus the tick

    @property
    def too_fast(self) -> bool:
        return self.ratio > 1.0 + 1e-9


def fastest_tick(header: list[str], rows: list[list], speeds: dict[str, float],
                 factor: float = 1.0) -> TickCheck | None:
    """The goal moving fastest, relative to its servo, between consecutive rows."""
    best = None
    for a, b in zip(rows, rows[1:]):
        dt = b[0] - a[0]
        if dt <= 0:
            continue
        for j in range(2, len(header)):
            w = speeds.get(header[j])
            if not w:
                continue
            dq = abs(b[j] - a[j])
            ratio = dq / dt / (factor * w)
            if best is None or ratio > best.ratio:
                best = TickCheck(b[0], b[1], header[j], dq / dt, ratio, dq / (factor * w) - dt)
    return best
