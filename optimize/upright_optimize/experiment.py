"""The paper's experiment (section V-A, Fig. 4, Fig. 5, Table I): for each robot x fall x
sampler x objective set, N runs of M trials; a table of mean TTS and mean best time, and
history plots.

    upright-experiment                      # full size: 5 runs x 500 trials x 3 repetitions (hours)
    upright-experiment --quick              # CI size: a few trials, one run
    upright-experiment --robots wolfgang --falls front,back --samplers motpe --objectives STH

Studies go to one storage (default a journal file in --out), named
exp-ROBOT-FALL-SAMPLER-OBJECTIVES-runK; rerunning the command resumes unfinished studies.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import optuna  # noqa: E402

from . import plots, scoring  # noqa: E402
from .cli import default_workers, interrupt_on_sigterm  # noqa: E402
from .study import Config, Runner, create_study, make_storage, search_space  # noqa: E402
from .upright import UsageError, read_params, robot_dir, upright_bin  # noqa: E402
from .validate import HELD_OUT_SEED_OFFSET, check_seed_count, validate  # noqa: E402

FULL = {"robots": "wolfgang", "falls": "front,back", "samplers": "motpe,tpe,cmaes,random",
        "objectives": "ST,STH,STP,STPH", "runs": 5, "trials": 500, "repetitions": 3, "terrain_cm": 1.0}
QUICK = {"robots": "wolfgang", "falls": "front", "samplers": "motpe,tpe", "objectives": "STH",
         "runs": 1, "trials": 4, "repetitions": 1, "terrain_cm": 0.0}
#: Paper Table I (MOTPE + STH, PyBullet): robot -> fall -> (TTS, time s).
PAPER = {"wolfgang": {"front": (21.0, 2.7), "back": (29.4, 2.1)}}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="upright-experiment", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="CI size (overrides unset sizes)")
    for k in ("robots", "falls", "samplers", "objectives"):
        p.add_argument(f"--{k}", default=None, help=f"comma-separated (full default: {FULL[k]})")
    p.add_argument("--runs", type=int, default=None, help=f"runs per combination (default {FULL['runs']})")
    p.add_argument("--trials", type=int, default=None, help=f"trials per run (default {FULL['trials']})")
    p.add_argument("--repetitions", type=int, default=None, help=f"attempts per trial (default {FULL['repetitions']})")
    p.add_argument("--terrain-cm", type=float, default=None, help="terrain amplitude, cm (default 1.0)")
    p.add_argument("--workers", type=int, default=None, help="workers (default one per core)")
    p.add_argument("--speed-guard", default="fail", choices=("fail", "reject", "off"))
    p.add_argument("--max-self-collision-ticks", type=int, default=0)
    p.add_argument("--no-early-termination", action="store_true", help="run hopeless attempts to the end")
    p.add_argument("--validate", type=int, default=0, metavar="N",
                   help="run each run's best trial once on N held-out seeds and add how many stood to the "
                        "table (default 0: no check)")
    p.add_argument("--out", type=Path, default=Path("experiment-results"), help="output directory")
    p.add_argument("--storage", default=None, help="storage (default OUT/studies.journal)")
    p.add_argument("--upright-bin", default=None)
    return p


def main(argv: list[str] | None = None) -> int:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    interrupt_on_sigterm()
    try:
        run(argv)
    except UsageError as e:
        print(f"upright-experiment: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("upright-experiment: interrupted; running trials were marked failed, the same "
              "command resumes", file=sys.stderr)
        return 130
    return 0


def run(argv: list[str] | None = None) -> dict:
    a = parser().parse_args(argv)
    size = QUICK if a.quick else FULL
    get = lambda k: getattr(a, k) if getattr(a, k) is not None else size[k]  # noqa: E731
    robots, falls = get("robots").split(","), get("falls").split(",")
    samplers, objective_sets = get("samplers").split(","), [scoring.parse_objectives(o) for o in get("objectives").split(",")]
    runs, trials, reps = get("runs"), get("trials"), get("repetitions")
    terrain = get("terrain_cm")
    check_seed_count(a.validate)
    binary = upright_bin(a.upright_bin)
    a.out.mkdir(parents=True, exist_ok=True)
    storage = make_storage(a.storage or str(a.out / "studies.journal"))
    workers = a.workers or default_workers()
    rows, t_start = [], time.monotonic()
    for robot in robots:
        robot_dir(robot)
        for fall in falls:
            searched, _ = search_space(read_params(binary, robot, fall), "trajectory")
            for sampler in samplers:
                for objs in objective_sets:
                    studies, held_out = [], []
                    for r in range(runs):
                        name = f"exp-{robot}-{fall}-{sampler}-{objs}-run{r}"
                        cfg = Config(binary=binary, robot=robot, fall=fall, sampler=sampler, objectives=objs,
                                     trials=trials, workers=workers, repetitions=reps, terrain_cm=terrain,
                                     seed_base=1_000_000 * r, sampler_seed=r, speed_guard=a.speed_guard,
                                     early_termination=not a.no_early_termination,
                                     max_self_collision_ticks=None if a.max_self_collision_ticks < 0 else a.max_self_collision_ticks,
                                     # From scratch, as in the paper: enqueueing the tuned
                                     # motions.toml values as trial 0 would make TTS 1 (and
                                     # CMA-ES would search around them).
                                     enqueue_current=False, log=lambda s: None)
                        study = create_study(cfg, storage, name, searched)
                        # Counted as TTS counts them: a trial failed by an interruption (or
                        # a worker that broke) is not one of the run's trials, so it is redone.
                        done = len(scoring.completed(study.trials))
                        cfg.trials = max(0, trials - done)
                        t0 = time.monotonic()
                        if cfg.trials:
                            Runner(cfg, study, searched).run()
                        dt = time.monotonic() - t0
                        print(f"{name}: {trials} trials, TTS {scoring.tts(study.trials)}, best time "
                              f"{scoring.best_time(study.trials)} ({dt:.0f} s)", file=sys.stderr, flush=True)
                        studies.append(study)
                        held_out.append(check_best(cfg, study, a.validate))
                    rows.append(summarize(robot, fall, sampler, objs, studies, held_out))
                    plot_runs(studies, a.out / f"history-{robot}-{fall}-{sampler}-{objs}.png", objs)
    wall = time.monotonic() - t_start
    write_table(rows, a.out, wall, {"runs": runs, "trials": trials, "repetitions": reps, "terrain_cm": terrain,
                                    "workers": workers, "early_termination": not a.no_early_termination})
    return {"rows": rows, "wall_time_s": wall}


def check_best(cfg: Config, study, n: int) -> dict | None:
    """The run's best trial on `n` held-out seeds (from the run's seed base + 10**9), or None."""
    best = scoring.best_trial(study.trials)
    if not n or best is None:
        return None
    first = cfg.seed_base + HELD_OUT_SEED_OFFSET
    return {"trial": best.number, **validate(cfg, best.params, list(range(first, first + n)))}


def summarize(robot, fall, sampler, objs, studies, held_out) -> dict:
    ttss = [scoring.tts(s.trials) for s in studies]
    times = [scoring.best_time(s.trials) for s in studies]
    found = [x for x in ttss if x is not None]
    timed = [x for x in times if x is not None]
    return {"robot": robot, "fall": fall, "sampler": sampler, "objectives": objs, "runs": len(studies),
            "runs_with_success": len(found), "mean_tts": statistics.mean(found) if found else None,
            "runs_all_standing": len(timed), "mean_best_time_s": statistics.mean(timed) if timed else None,
            "tts": ttss, "best_time_s": times, "held_out": held_out, "paper": PAPER.get(robot, {}).get(fall) if (sampler, objs) == ("motpe", "STH") else None}


def plot_runs(studies, path: Path, objs: str) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, s in enumerate(studies):
        plots.history_axes(ax, s.trials, objs, label=s.study_name, color=colors[i % len(colors)])
    ax.set_xlabel("trial")
    ax.set_ylabel(f"{'+'.join(objs)}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _f(x, fmt):
    return "-" if x is None else fmt % x


def write_table(rows, out: Path, wall: float, size: dict) -> None:
    checked = any(h for r in rows for h in r["held_out"])
    lines = [f"Runs {size['runs']} x {size['trials']} trials x {size['repetitions']} repetitions, terrain "
             f"{size['terrain_cm']} cm, {size['workers']} workers, early termination "
             f"{'on' if size['early_termination'] else 'off'}; wall time {wall / 60:.1f} min.", "",
             "| robot | fall | sampler | objectives | mean TTS (runs with a success) | mean best time s (runs all standing) | "
             + ("best trial on held-out seeds, stood per run | " if checked else "") + "paper TTS / time |",
             "|---|---|---|---|---|---|" + ("---|" if checked else "") + "---|"]
    for r in rows:
        paper = "-" if not r["paper"] else f"{r['paper'][0]} / {r['paper'][1]} s"
        held = ", ".join("-" if h is None else f"{h['stood']}/{h['runs']}" for h in r["held_out"])
        lines.append(f"| {r['robot']} | {r['fall']} | {r['sampler']} | {r['objectives']} | "
                     f"{_f(r['mean_tts'], '%.1f')} ({r['runs_with_success']}/{r['runs']}) | "
                     f"{_f(r['mean_best_time_s'], '%.2f')} ({r['runs_all_standing']}/{r['runs']}) | "
                     + (f"{held} | " if checked else "") + f"{paper} |")
    text = "\n".join(lines) + "\n"
    (out / "table.md").write_text(text)
    (out / "results.json").write_text(json.dumps({"size": size, "wall_time_s": wall, "rows": rows}, indent=2))
    with open(out / "table.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["robot", "fall", "sampler", "objectives", "mean_tts", "runs_with_success", "mean_best_time_s", "runs_all_standing", "runs"])
        for r in rows:
            w.writerow([r[k] for k in ("robot", "fall", "sampler", "objectives", "mean_tts", "runs_with_success",
                                       "mean_best_time_s", "runs_all_standing", "runs")])
    print(text)


if __name__ == "__main__":
    sys.exit(main())
