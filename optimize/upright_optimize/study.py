"""Storage, samplers, and the ask/tell loop over the worker pool."""

from __future__ import annotations

import hashlib
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import optuna
import sqlalchemy.exc
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from . import guards, scoring
from .upright import Param, UsageError, falls_per_seed, joint_trajectory, robot_arg, servo_speeds
from .workers import Job, Pool, WorkerBroken

SAMPLERS = ("tpe", "motpe", "cmaes", "random", "nsga2")
MULTI = {"motpe", "nsga2"}
#: Samplers that cannot model a constraint (Optuna's CMA-ES warns that it ignores them).
CONSTRAINT_BLIND = {"cmaes", "random"}
#: With the speed guard on, a too-fast trial's summed value for a constraint-blind sampler
#: grows by this much per second its worst phase (or leg tick) is too short: a penalty method,
#: so that CMA-ES, which ranks its samples, is led back toward what the servos can do instead
#: of seeing every too-fast trial as equally bad. A typical violation, 0.01-0.1 s, adds 10-100.
VIOLATION_PENALTY_PER_S = 1000.0
STAGES = ("trajectory", "stabilizer", "all")
STABILIZER = "stabilizer"
#: What the simulator's time to stand (and so T) measures, stored with each study: "standing",
#: until the robot stands still with its motion finished. Studies without it were scored when
#: the time ended once the trunk stopped turning, often while the robot still squatted (about
#: 1 s shorter); their T values are not comparable, so they are not resumed.
TIME_TO_STAND = "standing"


#: Tries to open an SQL storage whose schema another process may be creating at the same time.
STORAGE_CREATE_TRIES = 5


def make_storage(spec: str):
    """A journal file (default; any path, or `journal:PATH`), SQLite (`sqlite:///F.db` or a
    path ending in .db/.sqlite/.sqlite3) or any SQLAlchemy URL (e.g. `postgresql://u:p@h/db`)."""
    if "://" in spec:
        # SQLAlchemy 2.1 maps plain postgresql:// to psycopg 3; we ship psycopg2-binary.
        for plain in ("postgresql://", "postgres://"):
            if spec.startswith(plain):
                spec = "postgresql+psycopg2://" + spec[len(plain):]
        for attempt in range(STORAGE_CREATE_TRIES):
            try:
                return optuna.storages.RDBStorage(spec, heartbeat_interval=None)
            except sqlalchemy.exc.IntegrityError as e:
                # Another process created the same schema at the same moment (PostgreSQL's
                # CREATE TABLE races on its catalog): the tables exist now, so try again.
                if attempt + 1 == STORAGE_CREATE_TRIES:
                    raise UsageError(f"cannot open storage {spec!r}: {e}") from e
                time.sleep(0.2 * (attempt + 1))
            except Exception as e:  # noqa: BLE001 -- SQLAlchemy raises many kinds
                raise UsageError(f"cannot open storage {spec!r}: {e}") from e
    path = spec.removeprefix("journal:")
    if path.endswith((".db", ".sqlite", ".sqlite3")):
        return make_storage(f"sqlite:///{Path(path).resolve()}")
    Path(path).resolve().parent.mkdir(parents=True, exist_ok=True)
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def make_sampler(name: str, n_objectives: int, seed: int | None, startup: int | None,
                 x0: dict[str, float] | None, sigma0: float | None = None):
    """A sampler. With the speed guard on, trials carry the constraint `speed_violation_s`
    (Trial.set_constraint), which TPE, MOTPE and NSGA-II model; CMA-ES and random ignore it,
    so for them a too-fast trial's value carries a penalty instead (`VIOLATION_PENALTY_PER_S`).
    CMA-ES starts at `x0` (the current motions.toml values; None: the centre of the search
    space) with step size `sigma0`, a fraction of each parameter's range (Optuna's default when
    None: 1/6); a small one refines locally."""
    if name == "tpe":
        return optuna.samplers.TPESampler(multivariate=False, seed=seed,
                                          n_startup_trials=10 if startup is None else startup)
    if name == "motpe":
        # MOTPE as in the paper (Ozaki et al.): multivariate TPE on the objective vector.
        # Passed explicitly: Optuna's default for `multivariate` is not the paper's.
        n = 11 * n_objectives - 1 if startup is None else startup
        return optuna.samplers.TPESampler(multivariate=True, seed=seed, n_startup_trials=n)
    if name == "cmaes":
        # Optuna 4.9 deprecated x0 and sigma0 for removal in 6.0 and names no replacement; 5.1
        # (pinned) still honours both, and they are how a search starts at motions.toml. The
        # two FutureWarnings would print on every cmaes run, so they are silenced here only.
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="`(x0|sigma0)` has been deprecated",
                                    category=FutureWarning)
            return optuna.samplers.CmaEsSampler(x0=x0, sigma0=sigma0, seed=seed,
                                                warn_independent_sampling=False,
                                                n_startup_trials=1 if startup is None else startup)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if name == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed)
    raise UsageError(f"unknown sampler {name!r}: expected one of {', '.join(SAMPLERS)}")


