"""Full-bridge flutter by co-simulation: a modal model of a suspension-bridge main span
(Python, the master) coupled to N ``AeroDeckForces`` FMUs (one per span segment), with
fmpy's ``FMU2Slave``.

    cargo run --release -p fmu-build            # target/fmu/AeroDeckForces.fmu, and the CLI
                                                # target/release/aerodeck (section reference)
    .venv/bin/python examples/python/full_bridge_coupling.py [--out out/full_bridge]

Structure ("wind-tunnel-scale bridge", so the FMU's default bb3t dataset applies)
-------------------------------------------------------------------------------
Main span ℓ = 40 m, pinned-pinned, uniform, with the per-length properties of the bb3t
configuration-2 section (case ``bb3t-c2-test2-1``): chord B = 1.17 m (ℓ/B ≈ 34, a 1:34 model
of a ≈ 1.4 km suspension span with a 40 m deck), m = 17.42 kg/m, I = 2.59 kg m²/m, mounting
angle 3°. Mode shapes φ_n(x) = sin(nπx/ℓ), for n = 1..n_modes (default 2), both vertical
(z) and torsional (θ); lateral motion y is not modelled (held 0, as the section's
restrained y).

    vertical  n:  f_zn = n · 1.37 Hz,  ζ_zn = 0.58 %
    torsional n:  f_θn = n · 2.08 Hz,  ζ_θn = 0.39 %

The frequencies scale with n (not n²): the stiffness of a suspension bridge is dominated by
the cable tension (taut-string behaviour); the damping ratios are those of the section for
every mode. The generalised masses are the lumped sums over the segments,
M_zn = Σ_k m L φ_n(x_k)² = m ℓ / 2 and M_θn = I ℓ / 2 (exact for midpoints, n < N).

Aerodynamics
------------
N segments (default 20) of length L = ℓ/N, one ``AeroDeckForces`` instance each, at the
midpoints x_k = (k + ½) L, with the FMU's L parameter set to L (forces per segment) and
internal_step = 1 ms (the FMU default). Inputs per segment: V (uniform), u = w = 0,
y = ẏ = 0, z_k = Σ φ_n(x_k) q_zn, θ_k = 3° + Σ φ_n(x_k) q_θn and the rates; ÿ, z̈, θ̈ = 0
(the bb3t RM bank has no added mass).

Coupling scheme (explicit, non-iterative predictor-corrector; default H = 1 ms)
-------------------------------------------------------------------------------
At t_k: motion from q(t_k) → set the inputs of every instance → read F_k (the outputs
reflect the inputs just set) → predictor: the modal advance with the generalised forces
Q_n = Σ_k φ_n(x_k) F_k held, exact (matrix exponential) for q̈ + 2ζω q̇ + ω² q = Q/M →
set (z, θ, ż, θ̇) at t_k and the mean accelerations of the prediction (z̈, θ̈ inputs, which
the FMU uses to extrapolate the motion over the step) → fmi2DoStep(t_k, H) on every
instance → set the predicted motion at t_k+1 → read F_k+1 → corrector: the modal advance
with the forces linear from Q(t_k) to Q(t_k+1) (exact first-order-hold discretisation).
``--coupling hold`` is the plain scheme (inputs and forces held, zero accelerations): with
the fitted bb3t RMs it needs H ≪ 1 ms (their −ż/V channel has a fast pole with a large,
nearly cancelled feed-through, so a stepped ż produces a large spurious force).

Above the flutter speed (≈ 15.1 m/s) the coupled run grows smoothly: at 15.4 m/s (2 %
above, 2 modes per kind) σ = 0.060, 0.057 and 0.053 1/s over 3–15, 15–27 and 27–39 s while
θ at mid-span grows from 0.13° to 0.49° (3 modes per kind: the same to 3 digits), and at
16.0 m/s (6 % above) σ falls from 0.158 to 0.086 1/s as θ grows from 0.5° to 8.3°, the QSTC
nonlinearity bending the growth toward a limit cycle. The mid-span z oscillates about the
static deflection (mean 0.003 mm over 5–35 s at 15.4 m/s, rms 2.0 mm). The test
``test_growth_above_flutter_is_smooth`` keeps it so. (The blow-up after ≈ 11 s and the
0.4 mm offset noted at 320b37a predate the recalibrated bb3t data and the RM scheduling
that blends knot outputs, 29951a2, and no longer occur.)

Mean state: the deck starts at the static modal equilibrium q_s = Q_s / K of the forces at
rest (exact for the bb3t data, whose moment vanishes at the 3° mounting angle, so the mean
load only deflects z, which does not enter the forces), plus an initial displacement of the
first torsional mode (0.1° at mid-span).

Flutter speed: for each mean speed the growth rate σ of the first torsional modal
coordinate is an exponential (least-squares) fit of the log of its peak envelope after a
transient; the speed where σ crosses zero is bracketed on a coarse scan and bisected to
0.5 % (the final value interpolates σ linearly in the last bracket). For sin(πx/ℓ) shapes
and uniform properties the generalised section of modes (z1, θ1) IS the section with the
same mass, frequencies and damping, so the result must agree with
``aerodeck flutter --case bb3t-c2-test2-1`` (≈ 15.07 m/s with the calibrated reconstructed bb3t data).
"""

