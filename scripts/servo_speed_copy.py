#!/usr/bin/env python3
"""A copy of a robot directory with every servo's no-load speed scaled, for sim-to-real checks.

Usage: scripts/servo_speed_copy.py ROBOT_DIR FACTOR OUT_DIR [--keep-damping]
Copies robot.urdf, motions.toml and robot.toml from ROBOT_DIR (e.g. robots/wolfgang) to OUT_DIR
and multiplies each `no_load_speed_rad_s` in robot.toml's [servos.*] tables by FACTOR (0.8: servos
20 % slower than their datasheet). The simulator's servo damping is stall torque / no-load speed
(the motor's back-EMF), so a faster copy also damps less; with --keep-damping the difference goes
to `viscous_friction_nm_s_rad` (stall torque / ω₀ − stall torque / (FACTOR·ω₀)), so only the
torque-speed line changes. Comments and layout are kept. The copy is a robot directory that
`upright sim --robot`, `upright eval` ("robot": OUT_DIR) and `upright-optimize --robot` take.
Needs only the Python standard library.
"""
import argparse
import re
import shutil
import sys
from pathlib import Path

NUMBER = r"([-+0-9.eE]+)"


def _field(table: str, key: str) -> re.Match | None:
    """`key = NUMBER` at the start of a line of a TOML table's text; group 1 is the number."""
    return re.search(rf"(?m)^{key}\s*=\s*{NUMBER}", table)


def scale_servos(text: str, factor: float, keep_damping: bool) -> tuple[str, int]:
    """robot.toml text with the servo speeds scaled; the number of servo tables changed."""
    parts = re.split(r"(?m)^(?=\[)", text)
    changed = 0
    for i, part in enumerate(parts):
        if not part.startswith("[servos."):
            continue
        name = part.split("]", 1)[0][1:]
        speed, stall = _field(part, "no_load_speed_rad_s"), _field(part, "stall_torque_nm")
        if speed is None or stall is None:
            raise ValueError(f"[{name}]: no no_load_speed_rad_s or stall_torque_nm")
        w0, torque = float(speed.group(1)), float(stall.group(1))
        part = part[:speed.start(1)] + f"{w0 * factor:.6g}" + part[speed.end(1):]
        if keep_damping:
            viscous = _field(part, "viscous_friction_nm_s_rad")
            if viscous is None:
                raise ValueError(f"[{name}]: --keep-damping needs viscous_friction_nm_s_rad")
            added = torque / w0 - torque / (w0 * factor)
            value = float(viscous.group(1)) + added
            if value < 0:
                raise ValueError(f"[{name}]: a slower copy cannot keep the damping "
                                 f"(viscous friction would be {value:.4g})")
            # 4 significant digits, like the friction figures it is added to.
            part = part[:viscous.start(1)] + f"{value:.4g}" + part[viscous.end(1):]
        parts[i] = part
        changed += 1
    return "".join(parts), changed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robot_dir", type=Path)
    ap.add_argument("factor", type=float)
    ap.add_argument("out_dir", type=Path)
    ap.add_argument("--keep-damping", action="store_true",
                    help="move the damping a faster copy loses to viscous friction")
    a = ap.parse_args()
    if not (a.factor > 0):
        print(f"factor must be positive, got {a.factor}", file=sys.stderr)
        return 2
    missing = [f for f in ("robot.urdf", "robot.toml", "motions.toml") if not (a.robot_dir / f).is_file()]
    if missing:
        print(f"{a.robot_dir}: not a robot directory (missing {', '.join(missing)})", file=sys.stderr)
        return 2
    try:
        text, changed = scale_servos((a.robot_dir / "robot.toml").read_text(), a.factor, a.keep_damping)
    except ValueError as e:
        print(f"{a.robot_dir / 'robot.toml'}: {e}", file=sys.stderr)
        return 2
    if changed == 0:
        print(f"{a.robot_dir / 'robot.toml'}: no [servos.*] tables", file=sys.stderr)
        return 2
    a.out_dir.mkdir(parents=True, exist_ok=True)
    for f in ("robot.urdf", "motions.toml"):
        shutil.copyfile(a.robot_dir / f, a.out_dir / f)
    (a.out_dir / "robot.toml").write_text(text)
    print(f"{a.out_dir}: {changed} servo types at {a.factor:g}x their no-load speed"
          + (" (damping kept)" if a.keep_damping else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
