"""What the scripts here share: the `--bin` option and running requests through `upright eval`.

Needs only the Python standard library.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def add_bin_argument(ap: argparse.ArgumentParser) -> None:
    """The `--bin` option: the `upright` binary (default: this checkout's release build)."""
    ap.add_argument("--bin", default=str(ROOT / "target/release/upright"))


def binary_missing(path: str) -> bool:
    """True (after saying how to build it) if there is no binary at `path`."""
    if Path(path).exists():
        return False
    print(f"no upright binary at {path}: run `cargo build --release --bin upright`", file=sys.stderr)
    return True


def evaluate(binary: str, requests: list[dict]) -> list[dict] | None:
    """One `upright eval` process for `requests`: its answers in order, or None (after printing
    its stderr) if it failed."""
    text = "".join(json.dumps(r) + "\n" for r in requests)
    out = subprocess.run([binary, "eval"], input=text, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        print(out.stderr, file=sys.stderr)
        return None
    return [json.loads(line) for line in out.stdout.splitlines()]