import argparse
import ctypes
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
FORCES_FMU = TARGET / "fmu" / "AeroDeckForces.fmu"
CLI = TARGET / "release" / "aerodeck"
REFERENCE_CASE = "bb3t-c2-test2-1"

# The configuration of every segment instance: case bb3t-c2-test2-1 (`aerodeck cases
# --export`) without its gusts. It names the built-in dataset "bb3t", whose RM parameters are
# built in; the FMU's default config names the resource file "bb3t.toml", for which the
# instance identifies the RM parameters from the dataset at every instantiation (≈ 20 s).
SEGMENT_CONFIG = """\
name = "full-bridge-segment"

[section]
length = 1.0
air_density = 1.225

[structure]
mass = 17.42
inertia = 2.59
mounting_angle_deg = 3.0

[structure.frequency]
y = 0.0
z = 1.37
theta = 2.08

[structure.damping_ratio]
y = 0.0
z = 0.0058
theta = 0.0039

[structure.restrained]
y = true
z = false
theta = false

[structure.initial_offset]
y = 0.0
z = 0.0
theta = 0.0

[aero]
dataset = "bb3t"

[aero.qstc]
b1_correction = true

[aero.static]
linearized = false

[aero.rm]
self_excited = true
buffeting = true
schedule_on_slow_angle = true
slow_angle_vstar = 20.0

[wind]
mean_speed = 14.1
interpolation = "linear"

[run]
duration = 40.0
dt = 0.005
substeps = 1
integrator = "rk4"
rtol = 0.00000001
atol = 0.0000000001
start_at_equilibrium = true
divergence_angle = 0.5
input_hold = false
"""