def search_space(params: list[Param], stage: str,
                 sections: list[str] | None = None) -> tuple[list[Param], list[Param]]:
    """(searched, fixed) parameters of a stage: `trajectory` searches everything but the
    stabilizer, `stabilizer` only the stabilizer's gains, `all` both; `sections` (e.g.
    ["side"]) keeps only the stage's parameters of those motions.toml sections."""
    if sections:
        known = sorted({p.section for p in params})
        unknown = [s for s in sections if s not in known]
        if unknown:
            raise UsageError(f"--sections {','.join(unknown)}: this motion has no such section "
                             f"(it has {', '.join(known)})")
    if stage == "trajectory":
        pick = [p for p in params if p.section != STABILIZER]
    elif stage == "stabilizer":
        pick = [p for p in params if p.section == STABILIZER]
    elif stage == "all":
        pick = list(params)
    else:
        raise UsageError(f"unknown stage {stage!r}: expected one of {', '.join(STAGES)}")
    if sections:
        pick = [p for p in pick if p.section in sections]
    if not pick:
        what = f"stage {stage}" + (f" in sections {','.join(sections)}" if sections else "")
        raise UsageError(f"{what}: the motion has no such parameters")
    names = {p.name for p in pick}
    return pick, [p for p in params if p.name not in names]


@dataclass
class Config:
    binary: Path
    robot: str
    fall: str
    sampler: str = "motpe"
    objectives: str = "STH"
    stage: str = "trajectory"
    sections: list[str] | None = None  # only these motions.toml sections (None: the whole stage)
    trials: int = 100
    workers: int = 1
    repetitions: int = 3
    terrain_cm: float = 1.0
    randomize: bool = False
    early_termination: bool = True
    seed_base: int = 0
    fixed_seeds: bool = False
    sampler_seed: int | None = None
    startup_trials: int | None = None
    cmaes_sigma: float | None = None
    max_self_collision_ticks: int | None = 0
    speed_factor: float | None = 1.0
    speed_guard: str = "fail"  # fail: simulate but count as failed; reject: do not simulate; off
    retries: int = 1
    worker_timeout_s: float | None = None
    enqueue_current: bool = True
    fixed: dict[str, float] = field(default_factory=dict)  # overrides of non-searched params
    log: Callable[[str], None] = lambda s: print(s, file=sys.stderr, flush=True)

    @property
    def multi(self) -> bool:
        return self.sampler in MULTI


def resumed_seed(seed: int, n_trials: int) -> int:
    """The sampler seed of a process that resumes or joins a study of `n_trials` trials
    started with `seed`: the same for the same study state (a resumed run is reproducible), a
    different one for every state, so its draws are new."""
    digest = hashlib.blake2b(f"{seed}:{n_trials}".encode(), digest_size=4).digest()
    return int.from_bytes(digest, "little")


