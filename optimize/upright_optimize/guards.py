"""Sim-to-real guards (paper VI, VII): no phase faster than the servos can move, no
self-collisions.

Minimum phase durations. The motions are quintic splines that start and end at rest at their
limb's keyframes. A joint rests at a phase end where its limb has a keyframe; where it has none
(the hands between hands_front and torso_45) it moves on through the phase end, and the move
spans those phases. Δq is the goal's total travel over a move from rest to rest (exact for a
one-way move, the bound for one that turns back), taken from the joint goals of the sampled
parameters (`upright trajectory` at the 500 Hz control rate the simulator runs; the arm goals
depend on the rate), so the bound follows the actual kinematics of the trial instead of a guess
from the parameter ranges. A move that lasts T is too fast when

    peak · |Δq| / T  >  factor · ω_no_load(joint servo).

For the legs and the head, peak = 15/8, the peak speed of the rest-to-rest quintic: the servo
can follow the plan as planned, and the legs carry and balance the robot. For the arms, peak = 1:
the servo can make the move at all in that time. An arm's goals already reach it through the
engine's speed limit (its IK is best effort and jumps, see below), so an arm whose plan asks more
than its servo's speed moves at that speed and arrives late, as the simulated servo does (its
torque falls to zero at the no-load speed); what the guard rules out is a move that even the
servo at full speed cannot finish within its phases.

The legs, tick by tick. The bound above takes each joint's move as a quintic in time, but the
splines are Cartesian: the IK maps them to joints nonlinearly, and a leg joint can move much
faster than the bound for a few ticks (where a small Cartesian step takes a large joint step,
e.g. near a stretched knee). So the plan's leg joints before the engine's speed limit (`upright trajectory
--targets`) are checked at every tick against factor · ω_no_load; a violation is the time the
fastest tick's move needs at that speed minus the tick. The arms are checked by the phase bound
only: their IK is best effort and jumps where a hand leaves its reach or an arm joint meets its
limit, which the engine's limit turns at the servo's speed (the arm is late, the robot is
carried by the legs).

A trial whose trajectory cannot be computed is not rejected here; the simulator judges it.
"""

from __future__ import annotations

from dataclasses import dataclass

QUINTIC_PEAK = 15.0 / 8.0
#: An arm's move needs only its travel at the servo's speed (see the module notes).
ARM_PEAK = 1.0
# A joint is at rest at a phase end when its goal moves slower than this fraction of its servo's
# no-load speed there.
REST_FRACTION = 0.02


@dataclass
class PhaseCheck:
    phase: str  # the phase, or consecutive phases joined by "+" that one move spans
    duration_s: float
    min_duration_s: float
    joint: str

    @property
    def too_fast(self) -> bool:
        return self.duration_s + 1e-9 < self.min_duration_s


def _phase_ends(rows: list[list]) -> list[tuple[str, int]]:
    """(phase, index of its last row) for each run of rows with the same phase."""
    runs: list[tuple[str, int]] = []
    for i, r in enumerate(rows):
        if runs and runs[-1][0] == r[1]:
            runs[-1] = (r[1], i)
        else:
            runs.append((r[1], i))
    return runs


def _speed(rows: list[list], i: int, j: int) -> float:
    a, b = rows[max(i - 1, 0)], rows[min(i + 1, len(rows) - 1)]
    dt = b[0] - a[0]
    return abs(b[j] - a[j]) / dt if dt > 0 else 0.0


def phase_checks(header: list[str], rows: list[list], speeds: dict[str, float],
                 factor: float = 1.0) -> list[PhaseCheck]:
    """One check per phase, or per run of phases one move spans, of a joint trajectory
    (header: t_s, phase, roles...): the joint needing the longest duration there."""
    ends = _phase_ends(rows)
    worst: dict[tuple[int, int], PhaseCheck] = {}
    for j in range(2, len(header)):
        w = speeds.get(header[j])
        if not w:
            continue
        first, start = 0, 0
        for k, (_, last) in enumerate(ends):
            if k + 1 < len(ends) and _speed(rows, last, j) >= REST_FRACTION * w:
                continue  # still moving: the move goes on into the next phase
            travel = sum(abs(rows[i + 1][j] - rows[i][j]) for i in range(start, last))
            need = peak(header[j]) * travel / (factor * w)
            key = (first, k)
            if key not in worst or need > worst[key].min_duration_s:
                name = "+".join(p for p, _ in ends[first:k + 1])
                worst[key] = PhaseCheck(name, rows[last][0] - rows[start][0], need, header[j])
            first, start = k + 1, last
    return [c for _, c in sorted(worst.items()) if c.duration_s > 0 or c.min_duration_s > 0]


def too_fast(checks: list[PhaseCheck]) -> list[PhaseCheck]:
    return [c for c in checks if c.too_fast]


LEG_JOINT_WORDS = ("hip", "knee", "ankle")
ARM_JOINT_WORDS = ("shoulder", "elbow")


def is_leg(joint: str) -> bool:
    return any(w in joint for w in LEG_JOINT_WORDS)


def is_arm(joint: str) -> bool:
    return any(w in joint for w in ARM_JOINT_WORDS)


def peak(joint: str) -> float:
    """Peak over mean speed that a move of this joint is bounded with."""
    return ARM_PEAK if is_arm(joint) else QUINTIC_PEAK


@dataclass
class TickCheck:
    """The fastest joint between two ticks of a joint trajectory."""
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
                 factor: float = 1.0, joints=is_leg) -> TickCheck | None:
    """The joint among those `joints` accepts (by name; default the legs') moving fastest,
    relative to its servo, between consecutive rows."""
    best = None
    for a, b in zip(rows, rows[1:]):
        dt = b[0] - a[0]
        if dt <= 0:
            continue
        for j in range(2, len(header)):
            w = speeds.get(header[j])
            if not w or not joints(header[j]):
                continue
            dq = abs(b[j] - a[j])
            ratio = dq / dt / (factor * w)
            if best is None or ratio > best.ratio:
                best = TickCheck(b[0], b[1], header[j], dq / dt, ratio, dq / (factor * w) - dt)
    return best
