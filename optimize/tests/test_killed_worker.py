"""A worker that dies (here: is killed) mid-trial is restarted and its trial retried, not lost;
a run stopped by SIGTERM leaves no trial RUNNING."""

import os
import signal
import time
from pathlib import Path

import optuna

from conftest import journal, start_cli
from upright_optimize.workers import Job, Pool

# Ten full attempts: about 2 s of one core here, long enough to be killed in the middle.
SLOW = {"robot": "wolfgang", "fall": "front", "seeds": list(range(1, 11)), "terrain_cm": 0.0,
        "early_termination": False}


def cpu_ticks(pid: int) -> int:
    """User + system CPU time of process `pid`, in clock ticks (/proc/PID/stat fields 14, 15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


def wait_until_busy(pid: int, deadline: float) -> bool:
    """True once `pid` has used at least half a core over two 0.1 s windows in a row: the
    worker is simulating a request (an idle worker blocks on stdin and uses none)."""
    busy_windows = 0
    while time.monotonic() < deadline:
        before = cpu_ticks(pid)
        time.sleep(0.1)
        busy_windows = busy_windows + 1 if cpu_ticks(pid) - before >= os.sysconf("SC_CLK_TCK") // 20 else 0
        if busy_windows == 2:
            return True
    return False


def test_pool_retries_a_job_whose_worker_was_killed(binary):
    pool = Pool(binary, 1, timeout_s=120, retries=1, log=lambda s: None)
    try:
        first_pid = pool.workers[0].pid
        pool.submit(Job(key="k", request={"id": 1, **SLOW}))
        assert wait_until_busy(first_pid, time.monotonic() + 60), "the worker never started the job"
        os.kill(first_pid, signal.SIGKILL)
        job, ans = pool.results.get(timeout=120)
        assert ans["ok"] is True and len(ans["repetitions"]) == len(SLOW["seeds"])
        assert job.attempts == 2 and "pid" in job.errors[0]
        assert pool.workers[0].pid != first_pid and pool.restarts == 1
    finally:
        pool.close()


def children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def eval_workers(pid: int) -> list[int]:
    found = []
    for c in children(pid):
        try:
            if (Path(f"/proc/{c}/cmdline").read_bytes().split(b"\0")[1:2]) == [b"eval"]:
                found.append(c)
        except (OSError, IndexError):
            pass
    return found


def test_killed_worker_does_not_lose_its_trial(tmp_path):
    j = tmp_path / "j.log"
    p = start_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "random", "--trials", "3",
                   "--workers", "1", "--repetitions", "6", "--terrain-cm", "0", "--no-early-termination",
                   "--speed-guard", "off", "--storage", str(j), "--study", "k"], tmp_path)
    killed = None
    deadline = time.monotonic() + 60
    while killed is None and time.monotonic() < deadline:
        ws = eval_workers(p.pid)
        # Killed while it simulates a trial, not while it waits for one (an idle worker that
        # died is restarted before its next request, with nothing to retry).
        if ws and wait_until_busy(ws[0], deadline):
            os.kill(ws[0], signal.SIGKILL)
            killed = ws[0]
        time.sleep(0.1)
    out, err = p.communicate(timeout=300)
    assert killed, "no worker found"
    assert p.returncode == 0, err
    assert "restarting it" in err
    trials = optuna.load_study(study_name="k", storage=journal(j)).trials
    assert [t.number for t in trials] == [0, 1, 2]
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in trials), [t.state for t in trials]
    retried = [t for t in trials if t.user_attrs.get("attempts") == 2]
    assert len(retried) == 1 and str(killed) in retried[0].user_attrs["worker_errors"][0]


def test_sigterm_stops_a_run_with_no_trial_left_running(tmp_path):
    # A run a shell started in the background ignores SIGINT; SIGTERM is how it is stopped.
    j = tmp_path / "j.log"
    p = start_cli(["--robot", "wolfgang", "--fall", "front", "--sampler", "random", "--trials", "20",
                   "--workers", "1", "--repetitions", "6", "--terrain-cm", "0", "--no-early-termination",
                   "--speed-guard", "off", "--storage", str(j), "--study", "t"], tmp_path)
    deadline = time.monotonic() + 60
    busy = False
    while not busy and time.monotonic() < deadline:
        ws = eval_workers(p.pid)
        busy = bool(ws) and wait_until_busy(ws[0], deadline)
    assert busy, "no worker simulated a trial"
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "interrupted; running trials were marked failed" in err
    trials = optuna.load_study(study_name="t", storage=journal(j)).trials
    assert trials and len(trials) < 20, len(trials)
    assert not [t.number for t in trials if t.state == optuna.trial.TrialState.RUNNING]
    assert trials[-1].state == optuna.trial.TrialState.FAIL, trials[-1].state
