"""A pool of `upright eval` worker processes (JSON lines on stdin/stdout).

Every slot of the pool is a thread that owns one worker process. A job that fails because its
worker died (or hung past the timeout) is retried on a restarted worker, `retries` times; after
that its result is an error, so the caller can mark the trial failed: a job always comes back.
"""

from __future__ import annotations

import json
import os
import queue
import select
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable


class WorkerDied(Exception):
    """The worker exited, hung, or answered something that is not the protocol."""


class WorkerBroken(Exception):
    """A (re)started worker does not speak the protocol at all: nothing to retry."""


class Worker:
    """One `upright eval` process."""

    def __init__(self, binary: Path, name: str = "worker"):
        self.binary = Path(binary)
        self.name = name
        self.proc: subprocess.Popen | None = None
        self._buf = bytearray()
        self._err = None
        self.starts = 0

    def start(self, handshake_timeout: float = 30.0) -> None:
        self.stop()
        self._buf = bytearray()
        self._err = tempfile.TemporaryFile()
        try:
            self.proc = subprocess.Popen(
                [str(self.binary), "eval"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                stderr=self._err, bufsize=0,
            )
        except OSError as e:
            raise WorkerBroken(f"{self.name}: cannot start `{self.binary} eval`: {e}") from e
        self.starts += 1
        # Handshake: a request without a robot must come back as a protocol error line.
        try:
            ans = self.request({"id": "handshake"}, handshake_timeout)
        except WorkerDied as e:
            raise WorkerBroken(f"{self.name}: `{self.binary} eval` is broken: {e}") from e
        if ans.get("id") != "handshake" or ans.get("ok") is not False:
            raise WorkerBroken(f"{self.name}: `{self.binary} eval` does not speak the protocol: {ans}")

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc else None

    def stderr_tail(self, n: int = 800) -> str:
        if self._err is None:
            return ""
        try:
            self._err.seek(0, os.SEEK_END)
            size = self._err.tell()
            self._err.seek(max(0, size - n))
            return self._err.read().decode(errors="replace").strip()
        except (OSError, ValueError):
            return ""

    def _died(self, what: str) -> WorkerDied:
        code = self.proc.poll() if self.proc else None
        tail = self.stderr_tail()
        msg = f"{self.name} (pid {self.pid}) {what}"
        if code is not None:
            msg += f", exit status {code}"
        if tail:
            msg += f"; its stderr ends with: {tail}"
        return WorkerDied(msg)

    def request(self, req: dict[str, Any], timeout: float) -> dict[str, Any]:
        """Sends one request and waits for its answer line."""
        if self.proc is None or self.proc.poll() is not None:
            raise self._died("is not running")
        line = (json.dumps(req) + "\n").encode()
        try:
            self.proc.stdin.write(line)
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            raise self._died("closed its input") from None
        deadline = time.monotonic() + timeout
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                self.kill()
                raise self._died(f"gave no answer within {timeout:.0f} s (killed)")
            r, _, _ = select.select([fd], [], [], min(left, 1.0))
            if not r:
                continue
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                try:
                    self.proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    pass
                raise self._died("exited before answering")
            self._buf.extend(chunk)
        raw, _, rest = bytes(self._buf).partition(b"\n")
        self._buf = bytearray(rest)
        try:
            ans = json.loads(raw)
        except ValueError:
            self.kill()
            raise self._died(f"answered a line that is not JSON: {raw[:200]!r}") from None
        if not isinstance(ans, dict):
            self.kill()
            raise self._died(f"answered a non-object: {raw[:200]!r}")
        return ans

    def kill(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass

    def stop(self) -> None:
        if self.proc is None:
            return
        try:
            if self.proc.poll() is None:
                self.proc.stdin.close()
                self.proc.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            pass
        self.kill()
        for f in (self.proc.stdout,):
            try:
                f.close()
            except OSError:
                pass
        self.proc = None


@dataclass
class Job:
    """One trial's evaluation. `prepare(job)` (optional) runs in the worker thread first (it
    may note things in `job.extra`) and may return a finished result (e.g. a guard rejected the
    trial) instead of simulating."""

    key: Any
    request: dict[str, Any]
    prepare: Callable[["Job"], dict[str, Any] | None] | None = None
    attempts: int = 0
    errors: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)


class Pool:
    """`n` workers; `submit` jobs, `results` yields (job, answer) in completion order."""

    def __init__(self, binary: Path, n: int, timeout_s: Callable[[dict], float] | float = 300.0,
                 retries: int = 1, log: Callable[[str], None] = print):
        self.binary = binary
        self.retries = retries
        self.timeout_s = timeout_s
        self.log = log
        self.jobs: queue.Queue = queue.Queue()
        self.results: queue.Queue = queue.Queue()
        self.workers = [Worker(binary, f"worker {i}") for i in range(n)]
        self.busy: dict[int, Job] = {}
        self.restarts = 0
        self.closing = False
        for w in self.workers:
            w.start()  # WorkerBroken goes to the caller: nothing has been asked yet
        self.threads = [threading.Thread(target=self._serve, args=(i,), daemon=True) for i in range(n)]
        for t in self.threads:
            t.start()

    def submit(self, job: Job) -> None:
        self.jobs.put(job)

    def _timeout(self, req: dict) -> float:
        return self.timeout_s(req) if callable(self.timeout_s) else float(self.timeout_s)

    def _serve(self, i: int) -> None:
        w = self.workers[i]
        while True:
            job = self.jobs.get()
            if job is None:
                return
            self.busy[i] = job
            try:
                ans = self._run(w, job)
            except Exception as e:  # noqa: BLE001 -- a job must always come back
                ans = {"ok": False, "error": f"internal error: {e!r}", "fatal": True}
            self.busy.pop(i, None)
            self.results.put((job, ans))

    def _run(self, w: Worker, job: Job) -> dict[str, Any]:
        if job.prepare is not None:
            early = job.prepare(job)
            if early is not None:
                return early
        while True:
            job.attempts += 1
            try:
                if w.proc is None or w.proc.poll() is not None:
                    self._restart(w)
                return w.request(job.request, self._timeout(job.request))
            except WorkerDied as e:
                job.errors.append(str(e))
                if self.closing:
                    return {"ok": False, "aborted": True, "error": f"stopped while running: {e}"}
                self.log(f"upright-optimize: {e}; restarting it")
                try:
                    self._restart(w)
                except WorkerBroken as b:
                    return {"ok": False, "fatal": True, "worker_died": True,
                            "error": f"{e}; restarting it failed: {b}"}
                if job.attempts > self.retries:
                    return {"ok": False, "worker_died": True,
                            "error": f"worker died on {job.attempts} attempts: " + " | ".join(job.errors)}
            except WorkerBroken as b:
                return {"ok": False, "fatal": True, "worker_died": True, "error": str(b)}

    def _restart(self, w: Worker) -> None:
        self.restarts += 1
        w.start()

    def close(self) -> None:
        """Stops the workers; jobs still running come back as aborted."""
        self.closing = True
        for _ in self.threads:
            self.jobs.put(None)
        for w in self.workers:
            if self.busy:
                w.kill()
        for t in self.threads:
            t.join(timeout=10)
        for w in self.workers:
            w.stop()

    def pids(self) -> list[int]:
        return [w.pid for w in self.workers if w.pid]
