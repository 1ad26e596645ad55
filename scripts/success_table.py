#!/usr/bin/env python3
"""Success table of the simulated stand-ups: every robot x fall, N seeds, through `upright eval`.

Usage: scripts/success_table.py [--seeds 50] [--terrain-cm 1.0] [--robots wolfgang,darwin,sigmaban]
       [--falls front,back,left,right] [--replans N] [--bin target/release/upright]
Prints a Markdown table: success rate, the rate at the first try (no re-plan after falling back
in the squat), median and worst time to stand, and the failure reasons.
Needs only the Python standard library and a release build of `upright`.
"""
import argparse
import collections
import statistics
import sys

from upright_eval import add_bin_argument, binary_missing, evaluate


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--terrain-cm", type=float, default=1.0)
    ap.add_argument("--robots", default="wolfgang,darwin,sigmaban")
    ap.add_argument("--falls", default="front,back,left,right")
    ap.add_argument("--replans", type=int, default=None,
                    help="re-plans after falling back in the squat (default: the engine's; 0: single attempts)")
    add_bin_argument(ap)
    a = ap.parse_args()
    if binary_missing(a.bin):
        return 2
    cases = [(r, f) for r in a.robots.split(",") for f in a.falls.split(",")]
    extra = {} if a.replans is None else {"replans": a.replans}
    answers = evaluate(a.bin, [
        {"id": f"{r}/{f}", "robot": r, "fall": f, "seeds": list(range(a.seeds)), "terrain_cm": a.terrain_cm, **extra}
        for r, f in cases
    ])
    if answers is None:
        return 1
    print(f"| robot | fall | success ({a.seeds} seeds, {a.terrain_cm:g} cm terrain) | at the first try | median time to stand | worst | failures |")
    print("|---|---|---|---|---|---|---|")
    for d in answers:
        if not d.get("ok"):
            print(f"| {d.get('id')} | error: {d.get('error')} ||||||")
            continue
        robot, fall = d["id"].split("/")
        reps = d["repetitions"]
        times = [r["time_to_stand_s"] for r in reps if r["success"]]
        first = sum(1 for r in reps if r["success"] and r["replans"] == 0)
        fails = collections.Counter(r["reason"] for r in reps if not r["success"])
        median = f"{statistics.median(times):.2f} s" if times else "–"
        worst = f"{max(times):.2f} s" if times else "–"
        reasons = ", ".join(f"{k} {v}" for k, v in fails.most_common()) or "–"
        rate = lambda n: f"{100 * n / len(reps):.0f} %"  # noqa: E731
        print(f"| {robot} | {fall} | {rate(len(times))} | {rate(first)} | {median} | {worst} | {reasons} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