def create_study(cfg: Config, storage, name: str, searched: list[Param]):
    # A study from scratch (no seed trial) starts CMA-ES at the centre of the search space, not
    # at the motions.toml values: otherwise it alone would search around the tuned motion.
    x0 = {p.name: p.value for p in searched} if cfg.enqueue_current else None
    sampler = make_sampler(cfg.sampler, len(cfg.objectives), cfg.sampler_seed, cfg.startup_trials,
                           x0, cfg.cmaes_sigma)
    n_dir = len(cfg.objectives) if cfg.multi else 1
    created = True
    try:
        # Only the process that creates the study sets it up (several may start at once).
        study = optuna.create_study(storage=storage, study_name=name, sampler=sampler,
                                    directions=["minimize"] * n_dir)
    except optuna.exceptions.DuplicatedStudyError:
        created = False
        study = optuna.load_study(study_name=name, storage=storage, sampler=sampler)
    except ValueError as e:
        raise UsageError(f"study {name!r}: {e}") from e
    # "params" last: a joining process waits for it as the sign that the creator is done.
    attrs = {"robot": cfg.robot, "fall": cfg.fall, "objectives": cfg.objectives,
             "multi_objective": cfg.multi, "stage": cfg.stage, "sections": cfg.sections,
             "time_to_stand": TIME_TO_STAND, "params": [p.name for p in searched]}
    old = study.user_attrs
    if not created:
        for _ in range(50):  # the creating process may still be writing the attributes
            if old.get("params") is not None:
                break
            time.sleep(0.1)
            old = study.user_attrs
        if old.get("time_to_stand") != TIME_TO_STAND:
            raise UsageError(f"study {name!r} was scored with an earlier time to stand (until the "
                             "trunk stopped turning, not until the robot stood): its T values do not "
                             "compare with this version's; start a new study (another --study name)")
        for k, v in attrs.items():
            if k in old and old[k] != v:
                raise UsageError(f"study {name!r} exists with {k} = {old[k]!r}, not {v!r}: "
                                 "choose another --study name or the study's settings")
        if len(study.directions) != n_dir:
            raise UsageError(f"study {name!r} has {len(study.directions)} objectives, this run {n_dir}")
        if cfg.sampler_seed is not None:
            # A seeded sampler would start its random draws over and repeat the study's first
            # trials (a random sampler exactly; TPE and MOTPE within their start-up).
            study.sampler = make_sampler(cfg.sampler, len(cfg.objectives),
                                         resumed_seed(cfg.sampler_seed, len(study.trials)),
                                         cfg.startup_trials, x0, cfg.cmaes_sigma)
    else:
        for k, v in attrs.items():
            study.set_user_attr(k, v)
        study.set_user_attr("sampler", cfg.sampler)
        study.set_user_attr("repetitions", cfg.repetitions)
        study.set_user_attr("terrain_cm", cfg.terrain_cm)
        if cfg.enqueue_current:
            # The paper's seed trial: the current motions.toml values.
            study.enqueue_trial({p.name: p.value for p in searched})
    return study


def eval_request(cfg: Config, request_id, values: dict[str, float], seeds: list[int]) -> dict:
    """The `upright eval` request for parameter set `values` on `seeds`, with `cfg`'s options."""
    return {"id": request_id, "robot": robot_arg(cfg.robot), "fall": cfg.fall, "params": values,
            "seeds": seeds, "terrain_cm": cfg.terrain_cm, "randomize": cfg.randomize,
            "early_termination": cfg.early_termination,
            # One attempt per repetition, as in the paper: a motion that stands up only after
            # the engine started it again would otherwise score as a success.
            "replans": 0}


def worker_timeout_s(cfg: Config, req: dict) -> float:
    """Seconds before a worker silent on `req` is killed."""
    if cfg.worker_timeout_s:
        return cfg.worker_timeout_s
    return 60.0 + 60.0 * len(req.get("seeds", [0]))


