#!/usr/bin/env python3
"""A buffeting design campaign on Dask distributed: speeds x turbulence seeds x mean angles x
configurations, each task one `aerodeck simulate` run of the deck section in von Karman
turbulence, the results one tidy Parquet table and a summary plot.

    cargo build --release                                  # target/release/aerodeck
    .venv/bin/python examples/python/campaign.py           # 4 speeds x 4 seeds, LocalCluster
    .venv/bin/python examples/python/campaign.py --workers 1
    .venv/bin/python examples/python/campaign.py --scheduler tcp://10.0.0.5:8786   # a cluster
    .venv/bin/python examples/python/campaign.py --speeds 2,4,6,8,10,12,14 --seeds 1-10 \\
        --angles 0,3,6 --configurations full,qstc --duration 300

Outputs in --out (default out/campaign):
  tasks/<task>.parquet  one file per finished task, written atomically (temporary file and
                        rename), so a task killed half-way leaves nothing behind
  campaign.parquet      every requested task's rows, one per (task, channel)
  campaign.png          sigma and Davenport expected extreme of each channel vs V: the median
                        across seeds and the band from the lowest to the highest seed

Resumable: a rerun submits only the tasks without a result file. Fault tolerant: a task
lost with a killed worker is run again by Dask on another worker; its result file is named
by the task, so it exists once whatever ran twice.

Statistics of each channel x(t) over the record after the spin-up (duration T [s]):
  mean, sigma (standard deviation), observed peak factor max|x - mean| / sigma, minimum and
  maximum, and Davenport's expected extremes mean +- g sigma with the peak factor
      g = sqrt(2 ln(nu T)) + 0.5772 / sqrt(2 ln(nu T))
  (Davenport 1964; 0.5772 is Euler's constant), where nu [Hz] is the mean zero-upcrossing
  rate of x - mean from the spectral moments of its one-sided periodogram S(f):
      nu = sqrt(m2 / m0) / (2 pi),  m_k = sum (2 pi f)^k S(f) df   (Rice).
  g needs nu T > 1 (the formula is asymptotic in nu T); otherwise it is left empty (null).
"""

import argparse
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[2]
EULER_GAMMA = 0.5772156649

# channel of timeseries.csv -> unit
CHANNELS = {"z": "m", "theta": "rad", "Fz": "N", "Ftheta": "N m"}

# configuration name -> `aerodeck simulate --set` overrides on top of the case
CONFIGURATIONS = {
    "full": [],  # QSTC + rheological-model states, as the case
    "qstc": ["aero.rm.self_excited=false", "aero.rm.buffeting=false"],  # quasi-steady only
}

SCHEMA = pa.schema([
    ("task", pa.string()),
    ("configuration", pa.string()),
    ("mean_angle_deg", pa.float64()),
    ("speed", pa.float64()),
    ("seed", pa.int64()),
    ("status", pa.string()),
    ("channel", pa.string()),
    ("unit", pa.string()),
    ("duration", pa.float64()),
    ("mean", pa.float64()),
    ("sigma", pa.float64()),
    ("minimum", pa.float64()),
    ("maximum", pa.float64()),
    ("peak_factor", pa.float64()),
    ("upcrossing_rate", pa.float64()),
    ("davenport_g", pa.float64()),
    ("expected_max", pa.float64()),
    ("expected_min", pa.float64()),
    ("wall", pa.float64()),
])
UNITS = ("speed [m/s], mean_angle_deg [deg], duration and wall [s], upcrossing_rate [Hz], "
         "mean/sigma/minimum/maximum/expected_* in the channel's unit, peak_factor and "
         "davenport_g [-]")


# ---------------------------------------------------------------------------------------
# Statistics


def upcrossing_rate(x, dt):
    """Mean zero-upcrossing rate [Hz] of the zero-mean record `x` sampled every `dt` [s],
    sqrt(m2/m0)/(2 pi) from the moments of its one-sided periodogram."""
    n = len(x)
    spectrum = np.abs(np.fft.rfft(x)) ** 2
    omega = 2 * np.pi * np.fft.rfftfreq(n, dt)
    m0 = spectrum.sum()  # the common factors of S(f) df cancel in the ratio
    m2 = (omega**2 * spectrum).sum()
    return math.sqrt(m2 / m0) / (2 * np.pi) if m0 > 0 else float("nan")


def davenport_g(nu, duration):
    """Davenport's expected peak factor for `nu` upcrossings per second over `duration` [s];
    None when nu T <= 1, where the asymptotic formula does not hold."""
    if not (nu > 0 and nu * duration > 1):
        return None
    a = math.sqrt(2 * math.log(nu * duration))
    return a + EULER_GAMMA / a


