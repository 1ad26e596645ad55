"""Shared helpers. The binary: $UPRIGHT_BIN, default target/release/upright in the repository
(`cargo build --release --bin upright`; .ci/run builds it)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import optuna
import pytest

from upright_optimize.upright import REPO_ROOT, UsageError, upright_bin

# A fast trial: one attempt on flat ground, hopeless attempts cut short.
FAST = ["--repetitions", "1", "--terrain-cm", "0", "--quiet"]


@pytest.fixture(scope="session")
def binary() -> Path:
    try:
        return upright_bin()
    except UsageError as e:
        pytest.fail(str(e))


def run_cli(args: list[str], cwd: Path, env: dict | None = None, timeout: float = 300, check: bool = True):
    """Runs upright-optimize (as `python -m`, the same entry point as the console script)."""
    e = {**os.environ, **(env or {})}
    p = subprocess.run([sys.executable, "-m", "upright_optimize.cli", *args], cwd=cwd, env=e,
                       capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def start_cli(args: list[str], cwd: Path, env: dict | None = None) -> subprocess.Popen:
    e = {**os.environ, **(env or {})}
    return subprocess.Popen([sys.executable, "-m", "upright_optimize.cli", *args], cwd=cwd, env=e,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def journal(path: Path):
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


@pytest.fixture
def robot_copy(tmp_path: Path) -> Path:
    """A copy of robots/wolfgang, so that --write never touches the real motions.toml."""
    dst = tmp_path / "wolfgang"
    shutil.copytree(REPO_ROOT / "robots" / "wolfgang", dst)
    return dst
