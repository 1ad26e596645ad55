"""`upright-optimize`: search a stand-up motion's parameters with Optuna in upright's simulator.

    upright-optimize --robot wolfgang --fall front --sampler motpe --objectives STH --trials 500
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import signal
import sys
from pathlib import Path

import optuna

from . import plots, scoring
from .study import MULTI, SAMPLERS, STAGES, Config, Runner, create_study, make_storage, search_space
from .upright import FALLS, UsageError, edited_motions, motions_path, read_params, robot_dir, upright_bin
from .validate import HELD_OUT_SEED_OFFSET, check_seed_count, validate


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="upright-optimize",
        description="Optimize a stand-up motion's parameters with Optuna, evaluated by a pool of "
                    "`upright eval` workers. Results go to an Optuna study (journal file, SQLite or "
                    "PostgreSQL); --write puts the best set into the robot's motions.toml.")
    p.add_argument("--robot", required=True, help="robot name (robots/<name>) or a robot directory")
    p.add_argument("--fall", "--motion", dest="fall", required=True, choices=FALLS,
                   help="which fall to stand up from (side: both side falls in every trial)")
    p.add_argument("--sampler", default="motpe", choices=SAMPLERS,
                   help="tpe, cmaes, random: minimize the sum of the objectives; motpe, nsga2: the vector (default motpe)")
    p.add_argument("--objectives", default="STH", help="any combination of S, T, P, H (paper eq. 5-8; default STH)")
    p.add_argument("--stage", default="trajectory", choices=STAGES,
                   help="trajectory: the spline parameters; stabilizer: only the [stabilizer] gains with the "
                        "trajectory fixed; all: both (default trajectory)")
    p.add_argument("--sections", metavar="LIST",
                   help="search only the stage's parameters of these motions.toml sections, comma-"
                        "separated (e.g. side: tune the roll off a side, the rest fixed)")
    p.add_argument("--base-study", metavar="NAME",
                   help="fix the non-searched parameters at the best trial of this study (same storage), "
                        "e.g. the trajectory study for --stage stabilizer; default: motions.toml values")
    p.add_argument("--trials", type=int, default=100, help="trials this process runs (default 100)")
    p.add_argument("--workers", type=int, default=None, help="upright eval workers (default: one per core)")
    p.add_argument("--repetitions", type=int, default=3, help="attempts per trial on different terrains (default 3)")
    p.add_argument("--terrain-cm", type=float, default=1.0, help="random terrain amplitude, cm (default 1.0)")
    p.add_argument("--randomize", action="store_true", help="domain randomization drawn from each seed")
    p.add_argument("--no-early-termination", action="store_true", help="run hopeless attempts to the end")
    p.add_argument("--seed", type=int, default=None, help="sampler seed (default random)")
    p.add_argument("--seed-base", type=int, default=0, help="first terrain seed (default 0)")
    p.add_argument("--fixed-seeds", action="store_true",
                   help="the same terrain seeds for every trial (default: new seeds per trial)")
    p.add_argument("--startup-trials", type=int, default=None,
                   help="random trials before the model (default: tpe 10, motpe 11*objectives-1, cmaes 1)")
    p.add_argument("--cmaes-sigma", type=float, default=None,
                   help="cmaes: initial step as a fraction of each range (default 1/6); e.g. 0.05 refines "
                        "around the motions.toml values")
    p.add_argument("--max-self-collision-ticks", type=int, default=0,
                   help="a repetition with more self-collision ticks fails (default 0); -1: no limit")
    p.add_argument("--speed-factor", type=float, default=1.0,
                   help="reject trials with a phase shorter than the servos need at this multiple of "
                        "their no-load speed (default 1.0); 0: no speed guard")
    p.add_argument("--speed-guard", default="fail", choices=("fail", "reject", "off"),
                   help="a trial with a too-short phase: fail = simulate it but count every repetition as "
                        "failed (P, H still guide the search; default), reject = do not simulate it "
                        "(worst values), off = no guard")
    p.add_argument("--retries", type=int, default=1, help="retries of a trial whose worker died (default 1)")
    p.add_argument("--worker-timeout", type=float, default=None,
                   help="seconds before a silent worker is killed (default 60 + 60 per repetition)")
    p.add_argument("--no-enqueue-current", action="store_true",
                   help="start a new study from scratch: no trial of the current motions.toml "
                        "values, and cmaes centred on the search space instead of on them")
    p.add_argument("--storage", default="upright-studies.journal",
                   help="journal file path (default upright-studies.journal), SQLite file (*.db) or URL "
                        "(sqlite:///f.db, postgresql://user:pw@host/db)")
    p.add_argument("--study", default=None,
                   help="study name; an existing study is resumed or joined (several processes or "
                        "machines can share one). Default: ROBOT-FALL-STAGE-SAMPLER-OBJECTIVES")
    p.add_argument("--validate", type=int, default=0, metavar="N",
                   help="after the study, run the best trial once on each of N held-out seeds (seeds no "
                        "trial used) and report how many stood and their median time (default 0: no check)")
    p.add_argument("--validate-seed-base", type=int, default=None, metavar="SEED",
                   help=f"first held-out seed (default --seed-base + {HELD_OUT_SEED_OFFSET:.0e}), e.g. 0 to "
                        "compare with the README's figures on seeds 0-N")
    p.add_argument("--write", action="store_true", help="write the best parameter set into motions.toml, print the diff")
    p.add_argument("--motions-file", type=Path, default=None, help="motions.toml to --write (default the robot's)")
    p.add_argument("--plots", type=Path, default=None, metavar="DIR", help="write history (and Pareto front) PNGs here")
    p.add_argument("--json", type=Path, default=None, metavar="FILE", help="write the study summary as JSON")
    p.add_argument("--upright-bin", default=None, help="the upright binary (default $UPRIGHT_BIN or target/release/upright)")
    p.add_argument("--quiet", action="store_true", help="no per-trial lines")
    return p


def check(args) -> None:
    if args.trials < 0:
        raise UsageError(f"--trials must be >= 0, got {args.trials}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if not 1 <= args.repetitions <= 1000:
        raise UsageError(f"--repetitions must be 1 to 1000, got {args.repetitions}")
    if not 0 <= args.terrain_cm <= 5:
        raise UsageError(f"--terrain-cm must be 0 to 5 cm, got {args.terrain_cm}")
    if args.speed_factor < 0:
        raise UsageError(f"--speed-factor must be >= 0, got {args.speed_factor}")
    check_seed_count(args.validate)
    if args.validate_seed_base is not None and args.validate_seed_base < 0:
        raise UsageError(f"--validate-seed-base must be >= 0, got {args.validate_seed_base}")
    if args.retries < 0:
        raise UsageError(f"--retries must be >= 0, got {args.retries}")
    if args.cmaes_sigma is not None and not 0 < args.cmaes_sigma <= 1:
        raise UsageError(f"--cmaes-sigma must be in (0, 1], got {args.cmaes_sigma}")
    try:
        args.objectives = scoring.parse_objectives(args.objectives)
    except ValueError as e:
        raise UsageError(str(e)) from e


def summary(study) -> dict:
    trials = study.trials
    best = scoring.best_trial(trials)
    done = scoring.completed(trials)
    return {
        "study": study.study_name,
        "trials": len(trials),
        "completed": len(done),
        "failed": sum(t.state == optuna.trial.TrialState.FAIL for t in trials),
        "too_fast": sum("rejected" in t.user_attrs or "too_fast" in t.user_attrs for t in done),
        "tts": scoring.tts(trials),
        "best_time_s": scoring.best_time(trials),
        "best_trial": None if best is None else {
            "number": best.number, "success_rate": best.user_attrs.get("success_rate"),
            "time_to_stand_s": best.user_attrs.get("time_to_stand_s"), "values": best.values,
            "params": best.params},
        "trial_numbers": [t.number for t in trials],
    }


def write_best(study, robot: str, target: Path | None, fixed: dict[str, float]) -> str:
    best = scoring.best_trial(study.trials)
    if best is None:
        raise UsageError(f"study {study.study_name!r} has no completed trial to write")
    path = target or motions_path(robot)
    old = path.read_text()
    new = edited_motions(old, {**fixed, **best.params})
    diff = "".join(difflib.unified_diff(old.splitlines(True), new.splitlines(True), str(path), str(path)))
    path.write_text(new)
    return diff


def run(argv: list[str] | None = None) -> dict:
    args = parser().parse_args(argv)
    check(args)
    binary = upright_bin(args.upright_bin)
    robot_dir(args.robot)  # unknown robot: a clear message before anything runs
    params = read_params(binary, args.robot, args.fall)
    sections = [x.strip() for x in args.sections.split(",")] if args.sections else None
    searched, _fixed = search_space(params, args.stage, sections)
    storage = make_storage(args.storage)
    stage_name = args.stage + ("-" + "+".join(sections) if sections else "")
    name = args.study or f"{Path(args.robot).name}-{args.fall}-{stage_name}-{args.sampler}-{args.objectives}"
    fixed: dict[str, float] = {}
    if args.base_study:
        try:
            base = optuna.load_study(study_name=args.base_study, storage=storage)
        except KeyError as e:
            raise UsageError(f"--base-study {args.base_study!r} is not in {args.storage}") from e
        bt = scoring.best_trial(base.trials)
        if bt is None:
            raise UsageError(f"--base-study {args.base_study!r} has no completed trial")
        searched_names = {p.name for p in searched}
        fixed = {k: v for k, v in bt.params.items() if k not in searched_names}
    log = (lambda s: None) if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    cfg = Config(binary=binary, robot=args.robot, fall=args.fall, sampler=args.sampler,
                 objectives=args.objectives, stage=args.stage, sections=sections, trials=args.trials,
                 workers=args.workers or default_workers(), repetitions=args.repetitions,
                 terrain_cm=args.terrain_cm, randomize=args.randomize,
                 early_termination=not args.no_early_termination, seed_base=args.seed_base,
                 fixed_seeds=args.fixed_seeds, sampler_seed=args.seed, startup_trials=args.startup_trials,
                 cmaes_sigma=args.cmaes_sigma,
                 max_self_collision_ticks=None if args.max_self_collision_ticks < 0 else args.max_self_collision_ticks,
                 speed_factor=args.speed_factor or None, speed_guard=args.speed_guard, retries=args.retries,
                 worker_timeout_s=args.worker_timeout, enqueue_current=not args.no_enqueue_current,
                 fixed=fixed, log=log)
    study = create_study(cfg, storage, name, searched)
    print(f"study {name!r} in {args.storage}: {len(searched)} parameters, {cfg.workers} workers, "
          f"{args.sampler} on {args.objectives}{' (vector)' if cfg.multi else ' (sum)'}", file=sys.stderr)
    stats = Runner(cfg, study, searched).run() if args.trials else {"trials": 0, "wall_time_s": 0.0, "restarts": 0}
    out = summary(study)
    out["this_run"] = stats
    best = out["best_trial"]
    print(f"study {name}: {out['trials']} trials ({out['completed']} completed, {out['failed']} failed, "
          f"{out['too_fast']} with phases too fast for the servos); this run {stats['trials']} trials in "
          f"{stats['wall_time_s']:.1f} s")
    print(f"TTS (trials to first success): {out['tts'] if out['tts'] is not None else 'none yet'}")
    print(f"best time, all repetitions standing: "
          f"{'%.2f s' % out['best_time_s'] if out['best_time_s'] is not None else 'none yet'}")
    if best:
        print(f"best trial {best['number']}: success rate {best['success_rate']:.2f}, "
              f"time to stand {best['time_to_stand_s']:.2f} s")
    if args.validate and best:
        first = args.seed_base + HELD_OUT_SEED_OFFSET if args.validate_seed_base is None else args.validate_seed_base
        v = validate(cfg, {**fixed, **best["params"]}, list(range(first, first + args.validate)))
        out["validation"] = v
        median = v["median_time_to_stand_s"]
        failures = ", ".join(f"{r} {n}" for r, n in v["failures"].items()) or "none"
        print(f"best trial {best['number']} on held-out seeds {v['seeds'][0]}-{v['seeds'][1]} (single attempts): "
              f"{v['stood']}/{v['runs']} stood, median {'%.2f s' % median if median is not None else '-'}; "
              f"failures: {failures}")
    if args.plots:
        written = plots.history(study, args.plots / f"{name}-history.png", args.objectives)
        if args.sampler in MULTI and len(study.directions) > 1:
            written += plots.pareto(study, args.plots / f"{name}-pareto.png", args.objectives)
        for w in written:
            print(f"plot: {w}")
    if args.write:
        diff = write_best(study, args.robot, args.motions_file, fixed)
        print(diff if diff else "motions.toml already holds the best parameter set")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2))
    return out


def interrupt_on_sigterm() -> None:
    """SIGTERM (`kill`, systemd, a batch system) stops a run as Ctrl-C does: the trials in
    flight are told FAIL, none is left RUNNING. A run started in the background by a shell
    ignores SIGINT, so this is how such a run is stopped cleanly."""
    def handler(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


def main(argv: list[str] | None = None) -> int:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    interrupt_on_sigterm()
    try:
        run(argv)
    except UsageError as e:
        print(f"upright-optimize: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("upright-optimize: interrupted; running trials were marked failed", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