@dataclass
class Bridge:
    """Uniform pinned-pinned span with sinusoidal modes (see the module docstring)."""
    span: float = 40.0                # ℓ [m]
    n_segments: int = 20              # N
    n_modes: int = 2                  # vertical and torsional modes n = 1..n_modes
    mass: float = 17.42               # m [kg/m]
    inertia: float = 2.59             # I [kg m²/m]
    f_z1: float = 1.37                # [Hz]
    f_theta1: float = 2.08            # [Hz]
    zeta_z: float = 0.0058
    zeta_theta: float = 0.0039
    mounting_angle_deg: float = 3.0
    frequency_exponent: float = 1.0   # f_n = n^p f_1 (1: cable-dominated suspension bridge)

    @property
    def seg_length(self):
        return self.span / self.n_segments

    @property
    def x(self):
        return (np.arange(self.n_segments) + 0.5) * self.seg_length

    def shapes(self, x=None):
        """φ[n-1, k] = sin(nπx_k/ℓ)."""
        x = self.x if x is None else np.asarray(x)
        n = np.arange(1, self.n_modes + 1)[:, None]
        return np.sin(n * np.pi * x[None, :] / self.span)

    def modes(self):
        """(kind, n, f [Hz], ζ, generalised mass) for every mode: vertical first."""
        phi2 = (self.shapes() ** 2).sum(axis=1) * self.seg_length
        out = []
        for kind, f1, zeta, mu in (("z", self.f_z1, self.zeta_z, self.mass),
                                   ("theta", self.f_theta1, self.zeta_theta, self.inertia)):
            for n in range(1, self.n_modes + 1):
                out.append((kind, n, f1 * n ** self.frequency_exponent, zeta, mu * phi2[n - 1]))
        return out


def expm(m, terms=24):
    """Matrix exponential (scaling and squaring of the Taylor series; small matrices)."""
    k = max(0, int(np.ceil(np.log2(max(np.abs(m).sum(axis=1).max(), 1e-300)))) + 1)
    a = m / 2.0 ** k
    out, term = np.eye(len(m)), np.eye(len(m))
    for j in range(1, terms):
        term = term @ a / j
        out = out + term
    for _ in range(k):
        out = out @ out
    return out


def oscillator_discretisation(f, zeta, mass, h):
    """Exact discretisation of q̈ + 2ζω q̇ + ω² q = Q(t)/M over a step h for a force Q
    linear in time from Q0 to Q1: x⁺ = Φ x + Γ0 Q0 + Γ1 (Q1 − Q0), x = (q, q̇).
    (Γ1 = 0 contribution: the force held at Q0.)"""
    w = 2 * np.pi * f
    aug = np.zeros((4, 4))
    aug[:2, :2] = [[0.0, 1.0], [-w * w, -2 * zeta * w]]
    aug[1, 2] = 1.0 / mass
    aug[2, 3] = 1.0 / h
    e = expm(aug * h)
    return e[:2, :2], e[:2, 2], e[:2, 3]


def zoh_oscillator(f, zeta, mass, h):
    """Φ, Γ0 of `oscillator_discretisation` (force held)."""
    phi, g0, _ = oscillator_discretisation(f, zeta, mass, h)
    return phi, g0


