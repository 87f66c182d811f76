"""The Dask campaign (examples/python/campaign.py): a worker killed mid-campaign loses no task
and doubles none; a rerun skips finished tasks; the statistics are Davenport's and Rice's."""

import importlib.util
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "examples" / "python" / "campaign.py"

spec = importlib.util.spec_from_file_location("campaign", SCRIPT)
campaign = importlib.util.module_from_spec(spec)
spec.loader.exec_module(campaign)

# 2 speeds x 2 seeds of 30 s records (25 s after the spin-up): a task runs long enough to be
# in flight when the worker dies, and the test takes ~20 s on 2 free cores
SMALL = ["--speeds", "5,11", "--seeds", "1-2", "--duration", "30", "--spinup", "5"]


def run(cli, out, *extra, timeout=180):
    cmd = [sys.executable, str(SCRIPT), "--cli", cli, "--out", str(out), "--quiet", *SMALL, *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), timeout


def finish(proc, timeout):
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, f"campaign exited {proc.returncode}: {err}"
    return out, err


def test_statistics_are_rice_and_davenport():
    # a sine of frequency f crosses zero upwards f times a second; sigma = amplitude/sqrt(2)
    dt, f = 0.005, 1.7
    t = np.arange(0, 200.0, dt)
    x = 0.3 + 2.0 * np.sin(2 * np.pi * f * t)
    s = campaign.channel_stats(x, dt)
    # the periodogram of a whole number of periods is one line: exact to rounding
    assert s["upcrossing_rate"] == pytest.approx(f, rel=1e-9)
    assert s["sigma"] == pytest.approx(2.0 / math.sqrt(2), rel=1e-9)
    a = math.sqrt(2 * math.log(f * 200.0))
    assert s["davenport_g"] == pytest.approx(a + 0.5772156649 / a, rel=1e-12)
    assert s["expected_max"] == pytest.approx(0.3 + s["davenport_g"] * s["sigma"], rel=1e-12)
    # white Gaussian noise: nu = f_Nyquist/sqrt(3) (flat spectrum to f_N); each moment sums
    # N/2 exponentially distributed periodogram ordinates, so nu scatters by ~1/sqrt(N/2)
    # = 0.7 %: 2.5 % is over 3 sigma
    rng = np.random.default_rng(7)
    noise = rng.standard_normal(40000)
    nu = campaign.upcrossing_rate(noise - noise.mean(), dt)
    assert nu == pytest.approx((0.5 / dt) / math.sqrt(3), rel=0.025)
    # the asymptotic formula is refused where nu T <= 1, and a constant has no peak factor
    assert campaign.davenport_g(0.5, 1.0) is None
    flat = campaign.channel_stats(np.full(100, 2.0), dt)
    assert flat["peak_factor"] is None and flat["davenport_g"] is None


def test_a_killed_worker_loses_and_doubles_nothing_and_a_rerun_skips_finished_tasks(cli, tmp_path):
    from dask.distributed import Client, LocalCluster

    out = tmp_path / "campaign"
    tasks = campaign.tasks_of(campaign.parse_args(["--cli", cli, "--out", str(out), *SMALL]))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        proc, timeout = run(cli, out, "--scheduler", cluster.scheduler_address)
        # kill a worker process while it runs a task
        deadline, killed = time.monotonic() + 120, None
        while killed is None and time.monotonic() < deadline and proc.poll() is None:
            busy = [w for w, keys in client.processing().items()
                    if any(str(k).startswith("aerodeck-") for k in keys)]
            if busy:
                pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed = pid
            time.sleep(0.05)
        assert killed is not None, "no worker was ever running a campaign task"
        finish(proc, timeout)

    files = sorted((out / "tasks").glob("*.parquet"))
    assert [f.stem for f in files] == sorted(campaign.task_id(t) for t in tasks)
    assert not list((out / "tasks").glob(".*.tmp")), "a temporary result was left behind"
    table = pq.read_table(out / "campaign.parquet").to_pylist()
    per_task = {}
    for r in table:
        per_task.setdefault(r["task"], []).append(r["channel"])
    assert sorted(per_task) == sorted(campaign.task_id(t) for t in tasks)
    assert all(sorted(c) == sorted(campaign.CHANNELS) for c in per_task.values()), per_task
    for r in table:
        assert r["status"] == "ok", r
        # g = 2.5 .. 4.5 is nu T = 13 .. 14 000: over 25 s an upcrossing rate from 0.5 Hz
        # (below the 1.92 Hz heave mode) to 560 Hz (above the 100 Hz Nyquist frequency)
        assert r["sigma"] > 0 and 2.5 < r["davenport_g"] < 4.5, r
        assert r["expected_min"] < r["mean"] < r["expected_max"]
        # the record after the spin-up, sample spacing dt = 5 ms included
        assert r["duration"] == pytest.approx(25.0, abs=0.01)
    assert (out / "campaign.png").stat().st_size > 0

    # a rerun runs nothing (no scheduler needed) and leaves every result file as it was
    before = {f: f.stat().st_mtime_ns for f in files}
    proc, timeout = run(cli, out, "--workers", "1", "--no-plot")
    stdout, stderr = finish(proc, timeout)
    assert f"{len(tasks)} already done, 0 to run" in stderr
    assert {f: f.stat().st_mtime_ns for f in files} == before
    assert pq.read_table(out / "campaign.parquet").num_rows == len(tasks) * len(campaign.CHANNELS)
