"""scripts/servo_speed_copy.py: the robot copy behind the README's slower- and faster-servo checks."""
import re
import subprocess
import sys
import tomllib

from upright_optimize.upright import REPO_ROOT

SCRIPT = REPO_ROOT / "scripts" / "servo_speed_copy.py"
WOLFGANG = REPO_ROOT / "robots" / "wolfgang"


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)


def servos(path):
    return tomllib.loads(path.read_text())["servos"]


def test_speeds_scaled_comments_kept_and_damping_moved(tmp_path):
    original = servos(WOLFGANG / "robot.toml")
    slow = run(WOLFGANG, 0.8, tmp_path / "slow")
    assert slow.returncode == 0, slow.stderr
    scaled = servos(tmp_path / "slow" / "robot.toml")
    for name, servo in original.items():
        assert abs(scaled[name]["no_load_speed_rad_s"] - 0.8 * servo["no_load_speed_rad_s"]) < 1e-9
        assert scaled[name]["viscous_friction_nm_s_rad"] == servo["viscous_friction_nm_s_rad"]
    text = (tmp_path / "slow" / "robot.toml").read_text()
    assert re.search(r"no_load_speed_rad_s = 6\.536 +# 78 rpm", text), "the comment is kept"
    assert (tmp_path / "slow" / "motions.toml").read_text() == (WOLFGANG / "motions.toml").read_text()

    fast = run(WOLFGANG, 2, tmp_path / "fast", "--keep-damping")
    assert fast.returncode == 0, fast.stderr
    for name, servo in servos(tmp_path / "fast" / "robot.toml").items():
        before = original[name]
        # Servo damping (stall torque / no-load speed) plus viscous friction stays the same.
        damping = lambda s: s["stall_torque_nm"] / s["no_load_speed_rad_s"] + s["viscous_friction_nm_s_rad"]
        assert abs(damping(servo) - damping(before)) < 1e-3 * damping(before), name


def test_bad_arguments_are_refused_by_name(tmp_path):
    assert "factor must be positive" in run(WOLFGANG, 0, tmp_path / "x").stderr
    assert "not a robot directory" in run(REPO_ROOT / "robots", 2, tmp_path / "x").stderr
    slower_kept = run(WOLFGANG, 0.8, tmp_path / "x", "--keep-damping")
    assert slower_kept.returncode == 2 and "cannot keep the damping" in slower_kept.stderr
    assert not (tmp_path / "x").exists()