class ForceSegments:
    """N instances of AeroDeckForces driven through the raw FMI 2 calls (preallocated
    ctypes arrays: the Python overhead per call is what bounds the run time)."""

    IN = ["V", "u", "w", "y", "z", "theta", "ydot", "zdot", "thetadot", "ydd", "zdd", "thetadd"]
    MOTION = ["z", "theta", "zdot", "thetadot", "zdd", "thetadd"]
    OUT = ["Fz", "Ftheta", "status"]

    def __init__(self, fmu_path, n, seg_length, speed, internal_step=1e-3, t0=0.0):
        self.md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.config = Path(self.unzipdir) / "full-bridge-segment.toml"
        self.config.write_text(SEGMENT_CONFIG)
        self.insts = []
        for k in range(n):
            fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                            modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=f"seg{k}")
            fmu.instantiate()
            fmu.setupExperiment(startTime=t0)
            fmu.setString([self.vr["config_file"]], [str(self.config)])
            fmu.setReal([self.vr["L"], self.vr["internal_step"], self.vr["V"]], [seg_length, internal_step, speed])
            fmu.enterInitializationMode()
            self.insts.append(fmu)
        self.motion_vr = (ctypes.c_uint * 6)(*[self.vr[k] for k in self.MOTION])
        self.force_vr = (ctypes.c_uint * 2)(self.vr["Fz"], self.vr["Ftheta"])
        self.motion_buf = (ctypes.c_double * 6)()
        self.force_buf = (ctypes.c_double * 2)()

    def set_motion(self, motion):
        """motion[k] = (z, θ, ż, θ̇, z̈, θ̈) of segment k."""
        buf, vr, fn = self.motion_buf, self.motion_vr, self.insts[0]._functions["fmi2SetReal"]
        for fmu, m in zip(self.insts, motion.tolist()):
            buf[0], buf[1], buf[2], buf[3], buf[4], buf[5] = m
            status = fn(fmu.component, vr, 6, buf)
            if status > 1:
                raise RuntimeError(f"fmi2SetReal: status {status}")

    def forces(self):
        """(Fz, Fθ) per segment [N, N m] at the current inputs, shape (N, 2)."""
        out = []
        buf, vr, fn = self.force_buf, self.force_vr, self.insts[0]._functions["fmi2GetReal"]
        for fmu in self.insts:
            fn(fmu.component, vr, 2, buf)
            out.append((buf[0], buf[1]))
        return np.array(out)

    def exit_init(self):
        for fmu in self.insts:
            fmu.exitInitializationMode()

    def do_step(self, t, h):
        fn = self.insts[0]._functions["fmi2DoStep"]
        for fmu in self.insts:
            status = fn(fmu.component, t, h, 1)
            if status > 1:
                raise RuntimeError(f"fmi2DoStep: status {status} at t = {t:.4f} s (diverged)")

    def free(self):
        for fmu in self.insts:
            try:
                fmu.terminate()
            except Exception:
                pass
            fmu.freeInstance()
        import shutil
        shutil.rmtree(self.unzipdir, ignore_errors=True)


@dataclass
class Record:
    speed: float
    t: np.ndarray
    qz: np.ndarray          # (steps+1, n_modes)
    qt: np.ndarray
    x: np.ndarray
    shapes: np.ndarray
    sigma: float = float("nan")
    frequency: float = float("nan")
    info: dict = field(default_factory=dict)


