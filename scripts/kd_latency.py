#!/usr/bin/env python3
"""Stabilizer D gain against command latency: how many single attempts stand up, through `upright eval`.

Usage: scripts/kd_latency.py [--seeds 20] [--kd 0,0.04,0.06,0.1] [--latency 0,2,4,6]
       [--robots wolfgang,darwin,sigmaban] [--falls front,back] [--terrain-cm 1.0] [--workers 2]
       [--bin target/release/upright]
Every robot x fall x D gain (both `stabilizer.pitch_kd_s` and `roll_kd_s`) x latency (servo
command latency in 2 ms simulation steps) runs the seeds as single attempts (`"replans": 0`) and
prints a Markdown table: stood / seeds and the median time to stand. Needs only the Python
standard library and a release build of `upright`.
"""
import argparse
import concurrent.futures
import statistics
import sys

from upright_eval import add_bin_argument, binary_missing, evaluate


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--kd", default="0,0.04,0.06,0.1")
    ap.add_argument("--latency", default="0,2,4,6")
    ap.add_argument("--robots", default="wolfgang,darwin,sigmaban")
    ap.add_argument("--falls", default="front,back")
    ap.add_argument("--terrain-cm", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    add_bin_argument(ap)
    a = ap.parse_args()
    if binary_missing(a.bin):
        return 2
    kds = [float(k) for k in a.kd.split(",")]
    latencies = [int(t) for t in a.latency.split(",")]
    cases = [(r, f, kd, t) for r in a.robots.split(",") for f in a.falls.split(",") for kd in kds for t in latencies]

    def run(case):
        robot, fall, kd, ticks = case
        req = {"robot": robot, "fall": fall, "seeds": list(range(a.seeds)), "terrain_cm": a.terrain_cm,
               "replans": 0, "latency_ticks": ticks,
               "params": {"stabilizer.pitch_kd_s": kd, "stabilizer.roll_kd_s": kd}}
        answers = evaluate(a.bin, [req])
        return case, answers[0] if answers else {"ok": False, "error": "upright eval failed"}

    with concurrent.futures.ThreadPoolExecutor(a.workers) as pool:
        results = dict(pool.map(run, cases))
    print("| robot | fall | kd, s | " + " | ".join(f"latency {t} ({2 * t} ms)" for t in latencies) + " |")
    print("|---|---|---|" + "---|" * len(latencies))
    for robot in a.robots.split(","):
        for fall in a.falls.split(","):
            for kd in kds:
                cells = []
                for t in latencies:
                    d = results[(robot, fall, kd, t)]
                    if not d.get("ok"):
                        cells.append(f"error: {d.get('error')}")
                        continue
                    times = [r["time_to_stand_s"] for r in d["repetitions"] if r["success"]]
                    median = f", {statistics.median(times):.2f} s" if times else ""
                    cells.append(f"{len(times)}/{a.seeds}{median}")
                print(f"| {robot} | {fall} | {kd:g} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
