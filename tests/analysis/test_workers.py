"""Worker processes end with their parent, however it ends (SIGKILL leaves it no say).

A sweep on the local process pool is started in a subprocess and killed with SIGKILL once its
workers run; they must be gone within a few seconds (:func:`analysis.sweep.end_with_parent`).
The same for the portable guard alone (no ``PR_SET_PDEATHSIG``) and for a local Dask cluster.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")  # installed with dask.distributed

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _env() -> dict[str, str]:
    return {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }


def _children(proc: subprocess.Popen, n: int, timeout: float = 60.0) -> list:
    """The first ``n`` descendants of ``proc`` once there are that many."""
    parent = psutil.Process(proc.pid)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        kids = parent.children(recursive=True)
        if len(kids) >= n:
            return kids
        assert proc.poll() is None, f"the parent ended early: {proc.returncode}"
        time.sleep(0.1)
    raise AssertionError(f"fewer than {n} child processes after {timeout} s")


def _kill_and_expect_gone(proc: subprocess.Popen, kids: list, within: float) -> None:
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    gone, alive = psutil.wait_procs(kids, timeout=within)
    alive = [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
    for p in alive:  # do not leave them behind when the test fails
        p.kill()
    assert not alive, f"orphans after {within} s: {[p.pid for p in alive]}"


def test_pool_workers_end_when_the_sweep_is_killed(tmp_path):
    """``zmpbench sweep`` on two pool workers, SIGKILLed while they run."""
    argv = [sys.executable, "-m", "analysis", "sweep", "-g", "linear_mpc", "--grid",
            "param.horizon=20,21,22,23,24,25,26,27", "--steps", "30", "--workers", "2",
            "--out", str(tmp_path / "sw"), "--quiet", "--no-plots"]  # fmt: skip
    proc = subprocess.Popen(argv, cwd=tmp_path, env=_env(), stderr=subprocess.DEVNULL)
    try:
        kids = _children(proc, 2)
        time.sleep(0.5)  # the workers run a walk now
        _kill_and_expect_gone(proc, kids, within=5.0)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_the_portable_guard_alone_ends_a_worker(tmp_path):
    """Without the kernel's guard (as on macOS), the watching thread ends the worker."""
    script = textwrap.dedent(
        """
        import multiprocessing as mp, os, sys, time
        from analysis.sweep import end_with_parent

        def work(parent):
            end_with_parent(parent, pdeathsig=False, poll=0.2)
            open("watching", "w").close()
            time.sleep(120)

        if __name__ == "__main__":
            p = mp.get_context("spawn").Process(target=work, args=(os.getpid(),))
            p.start()
            print(p.pid, flush=True)
            time.sleep(120)
        """
    )
    (tmp_path / "guard.py").write_text(script)
    proc = subprocess.Popen([sys.executable, "guard.py"], cwd=tmp_path, env=_env(),
                            stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        child = psutil.Process(int(proc.stdout.readline()))
        end = time.monotonic() + 60
        while not (tmp_path / "watching").exists() and time.monotonic() < end:
            time.sleep(0.1)
        assert (tmp_path / "watching").exists()
        _kill_and_expect_gone(proc, [child], within=3.0)
    finally:
        if proc.poll() is None:
            proc.kill()


def test_a_worker_whose_parent_is_already_gone_ends_at_once():
    code = "from analysis.sweep import end_with_parent; end_with_parent(2**22 + 12345); print('x')"
    res = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert res.returncode == 1 and "x" not in res.stdout


@pytest.mark.slow
def test_local_dask_workers_end_with_their_parent(tmp_path):
    """A LocalCluster's worker processes (dask.distributed watches its parent itself)."""
    script = textwrap.dedent(
        """
        import time
        from distributed import Client, LocalCluster

        if __name__ == "__main__":
            cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                   dashboard_address=None)
            client = Client(cluster)
            print("ready", flush=True)
            time.sleep(120)
        """
    )
    (tmp_path / "cluster.py").write_text(script)
    proc = subprocess.Popen([sys.executable, "cluster.py"], cwd=tmp_path, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)  # fmt: skip
    try:
        assert proc.stdout.readline().strip() == "ready"
        kids = _children(proc, 2)
        _kill_and_expect_gone(proc, kids, within=10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
