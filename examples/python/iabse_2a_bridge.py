"""IABSE TG3.1 step 2a suspension bridge by co-simulation: an fmpy master integrates the 12
still-air modes of the 2696 m deck (data/iabse-2a/) and couples one ``AeroDeckForces`` FMU per
deck node (71 instances), each with its strip length and its own wind from the coherent field
along the span. The frequency-domain results of the library (``aerodeck bridge flutter`` and
``aerodeck bridge buffeting``) are the check.

    cargo run --release -p fmu-build          # target/fmu/AeroDeckForces.fmu and target/release/aerodeck
    .venv/bin/python examples/python/iabse_2a_bridge.py [--json out/iabse_2a/results.json]

Structure: modal, q̈_n + 2ξω_n q̇_n + ω_n² q_n = Q_n/m_n (modal.csv), generalised forces
Q_n = Σ_j φ_n(j)·F_j with F_j the FMU forces on the strip L_j (half of each adjoining element,
elements.csv). Node motion (y, z, θ)_j = Σ_n φ_n(j) q_n.

Sections: the FMU with the built-in ``bb3nt`` dataset (the BB3 flutter derivatives of the
data, realised by its identified RMs) at B = 31 m, ρ = 1.22 kg/m³, mean angle 0.

Wind: ``aerodeck bridge wind --admittance`` writes u, w at every node: von Kármán spectra,
Davenport's spanwise coherence (wind.toml), each Fourier line multiplied by Davenport's
amplitude admittance χ(fB/V) (model-spec §7: the buffeting force amplitude is filtered, so
the FMU's quasi-steady forces of this "effective" wind are the admittance-filtered forces).

Coupling: the explicit predictor–corrector of ``full_bridge_coupling.py`` (exact modal
discretisation with forces linear over the step), communication step H (default 0.0125 s; the growth rate at 65.5 m/s is +0.00005, −0.01177,
−0.01312 1/s at H = 0.05, 0.025, 0.0125 s, third-order convergence to ≈ −0.0133 1/s, against
−0.0140 1/s of the frequency domain). One ``AeroDeckForcesStrip71`` instance carries the 71
sections (``cargo run --release -p fmu-build -- --strips 71``); ``--single-fmus`` uses 71
``AeroDeckForces`` instances instead (same results, 3.4× slower).

Torsional mode with wind (``torsion_mode`` rows): free decay of the flutter mode (mode 9)
from a small displacement in smooth wind, growth rate σ and frequency of its modal
coordinate by an envelope fit, ζ = −σ/|p|. Flutter by co-simulation: the zero of σ(V) by
regula falsi from the 68 m/s decay and one above the p-k flutter speed.

Default run: buffeting records sized to a 30 % standard error of σ_z and σ_θ·B/2 at
midspan (``--se``), 9–15 min on this 2-core VM when loaded, ≈ 4–9 min estimated when not (README).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from full_bridge_coupling import growth_rate, oscillator_discretisation  # noqa: E402

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
import ctypes  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
FORCES_FMU = TARGET / "fmu" / "AeroDeckForces.fmu"
FORCES_STRIP = TARGET / "fmu" / "AeroDeckForcesStrip71.fmu"   # fmu-build --strips 71
CLI = TARGET / "release" / "aerodeck"
DATA = ROOT / "data" / "iabse-2a"
MID, QUARTER = 36, 26

SECTION_CONFIG = (Path(__file__).resolve().parent / "iabse_2a_section.toml").read_text()


class Bridge:
    """Nodes, strip lengths and modes of data/iabse-2a/ (README there: y downwind, z up, θ nose-up)."""

    def __init__(self, modes=None):
        nodes = np.genfromtxt(DATA / "nodes.csv", delimiter=",", names=True)
        el = np.genfromtxt(DATA / "elements.csv", delimiter=",", names=True)
        md = np.genfromtxt(DATA / "modes.csv", delimiter=",", names=True)
        modal = np.genfromtxt(DATA / "modal.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
        self.x, self.z = nodes["x_m"], nodes["z_m"]
        n = len(self.x)
        self.strip = np.zeros(n)
        for a, b, length in zip(el["node1"].astype(int), el["node2"].astype(int), el["length_m"]):
            self.strip[a - 1] += 0.5 * length
            self.strip[b - 1] += 0.5 * length
        nm = int(md["mode"].max())
        phi = np.zeros((nm, n, 3))
        for row in md:
            phi[int(row["mode"]) - 1, int(row["node"]) - 1] = (row["phi_y"], row["phi_z"], row["phi_theta"])
        keep = list(range(1, nm + 1)) if not modes else list(modes)
        self.mode_ids = keep
        self.phi = phi[[m - 1 for m in keep]]                       # (modes, nodes, 3)
        self.f = np.array([modal["f_n_hz"][m - 1] for m in keep])
        self.m = np.array([modal["m_gen"][m - 1] for m in keep])
        self.xi = np.array([modal["xi"][m - 1] for m in keep])
        self.chord = 31.0

    @property
    def n_nodes(self):
        return len(self.x)

    def motion(self, q):
        """(y, z, θ) per node for modal coordinates q (modes,) → (nodes, 3)."""
        return np.einsum("mjr,m->jr", self.phi, q)

    def project(self, f):
        """Generalised forces Q_n = Σ_j φ_n(j)·F_j for nodal forces f (nodes, 3)."""
        return np.einsum("mjr,jr->m", self.phi, f)


class Sections:
    """One AeroDeckForces instance per deck node, raw FMI calls with preallocated buffers."""

    IN = ["u", "w", "y", "z", "theta", "ydot", "zdot", "thetadot", "ydd", "zdd", "thetadd"]
    OUT = ["Fy", "Fz", "Ftheta"]

    def __init__(self, fmu_path, strips, speed, internal_step):
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path))
        vr = {v.name: v.valueReference for v in self.md.modelVariables}
        config = Path(self.unzipdir) / "iabse-2a-section.toml"
        config.write_text(SECTION_CONFIG)
        self.insts = []
        for k, length in enumerate(strips):
            fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                            modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=f"node{k + 1}")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.setString([vr["config_file"]], [str(config)])
            fmu.setReal([vr["B"], vr["L"], vr["air_density"], vr["internal_step"], vr["V"]],
                        [31.0, float(length), 1.22, internal_step, speed])
            fmu.enterInitializationMode()
            self.insts.append(fmu)
        self.in_vr = (ctypes.c_uint * len(self.IN))(*[vr[k] for k in self.IN])
        self.out_vr = (ctypes.c_uint * 3)(*[vr[k] for k in self.OUT])
        self.in_buf = (ctypes.c_double * len(self.IN))()
        self.out_buf = (ctypes.c_double * 3)()
        f = self.insts[0]._functions
        self._set, self._get, self._step = f["fmi2SetReal"], f["fmi2GetReal"], f["fmi2DoStep"]

    def set_inputs(self, rows):
        """rows[j] = (u, w, y, z, θ, ẏ, ż, θ̇, ÿ, z̈, θ̈) of node j."""
        buf, vr, n = self.in_buf, self.in_vr, len(self.IN)
        for fmu, r in zip(self.insts, rows.tolist()):
            for i in range(n):
                buf[i] = r[i]
            if self._set(fmu.component, vr, n, buf) > 1:
                raise RuntimeError("fmi2SetReal failed")

    def forces(self):
        out = np.empty((len(self.insts), 3))
        buf = self.out_buf
        for j, fmu in enumerate(self.insts):
            self._get(fmu.component, self.out_vr, 3, buf)
            out[j] = (buf[0], buf[1], buf[2])
        return out

    def exit_init(self):
        for fmu in self.insts:
            fmu.exitInitializationMode()

    def do_step(self, t, h):
        for fmu in self.insts:
            if self._step(fmu.component, t, h, 1) > 1:
                raise RuntimeError(f"fmi2DoStep failed at t = {t:.3f} s (diverged)")

    def free(self):
        import shutil
        for fmu in self.insts:
            try:
                fmu.terminate()
            except Exception:
                pass
            fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class StripSections:
    """The same coupling through one ``AeroDeckForcesStrip<N>`` instance (N = nodes): one
    fmi2SetReal / fmi2GetReal / fmi2DoStep per call for the whole deck. The strip has one
    length parameter, so it runs at L = 1 m and the forces are scaled by each strip length
    L_j here (QSTC and RM forces are both proportional to L)."""

    IN, OUT = Sections.IN, Sections.OUT

    def __init__(self, fmu_path, strips, speed, internal_step):
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path))
        vr = {v.name: v.valueReference for v in self.md.modelVariables}
        config = Path(self.unzipdir) / "iabse-2a-section.toml"
        config.write_text(SECTION_CONFIG)
        n = len(strips)
        self.strips = np.asarray(strips, dtype=float)[:, None]
        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                        modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="deck")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([vr["config_file"]], [str(config)])
        fmu.setReal([vr["B"], vr["L"], vr["air_density"], vr["internal_step"], vr["V"]],
                    [31.0, 1.0, 1.22, internal_step, speed])
        fmu.enterInitializationMode()
        self.fmu, self.n = fmu, n
        # channel-major blocks: u[1..N], w[1..N], y[1..N], …
        self.in_vr = (ctypes.c_uint * (11 * n))(*[vr[f"{k}[{j + 1}]"] for k in self.IN for j in range(n)])
        self.out_vr = (ctypes.c_uint * (3 * n))(*[vr[f"{k}[{j + 1}]"] for k in self.OUT for j in range(n)])
        self.in_buf = (ctypes.c_double * (11 * n))()
        self.out_buf = (ctypes.c_double * (3 * n))()
        self.in_view = np.ctypeslib.as_array(self.in_buf)
        self.out_view = np.ctypeslib.as_array(self.out_buf)
        f = fmu._functions
        self._set, self._get, self._step = f["fmi2SetReal"], f["fmi2GetReal"], f["fmi2DoStep"]

    def set_inputs(self, rows):
        self.in_view[:] = np.asarray(rows).T.ravel()
        if self._set(self.fmu.component, self.in_vr, 11 * self.n, self.in_buf) > 1:
            raise RuntimeError("fmi2SetReal failed")

    def forces(self):
        if self._get(self.fmu.component, self.out_vr, 3 * self.n, self.out_buf) > 1:
            raise RuntimeError("fmi2GetReal failed")
        return self.out_view.reshape(3, self.n).T * self.strips

    def exit_init(self):
        self.fmu.exitInitializationMode()

    def do_step(self, t, h):
        if self._step(self.fmu.component, t, h, 1) > 1:
            raise RuntimeError(f"fmi2DoStep failed at t = {t:.3f} s (diverged)")

    def free(self):
        import shutil
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def internal_step_for(v):
    """RK4 step of the FMU [s]: the bb3nt RMs' fastest pole is ≈ 290 V/B 1/s, so h·λ ≤ 0.9
    (inside RK4's stability region with margin), at most 5 ms."""
    return min(5e-3, 0.9 * 31.0 / (290.0 * max(v, 1.0)))


def wind_field(v, duration, h, seed, cli=CLI, path=None):
    """(u, w) arrays (samples, nodes) at t = k·h, k = 0..duration/h, from `aerodeck bridge wind`
    (the CSV kept at `path` if given, e.g. for a second master)."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(path or Path(d) / "wind.csv")
        subprocess.run([str(cli), "bridge", "wind", "--speed", str(v), "--duration", str(duration),
                        "--dt", str(h), "--max-frequency", str(min(1.0, 0.5 / h)), "--seed", str(seed),
                        "--admittance", "--out", str(path)], check=True)
        data = np.loadtxt(path, delimiter=",", skiprows=1)
    return data[:, 1::2], data[:, 2::2]


def simulate(bridge, v, duration, h=0.0125, wind=None, disturbance=None, fmu_path=FORCES_STRIP, log=None, angle=0.0,
             info=None):
    """One coupled run at mean speed v [m/s]. wind = (u, w) per step and node (or None: still
    turbulence); disturbance = initial modal displacement added to the static state; angle =
    mean deck angle θ0 [rad] added to every section's θ (the modal θ is about it); info (a
    dict) receives the static state "q_static".
    Returns (t, q) with q (steps+1, modes) about the static state, and a status."""
    nm = len(bridge.f)
    disc = [oscillator_discretisation(f, xi, m, h) for f, xi, m in zip(bridge.f, bridge.xi, bridge.m)]
    big_phi = np.array([d[0] for d in disc])
    g0 = np.array([d[1] for d in disc])
    g1 = np.array([d[2] for d in disc])
    kmod = bridge.m * (2 * np.pi * bridge.f) ** 2
    kind = StripSections if "Strip" in Path(fmu_path).name else Sections
    secs = kind(fmu_path, bridge.strip, v, internal_step_for(v))
    n = bridge.n_nodes
    steps = int(round(duration / h))
    u = np.zeros((steps + 1, n)) if wind is None else wind[0]
    w = np.zeros((steps + 1, n)) if wind is None else wind[1]

    def inputs(k, x, acc=None):
        rows = np.zeros((n, 11))
        rows[:, 0], rows[:, 1] = u[k], w[k]
        rows[:, 2:5] = bridge.motion(x[:, 0])
        rows[:, 4] += angle
        rows[:, 5:8] = bridge.motion(x[:, 1])
        if acc is not None:
            rows[:, 8:11] = bridge.motion(acc)
        return rows

    # static state: K q = Q(q) of the mean forces, by fixed-point iteration (the aerodynamic
    # stiffness is far below K at these speeds)
    x = np.zeros((nm, 2))
    for _ in range(50):
        secs.set_inputs(inputs(0, x) * np.r_[0, 0, np.ones(9)])
        q_new = bridge.project(secs.forces()) / kmod
        done = np.max(np.abs(q_new - x[:, 0])) <= 1e-12 * max(np.max(np.abs(q_new)), 1e-30)
        x[:, 0] = q_new
        if done:
            break
    q_static = x[:, 0].copy()
    if info is not None:
        info["q_static"] = q_static
    if disturbance is not None:
        x[:, 0] += disturbance
    secs.set_inputs(inputs(0, x))
    secs.exit_init()
    q = np.empty((steps + 1, nm))
    status, t, k = "ok", 0.0, 0
    progress = max(1, steps // 10)
    try:
        for k in range(steps):
            q[k] = x[:, 0]
            secs.set_inputs(inputs(k, x))
            f0 = bridge.project(secs.forces())
            if not np.all(np.isfinite(f0)):
                status = "non-finite forces"
                break
            pred = np.einsum("mij,mj->mi", big_phi, x) + g0 * f0[:, None]
            secs.set_inputs(inputs(k, x, (pred[:, 1] - x[:, 1]) / h))
            secs.do_step(t, h)
            secs.set_inputs(inputs(k + 1, pred))
            f1 = bridge.project(secs.forces())
            x = pred + g1 * (f1 - f0)[:, None]
            t += h
            if log and k % progress == 0:
                log(f"    t = {t:7.1f} s / {duration:g} s")
        else:
            k = steps
    except RuntimeError as exc:
        status = f"stopped: {exc}"
    q[k] = x[:, 0]
    secs.free()
    return np.arange(k + 1) * h, q[:k + 1] - q_static, status


def node_std(bridge, q, skip):
    """σ of y, z, θ·B/2 [m] at every node over samples ≥ skip: (nodes, 3)."""
    qq = q[skip:] - q[skip:].mean(axis=0)
    cov = qq.T @ qq / len(qq)
    var = np.einsum("mjr,mn,njr->jr", bridge.phi, cov, bridge.phi)
    s = np.sqrt(np.maximum(var, 0.0))
    s[:, 2] *= 0.5 * bridge.chord
    return s


def psd(x, h, seg=4096):
    """One-sided Welch PSD (Hann, 50 % overlap) [unit²/Hz]."""
    from numpy.fft import rfft, rfftfreq
    seg = min(seg, len(x))
    win = np.hanning(seg)
    starts = range(0, len(x) - seg + 1, seg // 2)
    p = np.mean([np.abs(rfft((x[s:s + seg] - x[s:s + seg].mean()) * win)) ** 2 for s in starts], axis=0)
    return rfftfreq(seg, h), 2 * h * p / (win ** 2).sum()


SECTION_FILE = Path(__file__).resolve().parent / "iabse_2a_section.toml"


def fd_flutter(modes, cli=CLI, section=None):
    """Multimode p-k with the linearised forces of the FMU's own section model (QSTC + RM),
    branches started at 15 m/s (below, the modes sit at V* < 1.3, outside the data)."""
    cmd = [str(cli), "bridge", "flutter", "--section", str(section or SECTION_FILE), "--from-speed", "15"] + (["--modes", ",".join(map(str, modes))] if modes else [])
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def fd_buffeting(speeds, modes, cli=CLI, section=None, angle_deg=0.0):
    """Multimode buffeting σ and statistical bandwidths at nodes 36, 26: with the tabulated
    derivatives and quasi-steady admittances, or (`section`) the linearised transfer of the
    section model at the deck angle `angle_deg` [deg]."""
    cmd = [str(cli), "bridge", "buffeting", "-q", "--speeds", ",".join(f"{v:g}" for v in speeds)]
    cmd += ["--modes", ",".join(map(str, modes))] if modes else []
    cmd += ["--section", str(section), "--angle-deg", f"{angle_deg:g}"] if section else []
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def record_length(fd_row, se):
    """Record T [s] for a relative standard error `se` of σ_z and σ_θ·B/2 at midspan:
    ε = 1/(2√(B_e T)) (Bendat & Piersol §8.2) with the smaller frequency-domain bandwidth
    B_e [Hz] of the two. The lateral σ (mode 1 at 0.052 Hz) needs ≈ 10× longer."""
    be = min(fd_row["bandwidth_mid"][1], fd_row["bandwidth_mid"][2])
    return (0.5 / se) ** 2 / be


def standard_errors(row, fd_row, duration):
    """Standard errors [m] of the time-domain σ of a record of `duration` [s]."""
    for name in ("mid", "quarter"):
        for r, key in enumerate(["y", "z", "theta_half_b"]):
            be = fd_row[f"bandwidth_{name}"][r]
            row[f"se_{key}_{name}"] = row[f"std_{key}_{name}"] * 0.5 / math.sqrt(be * duration)


def decay(bridge, mode_index, v, duration, h, fmu_path=FORCES_STRIP):
    """Free decay of one mode in smooth wind at v [m/s] from a small displacement (mid-span
    θ ≈ 0.5°): growth rate σ [1/s] and damped frequency f [Hz] of its modal coordinate by
    the envelope fit of ``growth_rate``, the damping ratio ζ = −σ/|p| of the root
    p = σ + i2πf [-]."""
    d = np.zeros(len(bridge.f))
    d[mode_index] = math.radians(0.5)
    t, q, status = simulate(bridge, v, duration, h, disturbance=d, fmu_path=fmu_path)
    if status != "ok":
        raise RuntimeError(f"free decay at V = {v:g} m/s: {status}")
    s, f = growth_rate(t, q[:, mode_index] - np.median(q[:, mode_index]))
    return {"V": v, "growth_rate": s, "frequency": f, "damping_ratio": -s / math.hypot(s, 2 * math.pi * f)}


def td_torsion_mode(bridge, mode_index, speeds, duration, h, log=print, fmu_path=FORCES_STRIP):
    """The torsional mode with wind at each speed by a free decay (``decay``)."""
    rows = []
    for v in speeds:
        t0 = time.time()
        rows.append(decay(bridge, mode_index, v, duration, h, fmu_path))
        r = rows[-1]
        log(f"  V = {v:g} m/s: f = {r['frequency']:.4f} Hz, zeta = {r['damping_ratio']:+.4f} "
            f"(sigma {r['growth_rate']:+.5f} 1/s, {time.time() - t0:.0f} s)")
    return rows


def td_flutter(bridge, mode_index, v_guess, duration, h, tol=0.001, log=print, fmu_path=FORCES_STRIP, known=()):
    """Zero of the growth rate σ(V) [1/s] of the flutter mode's free decay (``decay``) by
    regula falsi (Illinois), until two root estimates differ by less than `tol` (relative).
    `known`: decay rows already run (e.g. the torsion rows) that may serve as bracket ends;
    otherwise the bracket starts ±5 % around `v_guess`."""
    runs = {r["V"]: (r["growth_rate"], r["frequency"]) for r in known}

    def sigma(v):
        if v not in runs:
            t0 = time.time()
            r = decay(bridge, mode_index, v, duration, h, fmu_path)
            runs[v] = (r["growth_rate"], r["frequency"])
            log(f"  V = {v:8.4f} m/s: sigma = {runs[v][0]:+.5f} 1/s, f = {runs[v][1]:.4f} Hz ({time.time() - t0:.0f} s)")
        return runs[v]

    below = [v for v, (s, _) in runs.items() if s < 0]
    above = [v for v, (s, _) in runs.items() if s >= 0]
    lo = max(below) if below else 0.95 * v_guess
    hi = min(above) if above else 1.05 * v_guess
    (s_lo, _), (s_hi, _) = sigma(lo), sigma(hi)
    while s_lo >= 0:
        hi, s_hi, lo = lo, s_lo, 0.9 * lo
        s_lo = sigma(lo)[0]
    while s_hi < 0:
        lo, s_lo, hi = hi, s_hi, 1.1 * hi
        s_hi = sigma(hi)[0]
    w_lo, w_hi, side, vf, prev = s_lo, s_hi, 0, None, None
    for _ in range(12):
        vf = lo - w_lo * (hi - lo) / (w_hi - w_lo)
        if prev is not None and abs(vf - prev) <= tol * vf:
            break
        prev = vf
        s = sigma(round(vf, 4))[0]
        if s < 0:
            lo, w_lo = round(vf, 4), s
            w_hi = 0.5 * w_hi if side == -1 else w_hi
            side = -1
        else:
            hi, w_hi = round(vf, 4), s
            w_lo = 0.5 * w_lo if side == 1 else w_lo
            side = 1
    near = min(runs, key=lambda v: abs(v - vf))
    return {"flutter_speed": vf, "flutter_frequency": runs[near][1],
            "bracket": [lo, hi], "growth_rate_at_bracket": [runs[lo][0], runs[hi][0]],
            "frequency_at_bracket": [runs[lo][1], runs[hi][1]], "runs": len(runs) - len(known)}


def plot_span(bridge, stats, fd_rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    for r, lab in enumerate(["σ_y [m]", "σ_z [m]", "σ_θ·B/2 [m]"]):
        for v, s in stats.items():
            line, = ax[r].plot(bridge.x, s[:, r], label=f"TD {v:g} m/s")
            row = fd_rows.get(v)
            if row:
                key = ["y", "z", "theta_half_b"][r]
                ax[r].plot([bridge.x[MID - 1], bridge.x[QUARTER - 1]],
                           [row[f"std_{key}_mid"], row[f"std_{key}_quarter"]], "o", color=line.get_color())
        ax[r].set_ylabel(lab)
        ax[r].grid(alpha=0.3)
    ax[0].legend(fontsize=8, ncol=4)
    ax[-1].set_xlabel("x [m] (towers at ±812 m; dots: frequency domain at nodes 36 and 26)")
    fig.suptitle("IABSE 2a: standard deviation along the span, co-simulation (lines) vs frequency domain (dots)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_spectra(bridge, records, h, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 3, figsize=(13, 7))
    for v, q in records.items():
        for i, node in enumerate((MID, QUARTER)):
            motion = np.einsum("mr,km->kr", bridge.phi[:, node - 1, :], q)
            motion[:, 2] *= 0.5 * bridge.chord
            for r in range(3):
                f, p = psd(motion[:, r], h)
                ax[i, r].loglog(f[1:], p[1:], lw=0.8, label=f"{v:g} m/s")
                ax[i, r].set_title(f"node {node}: {['y', 'z', 'θ·B/2'][r]}")
                ax[i, r].set_xlim(0.01, 1.0)
                ax[i, r].grid(alpha=0.3, which="both")
    ax[1, 1].set_xlabel("f [Hz]")
    ax[0, 0].set_ylabel("PSD [m²/Hz]")
    ax[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def td_buffeting(bridge, v, duration, transient, h, seed, fmu, fd_row=None, angle=0.0):
    """One buffeting run at the mean deck angle `angle` [rad]: (row of σ at nodes 36/26 with
    standard errors, σ per node, record)."""
    total = transient + duration
    wind = wind_field(v, total, h, seed)
    info = {}
    t, q, status = simulate(bridge, v, total, h, wind=wind, fmu_path=fmu, angle=angle, info=info)
    if status != "ok":
        raise RuntimeError(f"buffeting at V = {v:g} m/s: {status}")
    skip = int(round(transient / h))
    s = node_std(bridge, q, skip)
    row = {"V": v, "duration_s": duration}
    static = bridge.motion(info["q_static"])
    row["static_theta_mid_deg"] = math.degrees(angle + static[MID - 1, 2])
    row["static_z_mid"] = float(static[MID - 1, 1])
    for name, node in (("mid", MID), ("quarter", QUARTER)):
        for r, key in enumerate(["y", "z", "theta_half_b"]):
            row[f"std_{key}_{name}"] = float(s[node - 1, r])
    if fd_row:
        standard_errors(row, fd_row, duration)
    row["modal_std"] = [float(x) for x in q[skip:].std(axis=0)]
    return row, s, q[skip:]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out/iabse_2a", help="output directory")
    p.add_argument("--json", help="write {frequency_domain, time_domain} here")
    p.add_argument("--speeds", default="15,30,45,60", help="buffeting speeds [m/s]")
    p.add_argument("--se", type=float, default=0.3,
                   help="relative standard error of σ_z and σ_θ·B/2 at midspan that sizes each buffeting record "
                        "(T = 1/(4 B_e se²) with the frequency-domain bandwidth B_e; 0.3 → 55–90 s, 0.1 → 500–810 s)")
    p.add_argument("--duration", type=float, help="fixed buffeting record per speed [s] instead of --se")
    p.add_argument("--transient", type=float, default=30.0, help="discarded start [s]")
    p.add_argument("--step", type=float, default=0.0125,
                   help="communication step H [s]: the explicit coupling's growth-rate error is third order in H, "
                        "≈ +0.012 1/s at 0.05 s, ≈ +0.0002 1/s (≈ 0.1 %% of the flutter speed) at 0.0125 s")
    p.add_argument("--decay-duration", type=float, default=40.0,
                   help="record per free-decay run (torsion rows and flutter search) [s]")
    p.add_argument("--torsion-speeds", default="15,30,45,60,68", help="speeds of the torsion_mode rows [m/s]")
    p.add_argument("--modes", default="", help="modes used (default all 12), e.g. 2,9,11")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--angle-deg", type=float, default=0.0,
                   help="mean deck angle θ0 [deg]: added to every section's θ input (the nonlinear QSTC + RM "
                        "forces at θ0 + θ); the frequency-domain section model is linearised at θ0")
    p.add_argument("--section", type=Path, default=SECTION_FILE,
                   help="section configuration of every deck node (TOML as for the force FMU), e.g. another dataset")
    p.add_argument("--no-flutter", action="store_true", help="skip the co-simulated torsion rows and flutter search")
    p.add_argument("--single-fmus", action="store_true", help="one AeroDeckForces instance per node")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    modes = [int(m) for m in a.modes.split(",") if m]
    bridge = Bridge(modes or None)
    speeds = [float(v) for v in a.speeds.split(",") if v]
    fmu = FORCES_FMU if a.single_fmus else FORCES_STRIP
    if not fmu.exists():
        sys.exit(f"{fmu} not found: cargo run --release -p fmu-build -- --strips 71")
    angle = math.radians(a.angle_deg)
    global SECTION_CONFIG
    SECTION_CONFIG = a.section.read_text()
    t_start = time.time()

    # the p-k and the tabulated-derivative buffeting run beside the co-simulation
    pool = ThreadPoolExecutor(max_workers=2)
    fd_f_job = pool.submit(fd_flutter, modes, CLI, a.section)
    fd_b_job = pool.submit(fd_buffeting, speeds, modes) if speeds else None
    fd_sec = fd_buffeting(speeds, modes, section=a.section, angle_deg=a.angle_deg) if speeds else {"rows": []}
    fd_rows = {r["V"]: r for r in fd_sec["rows"]}
    print(f"frequency domain (section model, {a.angle_deg:g}°): {time.time() - t_start:.0f} s")

    td = {"rows": [], "timing_s": {}}
    stats, records = {}, {}
    for v in speeds:
        t0 = time.time()
        duration = a.duration or record_length(fd_rows[v], a.se)
        row, s, q = td_buffeting(bridge, v, duration, a.transient, a.step, a.seed, fmu, fd_rows.get(v), angle)
        stats[v], records[v] = s, q
        td["rows"].append(row)
        td["timing_s"][f"{v:g}"] = time.time() - t0
        print(f"  V = {v:g} m/s, {duration:.0f} s: mid σ_y, σ_z, σ_θB/2 = {s[MID - 1, 0]:.4f}, {s[MID - 1, 1]:.4f}, "
              f"{s[MID - 1, 2]:.4f} m ({time.time() - t0:.0f} s)")
    np.savetxt(out / "node_std.csv",
               np.column_stack([np.repeat(list(stats), bridge.n_nodes), np.tile(np.arange(1, bridge.n_nodes + 1), len(stats)),
                                np.concatenate(list(stats.values()))]) if stats else np.zeros((0, 5)),
               delimiter=",", header="V,node,std_y,std_z,std_theta_half_b", comments="")
    if stats:
        plot_span(bridge, stats, fd_rows, out / "span_std.png")
        plot_spectra(bridge, records, a.step, out / "spectra.png")

    fd_f = fd_f_job.result()
    fd_b = fd_b_job.result() if fd_b_job else {"rows": []}
    fd = {"flutter_speed": fd_f["flutter_speed"], "flutter_frequency": fd_f["flutter_frequency"],
          "flutter_mode": fd_f["flutter_mode"], "torsion_mode": fd_f["torsion_mode"], "rows": fd_b["rows"],
          "rows_section": fd_sec["rows"]}
    print(f"frequency domain: flutter {fd['flutter_speed']:.3f} m/s, {fd['flutter_frequency']:.4f} Hz "
          f"(mode {fd['flutter_mode']})")
    if not a.no_flutter:
        m = bridge.mode_ids.index(fd["flutter_mode"])
        t0 = time.time()
        print(f"torsion mode (mode {fd['flutter_mode']}) by free decay, {a.decay_duration:g} s each:")
        td["torsion_mode"] = td_torsion_mode(bridge, m, [float(v) for v in a.torsion_speeds.split(",") if v],
                                             a.decay_duration, a.step, fmu_path=fmu)
        td["timing_s"]["torsion_mode"] = time.time() - t0
        t0 = time.time()
        tdf = td_flutter(bridge, m, fd["flutter_speed"], a.decay_duration, a.step, fmu_path=fmu,
                         known=td["torsion_mode"])
        td["timing_s"]["flutter"] = time.time() - t0
        td.update(tdf)
        print(f"co-simulation flutter {tdf['flutter_speed']:.3f} m/s ({tdf['flutter_frequency']:.4f} Hz), "
              f"FD {fd['flutter_speed']:.3f} m/s: {100 * (tdf['flutter_speed'] / fd['flutter_speed'] - 1):+.2f} %")
    td["transient_s"], td["step_s"], td["angle_deg"], td["seed"] = a.transient, a.step, a.angle_deg, a.seed
    result = {"frequency_domain": fd, "time_domain": td, "wall_time_s": time.time() - t_start}
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {a.json}")
    print(f"total {time.time() - t_start:.0f} s")


if __name__ == "__main__":
    main()