def simulate(bridge, speed, duration=25.0, h=5e-3, theta0_deg=0.1, z0=0.0, fmu_path=FORCES_FMU,
             internal_step=1e-3, coupling="predictor"):
    """One coupled run at mean speed `speed` from the static equilibrium plus an initial
    displacement of the first torsional (θ0 at mid-span) and vertical (z0) modes."""
    modes = bridge.modes()
    nm = bridge.n_modes
    phi = bridge.shapes()                        # (nm, N)
    mount = math.radians(bridge.mounting_angle_deg)
    disc = [oscillator_discretisation(f, zeta, m, h) for (_, _, f, zeta, m) in modes]
    big_phi = np.array([d[0] for d in disc])
    gamma0 = np.array([d[1] for d in disc])
    gamma1 = np.array([d[2] for d in disc])
    kmod = np.array([m * (2 * np.pi * f) ** 2 for (_, _, f, _, m) in modes])

    seg = ForceSegments(fmu_path, bridge.n_segments, bridge.seg_length, speed, internal_step)
    # static equilibrium: the forces at rest (θ = mounting angle) projected onto the modes
    rest = np.zeros((bridge.n_segments, 6))
    rest[:, 1] = mount
    seg.set_motion(rest)
    f_rest = seg.forces()
    q_static = np.concatenate([phi @ f_rest[:, 0], phi @ f_rest[:, 1]]) / kmod
    x = np.zeros((2 * nm, 2))                    # (q, q̇) per mode, vertical then torsional
    x[:, 0] = q_static
    x[0, 0] += z0
    x[nm, 0] += math.radians(theta0_deg)

    def motion(x, acc=None):
        qz, qt = x[:nm], x[nm:]
        az, at = (np.zeros(nm), np.zeros(nm)) if acc is None else (acc[:nm], acc[nm:])
        return np.column_stack([phi.T @ qz[:, 0], mount + phi.T @ qt[:, 0], phi.T @ qz[:, 1], phi.T @ qt[:, 1],
                                phi.T @ az, phi.T @ at])

    def project(f):
        return np.concatenate([phi @ f[:, 0], phi @ f[:, 1]])

    seg.set_motion(motion(x))                    # the RM states start in steady state here
    seg.exit_init()
    steps = int(round(duration / h))
    qz = np.empty((steps + 1, nm))
    qt = np.empty((steps + 1, nm))
    t = 0.0
    status = "ok"
    k = 0
    for k in range(steps):
        qz[k], qt[k] = x[:nm, 0], x[nm:, 0]
        seg.set_motion(motion(x))
        q0 = project(seg.forces())
        if not np.all(np.isfinite(q0)):
            status = "non-finite forces"
            break
        free = np.einsum("mij,mj->mi", big_phi, x)
        pred = free + gamma0 * q0[:, None]      # predictor: the structure with q0 held
        if coupling == "hold":
            step_motion = None
        else:                                    # the FMUs step along the predicted motion
            step_motion = motion(x, (pred[:, 1] - x[:, 1]) / h)
            seg.set_motion(step_motion)
        try:
            seg.do_step(t, h)
        except Exception as exc:                 # fmi2Discard: |θ| above divergence_angle
            status = f"stopped: {exc}"
            break
        if coupling == "hold":
            x = pred
        else:                                    # corrector: forces linear from q0 to q1
            seg.set_motion(motion(pred))
            q1 = project(seg.forces())
            x = pred + gamma1 * (q1 - q0)[:, None]
        t += h
    else:
        k = steps
    qz[k], qt[k] = x[:nm, 0], x[nm:, 0]
    seg.free()
    rec = Record(speed, np.arange(k + 1) * h, qz[:k + 1] - q_static[:nm], qt[:k + 1] - q_static[nm:],
                 bridge.x, phi, info={"status": status, "h": h, "internal_step": internal_step,
                                       "coupling": coupling})
    rec.sigma, rec.frequency = growth_rate(rec.t, rec.qt[:, 0])
    return rec


def growth_rate(t, q, skip=None):
    """Growth rate σ [1/s] (> 0 growing) and frequency [Hz] of an oscillating record: a
    least-squares line through log |q| at its extrema (the envelope), after `skip` seconds
    (default: 2 cycles or 15 % of the record, the transient of the other modes)."""
    i = np.where((np.abs(q[1:-1]) >= np.abs(q[:-2])) & (np.abs(q[1:-1]) > np.abs(q[2:]))
                 & (np.sign(q[1:-1]) != 0))[0] + 1
    if len(i) < 6:
        return float("nan"), float("nan")
    period = 2 * np.median(np.diff(t[i]))
    skip = max(2 * period, 0.15 * t[-1]) if skip is None else skip
    i = i[t[i] >= skip]
    if len(i) < 4:
        return float("nan"), float("nan")
    # refine each extremum by a parabola through 3 samples (peak time and value)
    y0, y1, y2 = np.abs(q[i - 1]), np.abs(q[i]), np.abs(q[i + 1])
    den = y0 - 2 * y1 + y2
    d = np.where(den != 0, 0.5 * (y0 - y2) / np.where(den != 0, den, 1), 0.0)
    dt = t[1] - t[0]
    tp = t[i] + d * dt
    yp = y1 - 0.25 * (y0 - y2) * d
    slope, _ = np.polyfit(tp, np.log(yp), 1)
    return float(slope), float(1.0 / (2 * np.median(np.diff(tp))))


