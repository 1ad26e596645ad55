"""The Rust side: where the `upright` binary and the robots are, the search space from
`upright params`, motion files edited with tomlkit, and joint goals from `upright trajectory`."""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import tempfile
import tomllib
from dataclasses import dataclass
from pathlib import Path

import tomlkit

#: The repository root (this file is optimize/upright_optimize/upright.py).
REPO_ROOT = Path(__file__).resolve().parents[2]

#: Falls to optimize for; "side" scores both side falls in every trial (`upright eval` runs
#: each seed left and right), since one side roll serves both.
FALLS = ("front", "back", "left", "right", "side")


def motion_of(fall: str) -> str:
    """The motion whose parameters and joint goals stand for `fall`: a side search reads the
    left fall's (the right one's are their mirror image)."""
    return "left" if fall == "side" else fall


def falls_per_seed(fall: str) -> int:
    """How many attempts one seed gives: two for "side" (left and right), else one."""
    return 2 if fall == "side" else 1


class UsageError(Exception):
    """A problem the user can fix (bad argument, missing binary, unknown robot): printed
    without a traceback."""


def upright_bin(explicit: str | None = None) -> Path:
    """The `upright` binary: `explicit`, else `$UPRIGHT_BIN`, else target/release/upright in
    the repository. Relative paths are taken from the repository root."""
    raw = explicit or os.environ.get("UPRIGHT_BIN") or "target/release/upright"
    path = Path(raw)
    if not path.is_absolute():
        path = REPO_ROOT / path
    if not path.is_file() or not os.access(path, os.X_OK):
        raise UsageError(
            f"the upright binary was not found at {path} (build it with "
            "`cargo build --release --bin upright` in the repository root, or point "
            "--upright-bin / UPRIGHT_BIN at it)"
        )
    return path


def robot_dir(robot: str) -> Path:
    """The directory of `robot`: `robot` itself if it holds a robot.toml (a path), else
    robots/<robot> in the repository (the binary resolves names the same way)."""
    p = Path(robot)
    if (p / "robot.toml").is_file():
        return p.resolve()
    d = REPO_ROOT / "robots" / robot
    if not robot or not (d / "robot.toml").is_file():
        known = sorted(x.name for x in (REPO_ROOT / "robots").iterdir() if (x / "robot.toml").is_file())
        raise UsageError(f"unknown robot {robot!r}: expected one of {', '.join(known)} or a robot directory")
    return d


def robot_arg(robot: str) -> str:
    """What to pass to the binary as the robot: the name, or the absolute directory."""
    p = Path(robot)
    return str(p.resolve()) if (p / "robot.toml").is_file() else robot


@dataclass(frozen=True)
class Param:
    """One searchable parameter, as `upright params` reports it."""

    name: str
    section: str
    key: str
    value: float
    unit: str
    low: float
    high: float
    doc: str = ""


def read_params(binary: Path, robot: str, motion: str) -> list[Param]:
    """The parameters of `motion` (e.g. front) of `robot`, from `upright params`."""
    if motion not in FALLS:
        raise UsageError(f"unknown fall {motion!r}: expected one of {', '.join(FALLS)}")
    cmd = [str(binary), "params", "--robot", robot_arg(robot), "--motion", motion_of(motion)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except OSError as e:
        raise UsageError(f"could not run {binary}: {e}") from e
    if out.returncode != 0:
        msg = out.stderr.strip() or out.stdout.strip() or f"exit status {out.returncode}"
        raise UsageError(f"`upright params --robot {robot} --motion {motion}` failed: {msg}")
    try:
        raw = json.loads(out.stdout)
        params = [
            Param(p["name"], p["section"], p["key"], float(p["value"]), p.get("unit", ""),
                  float(p["min"]), float(p["max"]), p.get("doc", ""))
            for p in raw
        ]
    except (ValueError, KeyError, TypeError) as e:
        raise UsageError(f"`upright params` printed something that is not a parameter list: {e}") from e
    if not params:
        raise UsageError(f"`upright params --robot {robot} --motion {motion}` lists no parameters")
    return params


def servo_speeds(robot: str) -> dict[str, float]:
    """No-load speed (rad/s) per joint role, from robot.toml."""
    with open(robot_dir(robot) / "robot.toml", "rb") as f:
        cfg = tomllib.load(f)
    servos = cfg.get("servos", {})
    out = {}
    for role, j in cfg.get("joints", {}).items():
        s = servos.get(j.get("servo", ""), {})
        if "no_load_speed_rad_s" in s:
            out[role] = float(s["no_load_speed_rad_s"])
    return out


def _format_value(old, new: float):
    """`new` rounded for a motions file (1e-6 of the unit is far below what matters)."""
    v = round(float(new), 6)
    if isinstance(old, int) and not isinstance(old, bool) and v == int(v):
        return int(v)
    return v


def edited_motions(text: str, values: dict[str, float]) -> str:
    """`text` (a motions.toml) with the `value` of each "section.key" in `values` replaced,
    comments and layout kept."""
    doc = tomlkit.parse(text)
    for name, v in values.items():
        section, key = name.split(".", 1)
        try:
            entry = doc[section][key]
        except KeyError as e:
            raise UsageError(f"{name} is not in the motions file") from e
        if isinstance(entry, dict) and "value" in entry:
            entry["value"] = _format_value(entry["value"], v)
        else:
            doc[section][key] = _format_value(entry, v)
    return tomlkit.dumps(doc)


def motions_path(robot: str) -> Path:
    return robot_dir(robot) / "motions.toml"


def joint_trajectory(binary: Path, robot: str, motion: str, values: dict[str, float],
                     rate_hz: int = 500, targets: bool = False) -> tuple[list[str], list[list[str | float]]] | None:
    """Joint goals of `motion` with `values` overriding motions.toml: (header, rows of
    t_s, phase, joints...); with `targets`, the plan's joint targets before the engine's
    servo-speed limit instead. None if the trajectory cannot be computed (the simulator will
    judge such a trial)."""
    src = robot_dir(robot)
    with tempfile.TemporaryDirectory(prefix="upright-traj-") as tmp:
        t = Path(tmp)
        for f in src.iterdir():
            if f.name != "motions.toml":
                (t / f.name).symlink_to(f)
        (t / "motions.toml").write_text(edited_motions((src / "motions.toml").read_text(), values))
        cmd = [str(binary), "trajectory", "--robot", str(t), "--motion", motion_of(motion),
               "--rate-hz", str(rate_hz)] + (["--targets"] if targets else [])
        try:
            out = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired):
            return None
    if out.returncode != 0:
        return None
    rows = list(csv.reader(io.StringIO(out.stdout)))
    if len(rows) < 2:
        return None
    header = rows[0]
    data = [[float(x) if i != 1 else x for i, x in enumerate(r)] for r in rows[1:]]
    return header, data