def channel_stats(x, dt):
    """The statistics of one channel (see the module doc); None for what is undefined."""
    duration = len(x) * dt
    mean = float(np.mean(x))
    sigma = float(np.std(x))
    stats = {"duration": duration, "mean": mean, "sigma": sigma,
             "minimum": float(np.min(x)), "maximum": float(np.max(x)),
             "peak_factor": None, "upcrossing_rate": None, "davenport_g": None,
             "expected_max": None, "expected_min": None}
    if sigma > 0:
        nu = upcrossing_rate(x - mean, dt)
        g = davenport_g(nu, duration)
        stats.update(peak_factor=float(np.max(np.abs(x - mean)) / sigma), upcrossing_rate=nu)
        if g is not None:
            stats.update(davenport_g=g, expected_max=mean + g * sigma, expected_min=mean - g * sigma)
    return stats


# ---------------------------------------------------------------------------------------
# Tasks


def task_id(t):
    """A file-name-safe name that says what the task is, and a hash of everything it runs."""
    digest = hashlib.sha1(json.dumps(t, sort_keys=True).encode()).hexdigest()[:8]
    return f"{t['configuration']}_a{t['mean_angle_deg']:g}_V{t['speed']:g}_s{t['seed']}_{digest}"


def simulate_args(t):
    """`aerodeck simulate` arguments of task `t`."""
    turb = t["turbulence"]
    sets = ["wind.harmonics=[]", f"wind.mean_speed={t['speed']!r}",
            f"structure.mounting_angle_deg={t['mean_angle_deg']!r}",
            f"wind.turbulence.intensity_u={turb['intensity']!r}",
            f"wind.turbulence.intensity_w={turb['intensity']!r}",
            f"wind.turbulence.length_scale_u={turb['length_scale']!r}",
            f"wind.turbulence.length_scale_w={turb['length_scale']!r}",
            f"wind.turbulence.seed={t['seed']}"]
    sets += CONFIGURATIONS[t["configuration"]] + t["sets"]
    args = ["--quiet", "simulate", "--case", t["case"], "--duration", repr(t["duration"])]
    for s in sets:
        args += ["--set", s]
    return args


def read_record(path):
    """timeseries.csv (first line: units comment) as {column: numpy array}."""
    table = pacsv.read_csv(path, read_options=pacsv.ReadOptions(skip_rows=1))
    return {name: table[name].to_numpy() for name in table.column_names}


def write_atomically(table, path):
    """Write `table` to `path` so that `path` is either absent or complete."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def run_task(t, cli, out):
    """Run task `t` (skipped when its result exists) and return its id. Raises with the
    task and the CLI's message when the simulation fails for a reason other than divergence."""
    out = Path(out)
    tid = task_id(t)
    result = out / "tasks" / f"{tid}.parquet"
    if result.exists():
        return tid
    scratch = out / "scratch" / f"{tid}-{uuid.uuid4().hex[:8]}"
    started = time.perf_counter()
    try:
        proc = subprocess.run([cli] + simulate_args(t) + ["--out", str(scratch)],
                              capture_output=True, text=True)
        wall = time.perf_counter() - started
        if proc.returncode not in (0, 3):
            raise RuntimeError(f"task {tid}: aerodeck simulate exited {proc.returncode}: "
                               f"{proc.stderr.strip()}")
        status = "ok" if proc.returncode == 0 else "diverged"
        record = read_record(scratch / "timeseries.csv")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    time_s = record["time"]
    dt = float(time_s[1] - time_s[0])
    keep = time_s >= t["spinup"]
    rows = []
    for channel, unit in CHANNELS.items():
        if status == "ok":
            stats = channel_stats(record[channel][keep], dt)
        else:  # a diverging record has no stationary statistics
            stats = {name: None for name in SCHEMA.names if name in (
                "duration", "mean", "sigma", "minimum", "maximum", "peak_factor",
                "upcrossing_rate", "davenport_g", "expected_max", "expected_min")}
        rows.append({"task": tid, "configuration": t["configuration"],
                     "mean_angle_deg": t["mean_angle_deg"], "speed": t["speed"],
                     "seed": t["seed"], "status": status, "channel": channel, "unit": unit,
                     "wall": wall, **stats})
    result.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(pa.Table.from_pylist(rows, schema=SCHEMA), result)
    return tid


def tasks_of(args):
    """Every task of the campaign, in a stable order."""
    turbulence = {"intensity": args.turbulence_intensity, "length_scale": args.length_scale}
    return [{"case": args.case, "configuration": c, "mean_angle_deg": a, "speed": v, "seed": s,
             "duration": args.duration, "spinup": args.spinup, "turbulence": turbulence,
             "sets": args.sets}
            for c in args.configurations for a in args.angles for v in args.speeds for s in args.seeds]