def find_flutter(bridge, speeds, tol=0.005, log=print, **kw):
    """Bracket the zero of σ(V) on the scan `speeds`, bisect until the bracket is within
    `tol` (relative), interpolate σ linearly in it. Returns (V_f, records by speed)."""
    runs = {}

    def sigma(v):
        t0 = time.time()
        rec = simulate(bridge, v, **kw)
        runs[v] = rec
        log(f"  V = {v:7.4f} m/s: sigma = {rec.sigma:+.5f} 1/s, f = {rec.frequency:.4f} Hz, "
            f"zeta = {-rec.sigma / (2 * np.pi * rec.frequency) * 100:+.3f} % ({rec.info['status']}, {time.time() - t0:.1f} s)")
        return rec.sigma

    lo = hi = None
    prev = None
    for v in speeds:
        s = sigma(v)
        if prev is not None and prev[1] < 0 <= s:
            lo, hi = prev, (v, s)
            break
        prev = (v, s)
    if lo is None:
        raise RuntimeError(f"no sign change of the growth rate on the scan {list(speeds)}")
    while (hi[0] - lo[0]) / (0.5 * (hi[0] + lo[0])) > tol:
        v = 0.5 * (lo[0] + hi[0])
        s = sigma(v)
        if s < 0:
            lo = (v, s)
        else:
            hi = (v, s)
    vf = lo[0] - lo[1] * (hi[0] - lo[0]) / (hi[1] - lo[1])
    return vf, runs, (lo, hi)


