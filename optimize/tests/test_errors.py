"""Bad arguments, a missing binary, a broken worker and a study scored with the earlier time to
stand give one clear line and exit 2."""

import shutil
import stat

import optuna
import pytest

from conftest import FAST, journal, run_cli


def err(p) -> str:
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    return p.stderr


@pytest.mark.parametrize("args,expect", [
    (["--robot", "nope", "--fall", "front"], "unknown robot 'nope'"),
    (["--robot", "wolfgang", "--fall", "sideways"], "invalid choice: 'sideways'"),
    (["--robot", "wolfgang", "--fall", "front", "--objectives", "SX"], "objectives 'SX'"),
    (["--robot", "wolfgang", "--fall", "front", "--sampler", "gp"], "invalid choice: 'gp'"),
    (["--robot", "wolfgang", "--fall", "front", "--workers", "0"], "--workers must be >= 1"),
    (["--robot", "wolfgang", "--fall", "front", "--terrain-cm", "9"], "--terrain-cm must be 0 to 5"),
    (["--robot", "wolfgang", "--fall", "front", "--validate", "-1"], "--validate must be 0 to 10000"),
])
def test_bad_arguments(tmp_path, args, expect):
    p = run_cli([*args, "--storage", str(tmp_path / "j.log")], tmp_path, check=False)
    assert expect in err(p)


def test_missing_binary(tmp_path):
    p = run_cli(["--robot", "wolfgang", "--fall", "front"], tmp_path,
                env={"UPRIGHT_BIN": str(tmp_path / "no-such-upright")}, check=False)
    e = err(p)
    assert "upright binary was not found" in e and "cargo build --release" in e


def test_a_study_scored_with_the_earlier_time_to_stand_is_not_resumed(tmp_path, binary):
    # A study as versions before the time rule wrote it: every attribute but "time_to_stand".
    j = tmp_path / "j.log"
    first = run_cli(["--robot", "wolfgang", "--fall", "front", "--trials", "1", "--workers", "1",
                     *FAST, "--storage", str(j), "--study", "s"], tmp_path)
    assert first.returncode == 0
    study = optuna.load_study(study_name="s", storage=journal(j))
    study.set_user_attr("time_to_stand", None)
    p = run_cli(["--robot", "wolfgang", "--fall", "front", "--trials", "1", "--workers", "1",
                 *FAST, "--storage", str(j), "--study", "s"], tmp_path, check=False)
    e = err(p)
    assert "study 's' was scored with an earlier time to stand" in e and "another --study name" in e
    assert len(optuna.load_study(study_name="s", storage=journal(j)).trials) == 1


def fake_upright(tmp_path, binary, eval_body: str):
    """A wrapper: `params` and `trajectory` go to the real binary, `eval` runs `eval_body`."""
    f = tmp_path / "fake-upright"
    f.write_text(f"""#!/usr/bin/env bash
if [ "$1" != eval ]; then exec {binary} "$@"; fi
{eval_body}
""")
    f.chmod(f.stat().st_mode | stat.S_IEXEC)
    return f


def test_broken_worker_is_reported(tmp_path, binary):
    fake = fake_upright(tmp_path, binary, 'echo "segfault, just pretending" >&2; exit 3')
    p = run_cli(["--robot", "wolfgang", "--fall", "front", "--trials", "2", "--storage",
                 str(tmp_path / "j.log"), *FAST], tmp_path, env={"UPRIGHT_BIN": str(fake)}, check=False)
    e = err(p)
    assert "eval` is broken" in e and "exit status 3" in e and "just pretending" in e, e


def test_worker_that_always_dies_fails_its_trials_without_losing_them(tmp_path, binary):
    from conftest import journal

    # Answers the handshake, then dies on the first real request (every time it is restarted).
    body = 'read -r line; echo \'{"id":"handshake","ok":false,"error":"missing robot"}\'; read -r line; exit 9'
    fake = fake_upright(tmp_path, binary, body)
    j = tmp_path / "j.log"
    p = run_cli(["--robot", "wolfgang", "--fall", "front", "--trials", "2", "--workers", "1",
                 "--storage", str(j), "--study", "s", *FAST], tmp_path, env={"UPRIGHT_BIN": str(fake)},
                check=False)
    assert p.returncode == 0, p.stderr
    import optuna

    trials = optuna.load_study(study_name="s", storage=journal(j)).trials
    assert [t.state.name for t in trials] == ["FAIL", "FAIL"]
    assert all("died on 2 attempts" in t.user_attrs["error"] for t in trials)


def test_console_script_is_installed():
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).parent / "upright-optimize"
    script = str(exe) if exe.exists() else shutil.which("upright-optimize")
    assert script, "pip install -e optimize[test] installs the upright-optimize console script"
    out = subprocess.run([script, "--help"], capture_output=True, text=True, check=True).stdout
    assert "--sampler" in out and "motpe" in out