class Runner:
    """Runs `cfg.trials` trials of one study on a pool of workers (ask/tell)."""

    def __init__(self, cfg: Config, study, searched: list[Param]):
        self.cfg, self.study, self.searched = cfg, study, searched
        self.dists = {p.name: FloatDistribution(p.low, p.high) for p in searched}
        self.speeds = servo_speeds(cfg.robot) if cfg.speed_factor else {}
        self.consecutive_errors = 0

    def seeds(self, number: int) -> list[int]:
        r = self.cfg.repetitions
        base = self.cfg.seed_base if self.cfg.fixed_seeds else self.cfg.seed_base + number * r
        return list(range(base, base + r))

    def timeout(self, req: dict) -> float:
        return worker_timeout_s(self.cfg, req)

    @property
    def guarded(self) -> bool:
        return bool(self.cfg.speed_factor) and self.cfg.speed_guard != "off" and self.cfg.stage != "stabilizer"

    def speed_guard(self, job: Job, values: dict[str, float]) -> dict | None:
        """Checks the phase durations (see guards.py); notes the outcome in job.extra."""
        if not self.guarded:
            return None
        traj = joint_trajectory(self.cfg.binary, self.cfg.robot, self.cfg.fall, values)
        planned = joint_trajectory(self.cfg.binary, self.cfg.robot, self.cfg.fall, values, targets=True)
        if traj is None or planned is None:
            job.extra["speed_violation_s"] = 0.0
            return None
        factor = self.cfg.speed_factor
        bad = guards.too_fast(guards.phase_checks(*traj, self.speeds, factor))
        tick = guards.fastest_tick(*planned, self.speeds, factor)
        jump = tick if tick is not None and tick.too_fast else None
        job.extra["speed_violation_s"] = max(
            [c.min_duration_s - c.duration_s for c in bad] + ([jump.violation_s] if jump else []), default=0.0)
        if bad:
            worst = max(bad, key=lambda c: c.min_duration_s / max(c.duration_s, 1e-9))
            job.extra["too_fast"] = (
                f"phase {worst.phase} lasts {worst.duration_s:.3f} s but {worst.joint} needs at least "
                f"{worst.min_duration_s:.3f} s at {factor:g}x its servo's no-load speed")
        elif jump:
            job.extra["too_fast"] = (
                f"the plan moves {jump.joint} at {jump.speed_rad_s:.1f} rad/s at {jump.t_s:.3f} s "
                f"({jump.phase or 'between motions'}), {jump.ratio * factor:.2f}x its servo's no-load speed "
                f"(allowed: {factor:g}x)")
        else:
            return None
        job.extra["too_fast_phases"] = [c.phase for c in bad] + ([jump.phase] if jump else [])
        if self.cfg.speed_guard == "reject":
            return {"ok": True, "rejected": job.extra["too_fast"]}
        return None

    def penalty(self, extra: dict) -> float:
        """What a constraint-blind sampler's summed value adds for the speed guard's violation."""
        if not self.guarded or self.cfg.sampler not in CONSTRAINT_BLIND:
            return 0.0
        return VIOLATION_PENALTY_PER_S * max(float(extra.get("speed_violation_s", 0.0)), 0.0)

    def job(self, trial) -> Job:
        values = {**self.cfg.fixed, **trial.params}
        req = eval_request(self.cfg, trial.number, values, self.seeds(trial.number))
        return Job(key=trial, request=req, prepare=lambda j: self.speed_guard(j, values))

    def tell(self, trial, ans: dict, extra: dict | None = None) -> str:
        cfg = self.cfg
        extra = extra or {}
        trial.set_user_attr("seeds", self.seeds(trial.number))
        trial.set_user_attr("process_pid", os.getpid())
        if cfg.fixed:
            trial.set_user_attr("fixed", cfg.fixed)  # non-searched overrides (--base-study)
        if self.guarded:
            # Constraint for TPE/NSGA-II (> 0: infeasible): how much too short the worst phase is.
            trial.set_constraint("speed_violation_s", float(extra.get("speed_violation_s", 0.0)))
        if not ans.get("ok"):
            trial.set_user_attr("error", str(ans.get("error")))
            self.study.tell(trial, state=TrialState.FAIL)
            return f"failed: {ans.get('error')}"
        if ans.get("rejected"):
            sc = scoring.rejected(cfg.objectives, cfg.repetitions * falls_per_seed(cfg.fall), "too_fast")
            trial.set_user_attr("rejected", ans["rejected"])
        else:
            sc = scoring.score(ans, cfg.objectives, cfg.max_self_collision_ticks,
                               too_fast=bool(extra.get("too_fast")))
            trial.set_user_attr("wall_time_s", ans.get("wall_time_s"))
            if extra.get("too_fast"):
                trial.set_user_attr("too_fast", extra["too_fast"])
        trial.set_user_attr("successes", sc.successes)
        trial.set_user_attr("repetitions", sc.repetitions)
        trial.set_user_attr("success_rate", sc.success_rate)
        trial.set_user_attr("time_to_stand_s", sc.time_to_stand_s)
        trial.set_user_attr("reasons", sc.reasons)
        trial.set_user_attr("self_collision_ticks", sc.self_collision_ticks)
        for k, v in sc.means.items():
            trial.set_user_attr(k, v)
        values = sc.values if cfg.multi else sum(sc.values) + self.penalty(extra)
        self.study.tell(trial, values)
        what = ans.get("rejected") or extra.get("too_fast") or ",".join(sorted(set(sc.reasons)))
        return f"{sc.successes}/{sc.repetitions} stood, {sc.time_to_stand_s:.2f} s, {cfg.objectives}={_fmt(sc.values)} ({what})"

    def run(self) -> dict:
        cfg = self.cfg
        try:
            pool = Pool(cfg.binary, cfg.workers, self.timeout, cfg.retries, cfg.log)
        except WorkerBroken as e:
            raise UsageError(str(e)) from e
        inflight: dict[int, object] = {}
        asked = told = 0
        fatal = None
        start = time.monotonic()
        try:
            while (asked < cfg.trials and fatal is None) or inflight:
                while asked < cfg.trials and fatal is None and len(inflight) < cfg.workers:
                    trial = self.study.ask(self.dists)
                    inflight[trial.number] = trial
                    pool.submit(self.job(trial))
                    asked += 1
                job, ans = pool.results.get()
                trial = job.key
                inflight.pop(trial.number, None)
                if job.attempts > 1:
                    trial.set_user_attr("attempts", job.attempts)
                    trial.set_user_attr("worker_errors", job.errors)
                msg = self.tell(trial, ans, job.extra)
                told += 1
                cfg.log(f"trial {trial.number}: {msg}")
                if ans.get("fatal"):
                    fatal = ans.get("error")
                if ans.get("ok"):
                    self.consecutive_errors = 0
                else:
                    self.consecutive_errors += 1
                    if self.consecutive_errors >= 3:
                        fatal = f"3 trials in a row failed to evaluate; the last: {ans.get('error')}"
        except BaseException:
            # Interrupted (Ctrl-C) or an error here: no trial is left RUNNING.
            pool.close()
            while not pool.results.empty():
                job, ans = pool.results.get()
                inflight.pop(job.key.number, None)
                self.tell(job.key, ans if ans.get("ok") else {"ok": False, "error": "interrupted"}, job.extra)
            for trial in inflight.values():
                trial.set_user_attr("error", "interrupted")
                self.study.tell(trial, state=TrialState.FAIL)
            raise
        pool.close()
        if fatal:
            raise UsageError(f"stopped after {told} trials: {fatal}")
        return {"trials": told, "wall_time_s": time.monotonic() - start, "restarts": pool.restarts}


def _fmt(v: list[float]) -> str:
    return "(" + ", ".join(f"{x:.1f}" for x in v) + ")"