def section_flutter(cli=CLI, case=REFERENCE_CASE, sets=()):
    """Section-level flutter speed of the linearised full model (`aerodeck flutter`)."""
    cmd = [str(cli), "flutter", "--case", case] + [a for s in sets for a in ("--set", s)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def section_sets(bridge):
    """The `--set` overrides that make the reference case the generalised section of (z1, θ1)."""
    return [f"structure.mass={bridge.mass}", f"structure.inertia={bridge.inertia}",
            f"structure.frequency.z={bridge.f_z1}", f"structure.frequency.theta={bridge.f_theta1}",
            f"structure.damping_ratio.z={bridge.zeta_z}", f"structure.damping_ratio.theta={bridge.zeta_theta}",
            f"structure.mounting_angle_deg={bridge.mounting_angle_deg}"]


def plot(rec, bridge, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = np.linspace(0, bridge.span, 201)
    phis = bridge.shapes(xs)
    z = rec.qz @ phis                              # (steps, 201)
    th = np.degrees(rec.qt @ phis)
    n = len(rec.t)
    last = slice(max(0, n - int(round(4.0 / (rec.t[1] - rec.t[0])))), n)   # the last 4 s
    fig, ax = plt.subplots(2, 2, figsize=(12, 7))
    for a, data, lab in ((ax[0, 0], 1e3 * z, "z [mm]"), (ax[1, 0], th, "θ [deg]")):
        a.fill_between(xs, data[last].min(axis=0), data[last].max(axis=0), alpha=0.3, label="envelope, last 4 s")
        a.fill_between(xs, data.min(axis=0), data.max(axis=0), alpha=0.15, label="envelope, whole record")
        a.plot(xs, data[-1], "k", lw=1, label="at the end")
        a.set_xlabel("x [m]")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    mid = bridge.shapes([0.5 * bridge.span])[:, 0]
    ax[0, 1].plot(rec.t, 1e3 * rec.qz @ mid)
    ax[0, 1].set_ylabel("mid-span z [mm]")
    ax[1, 1].plot(rec.t, np.degrees(rec.qt @ mid))
    ax[1, 1].set_ylabel("mid-span θ [deg]")
    for a in ax[:, 1]:
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/full_bridge", help="output directory (default out/full_bridge)")
    p.add_argument("--segments", type=int, default=20, help="number of segments / FMU instances N (>= 20)")
    p.add_argument("--modes", type=int, default=2, help="vertical and torsional modes n = 1..M (default 2)")
    p.add_argument("--span", type=float, default=40.0, help="main span ℓ [m]")
    p.add_argument("--step", type=float, default=1e-3, help="communication step H [s] (default 1 ms)")
    p.add_argument("--duration", type=float, default=12.0, help="record length per speed [s]")
    p.add_argument("--speeds", default="12.5:15.5:1.0", help="coarse scan A:B:STEP [m/s]")
    p.add_argument("--coupling", choices=["predictor", "hold"], default="predictor", help="coupling scheme")
    p.add_argument("--no-halving", action="store_true", help="skip the H/2 check")
    a = p.parse_args(argv)

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    bridge = Bridge(span=a.span, n_segments=a.segments, n_modes=a.modes)
    lo, hi, st = (float(s) for s in a.speeds.split(":"))
    speeds = np.round(np.arange(lo, hi + 1e-9, st), 6)
    print(f"span {bridge.span} m, {bridge.n_segments} segments of {bridge.seg_length} m, modes:")
    for kind, n, f, zeta, m in bridge.modes():
        print(f"  {kind:5s} n={n}: f = {f:.3f} Hz, zeta = {100 * zeta:.2f} %, M = {m:.2f} {'kg' if kind == 'z' else 'kg m2'}")

    ref = None
    if CLI.exists():
        ref = section_flutter(sets=section_sets(bridge))
        print(f"section flutter (aerodeck flutter --case {REFERENCE_CASE}): {ref['flutter_speed']:.4f} m/s, "
              f"{ref['flutter_frequency']:.4f} Hz ({ref['mode']})")

    t0 = time.time()
    print(f"coupled model ({a.coupling}), H = {1e3 * a.step:g} ms, records {a.duration:g} s:")
    vf, runs, bracket = find_flutter(bridge, speeds, duration=a.duration, h=a.step, coupling=a.coupling)
    print(f"coupled flutter speed {vf:.4f} m/s (bracket {bracket[0][0]:.4f}..{bracket[1][0]:.4f}), {time.time() - t0:.0f} s")
    result = {"flutter_speed": vf, "bracket": [bracket[0][0], bracket[1][0]], "step": a.step,
              "duration": a.duration, "segments": bridge.n_segments, "modes": bridge.n_modes, "span": bridge.span,
              "runs": {f"{v:.4f}": {"sigma": r.sigma, "frequency": r.frequency} for v, r in sorted(runs.items())}}

    if not a.no_halving:
        print(f"H/2 = {0.5e3 * a.step:g} ms on the final bracket:")
        lo_v, hi_v = bracket[0][0], bracket[1][0]
        half = {}
        for v in (lo_v, hi_v):
            r = simulate(bridge, v, duration=a.duration, h=0.5 * a.step, coupling=a.coupling)
            half[v] = r.sigma
            print(f"  V = {v:7.4f} m/s: sigma = {r.sigma:+.5f} 1/s")
        vf2 = lo_v - half[lo_v] * (hi_v - lo_v) / (half[hi_v] - half[lo_v])
        print(f"coupled flutter speed with H/2: {vf2:.4f} m/s (shift {100 * (vf - vf2) / vf2:+.3f} %)")
        result["flutter_speed_half_step"] = vf2

    if ref is not None:
        err = (vf - ref["flutter_speed"]) / ref["flutter_speed"]
        print(f"coupled / section: {vf:.4f} / {ref['flutter_speed']:.4f} m/s ({100 * err:+.2f} %)")
        result["section_flutter_speed"] = ref["flutter_speed"]
        result["relative_difference"] = err

    near = simulate(bridge, round(bracket[1][0] * 1.02, 4), duration=a.duration, h=a.step, coupling=a.coupling)
    plot(near, bridge, out / "response_near_flutter.png",
         f"full bridge, {bridge.n_segments} AeroDeckForces segments, V = {near.speed:g} m/s "
         f"(flutter {vf:.3f} m/s), sigma = {near.sigma:+.4f} 1/s")
    (out / "flutter.json").write_text(json.dumps(result, indent=2))
    print(f"wrote {out / 'response_near_flutter.png'} and {out / 'flutter.json'}")
    return result


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
