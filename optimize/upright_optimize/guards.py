"""Sim-to-real guards (paper VI, VII): no phase faster than the servos can move, no
self-collisions.

Minimum phase durations. The motions are rest-to-rest quintic splines (zero velocity and
acceleration at every keyframe), whose peak speed over a phase of duration T that moves a
joint by Δq is 15/8·|Δq|/T. A phase is therefore too short when, for some joint,

    15/8 · |Δq| / T  >  factor · ω_no_load(joint servo)

i.e. T_min(phase) = max over joints of 15/8·|Δq|/(factor·ω_no_load). Δq is taken from the
joint goals of the sampled parameters (`upright trajectory`, 200 Hz) between the ends of
consecutive phases, so the bound follows the actual kinematics of the trial instead of a
guess from the parameter ranges. Speeds inside a phase (e.g. the IK switching branches for
one tick) are not counted: they are not a property of the phase duration. A trial whose
trajectory cannot be computed is not rejected here; the simulator judges it.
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