# ---------------------------------------------------------------------------------------
# The campaign


class ProgressLine:
    """Tasks done on stderr: one redrawn line on a terminal, every tenth otherwise."""

    def __init__(self, total, skipped, quiet):
        self.total, self.skipped, self.done = total, skipped, 0
        self.started = time.perf_counter()
        self.tty = sys.stderr.isatty() and not quiet
        self.quiet = quiet

    def step(self):
        self.done += 1
        if self.quiet or not self.total:
            return
        elapsed = time.perf_counter() - self.started
        eta = elapsed / self.done * (self.total - self.done)
        line = (f"campaign: {self.done}/{self.total} tasks run ({self.skipped} already done), "
                f"{elapsed:.0f} s, eta {eta:.0f} s")
        if self.tty:
            print("\r" + line, end="\n" if self.done == self.total else "", file=sys.stderr, flush=True)
        elif self.done == self.total or self.done % max(1, self.total // 10) == 0:
            print(line, file=sys.stderr, flush=True)


def client_for(args):
    """A Dask client of the scheduler at --scheduler, or of a new LocalCluster."""
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def run_campaign(args):
    """Run every unfinished task; returns (tasks, ran, wall [s])."""
    from dask.distributed import as_completed
    out = Path(args.out)
    (out / "tasks").mkdir(parents=True, exist_ok=True)
    tasks = tasks_of(args)
    pending = [t for t in tasks if not (out / "tasks" / f"{task_id(t)}.parquet").exists()]
    print(f"campaign: {len(tasks)} tasks, {len(tasks) - len(pending)} already done, "
          f"{len(pending)} to run", file=sys.stderr)
    started = time.perf_counter()
    if pending:
        client, cluster = client_for(args)
        try:
            futures = [client.submit(run_task, t, args.cli, str(out.resolve()), key=f"aerodeck-{task_id(t)}",
                                     retries=args.retries, pure=False) for t in pending]
            progress = ProgressLine(len(pending), len(tasks) - len(pending), args.quiet)
            for future in as_completed(futures):
                future.result()  # a failed task raises here, naming itself
                progress.step()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    shutil.rmtree(out / "scratch", ignore_errors=True)
    return tasks, len(pending), time.perf_counter() - started


def collect(tasks, out):
    """The rows of `tasks` from their result files, as one table written atomically."""
    out = Path(out)
    tables = [pq.read_table(out / "tasks" / f"{task_id(t)}.parquet") for t in tasks]
    table = pa.concat_tables(tables).replace_schema_metadata({"units": UNITS})
    write_atomically(table, out / "campaign.parquet")
    return table


def plot(table, path):
    """sigma and Davenport expected extreme vs V per channel: median across seeds, band
    from the lowest to the highest seed, one colour per configuration and mean angle."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = table.to_pylist()
    scale = {"z": (1e3, "z [mm]"), "theta": (180 / math.pi, "theta [deg]"),
             "Fz": (1.0, "Fz [N]"), "Ftheta": (1.0, "Ftheta [N m]")}
    groups = sorted({(r["configuration"], r["mean_angle_deg"]) for r in rows})
    fig, axes = plt.subplots(len(CHANNELS), 2, figsize=(10, 2.6 * len(CHANNELS)), sharex=True)
    for i, channel in enumerate(CHANNELS):
        factor, label = scale[channel]
        for g, (config, angle) in enumerate(groups):
            mine = [r for r in rows if r["channel"] == channel and r["status"] == "ok"
                    and (r["configuration"], r["mean_angle_deg"]) == (config, angle)]
            speeds = sorted({r["speed"] for r in mine})
            for j, (key, what) in enumerate((("sigma", "sigma"), ("extreme", "expected extreme"))):
                per_speed = []
                for v in speeds:
                    at = [r for r in mine if r["speed"] == v]
                    if key == "sigma":
                        values = [r["sigma"] for r in at]
                    else:  # the larger excursion from zero of the two Davenport extremes
                        values = [max(abs(r["expected_max"]), abs(r["expected_min"]))
                                  for r in at if r["expected_max"] is not None]
                    per_speed.append(np.array(values) * factor)
                have = [k for k, vals in enumerate(per_speed) if len(vals)]
                x = [speeds[k] for k in have]
                ax = axes[i, j]
                colour = f"C{g}"
                ax.plot(x, [np.median(per_speed[k]) for k in have], "o-", color=colour,
                        label=f"{config}, {angle:g} deg")
                ax.fill_between(x, [per_speed[k].min() for k in have],
                                [per_speed[k].max() for k in have], color=colour, alpha=0.25)
                ax.set_ylabel(f"{what} {label}")
                ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("mean wind speed V [m/s]")
    axes[0, 0].legend(fontsize=8)
    seeds = len({r["seed"] for r in rows})
    fig.suptitle(f"buffeting campaign: median and band across {seeds} seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------
# Command line


def number_list(kind):
    """A comma-separated list; `a-b` is the integers a..b (seeds)."""
    def parse(text):
        values = []
        for part in text.split(","):
            part = part.strip()
            try:
                if kind is int and "-" in part[1:]:
                    a, b = part.split("-", 1)
                    values += list(range(int(a), int(b) + 1))
                else:
                    values.append(kind(part))
            except ValueError:
                raise argparse.ArgumentTypeError(f"`{part}` in `{text}` is not a {kind.__name__}")
        if not values:
            raise argparse.ArgumentTypeError("empty list")
        return values
    return parse


def configuration_list(text):
    names = [c.strip() for c in text.split(",") if c.strip()]
    unknown = [c for c in names if c not in CONFIGURATIONS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown configuration {', '.join(unknown) or '(none)'}; known: {', '.join(CONFIGURATIONS)}")
    return names


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="bb3t-c1-test1-3", help="built-in case (aerodeck cases); its harmonics are replaced by turbulence")
    ap.add_argument("--speeds", type=number_list(float), default=[4.0, 7.0, 10.0, 13.0],
                    help="mean wind speeds [m/s] (default 4,7,10,13: below the case's flutter speed, 15.7 m/s)")
    ap.add_argument("--seeds", type=number_list(int), default=[1, 2, 3, 4], help="turbulence seeds, e.g. 1,2 or 1-10")
    ap.add_argument("--angles", type=number_list(float), default=[3.0],
                    help="mean angles of attack [deg] (structure.mounting_angle_deg; default the case's 3)")
    ap.add_argument("--configurations", type=configuration_list, default=["full"],
                    help=f"model configurations: {', '.join(CONFIGURATIONS)} (default full)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="another aerodeck config override for every task (repeatable)")
    ap.add_argument("--duration", type=float, default=120.0, help="simulated record per task [s] (default 120)")
    ap.add_argument("--spinup", type=float, default=10.0, help="start of each record left out of the statistics [s] (default 10)")
    ap.add_argument("--turbulence-intensity", type=float, default=0.03,
                    help="I_u = I_w [-] of the von Karman turbulence (default 0.03, a campaign choice)")
    ap.add_argument("--length-scale", type=float, default=1.0,
                    help="von Karman integral length scale of u and w [m] (default 1.0, about the chord of bb3t, a campaign choice)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler instead of a LocalCluster")
    ap.add_argument("--retries", type=int, default=1, help="Dask retries of a task that raised (default 1)")
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "aerodeck"), help="the aerodeck binary")
    ap.add_argument("--out", default=str(ROOT / "out" / "campaign"), help="output folder (default out/campaign)")
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    ap.add_argument("--no-plot", action="store_true", help="write the table only")
    args = ap.parse_args(argv)
    if not (args.duration > args.spinup >= 0):
        ap.error(f"--duration {args.duration} s must exceed --spinup {args.spinup} s >= 0")
    if any(not (v >= 0 and math.isfinite(v)) for v in args.speeds):
        ap.error(f"--speeds {args.speeds}: mean wind speeds must be finite and >= 0 m/s")
    if args.workers < 1:
        ap.error(f"--workers {args.workers} must be >= 1")
    if not (args.turbulence_intensity >= 0 and args.length_scale > 0):
        ap.error("--turbulence-intensity must be >= 0 and --length-scale > 0 m")
    if not Path(args.cli).exists():
        ap.error(f"--cli {args.cli}: no such binary (cargo build --release)")
    return args


def main(argv=None):
    args = parse_args(argv)
    tasks, ran, wall = run_campaign(args)
    table = collect(tasks, args.out)
    png = Path(args.out) / "campaign.png"
    if not args.no_plot:
        plot(table, png)
    diverged = len({r["task"] for r in table.to_pylist() if r["status"] != "ok"})
    where = args.scheduler or f"LocalCluster of {args.workers} worker(s)"
    print(f"{len(tasks)} tasks ({ran} run in {wall:.1f} s wall on {where}, {diverged} diverged); "
          f"wrote {Path(args.out) / 'campaign.parquet'} ({table.num_rows} rows)"
          + ("" if args.no_plot else f", {png}"))


if __name__ == "__main__":
    main()
