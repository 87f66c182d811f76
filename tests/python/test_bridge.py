"""IABSE 2a bridge (examples/python/iabse_2a_bridge.py): the co-simulated flutter against
the library's multimode frequency-domain analysis of the same section model.

The co-simulation's growth rate σ of the flutter mode (mode 9) at a speed just below the
frequency-domain flutter speed V_F must equal Re p of the p-k analysis (``aerodeck bridge
flutter --section``, the linearised forces of the FMU's own QSTC + RM model) to within what
a 1 % error of the flutter speed makes of σ: 0.01·V_F·|dσ/dV|, the slope from the p-k root
between V and V_F (where σ = 0). One run of 40 s at H = 12.5 ms on one
``AeroDeckForcesStrip71`` (≈ 15 s) and one p-k sweep (≈ 10 s).
"""

import importlib.util
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, TARGET

EXAMPLES = ROOT / "examples" / "python"
sys.path.insert(0, str(EXAMPLES))
spec = importlib.util.spec_from_file_location("iabse_2a_bridge", EXAMPLES / "iabse_2a_bridge.py")
bridge_example = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bridge_example)


@pytest.fixture(scope="module")
def strip71():
    """The 71-element force strip (its build makes the CLI too)."""
    path = TARGET / "fmu" / "AeroDeckForcesStrip71.fmu"
    if os.environ.get("AERODECK_NO_BUILD") != "1":
        subprocess.run(["cargo", "run", "--release", "-p", "fmu-build", "--", "--strips", "71"],
                       cwd=ROOT, check=True, capture_output=True)
    assert path.exists(), f"{path} missing (cargo run --release -p fmu-build -- --strips 71)"
    return path


def pk(cli, speeds):
    out = subprocess.run([str(cli), "bridge", "flutter", "--section", str(bridge_example.SECTION_FILE),
                          "--from-speed", "15", "--speeds", ",".join(f"{v:g}" for v in speeds)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def test_cosimulated_growth_rate_is_the_frequency_domain_root(strip71):
    cli = TARGET / "release" / "aerodeck"
    fd = pk(cli, [15.0])  # flutter speed first, then the root just below it
    vf = fd["flutter_speed"]
    assert fd["flutter_mode"] == 9
    v = round(0.94 * vf, 2)
    row = pk(cli, [v])["torsion_mode"][0]
    zeta, f = row["damping_ratio"], row["frequency"]
    sigma_fd = -zeta * 2 * math.pi * f / math.sqrt(1 - zeta * zeta)  # Re p [1/s]
    slope = -sigma_fd / (vf - v)  # dσ/dV [1/(s·m/s)] across the last 6 % below V_F
    br = bridge_example.Bridge()
    m = br.mode_ids.index(9)
    d = np.zeros(len(br.f))
    d[m] = math.radians(0.5)
    t, q, status = bridge_example.simulate(br, v, 40.0, 0.0125, disturbance=d, fmu_path=strip71)
    assert status == "ok"
    sigma_td, f_td = bridge_example.growth_rate(t, q[:, m] - np.median(q[:, m]))
    # 1 % of the flutter speed, in growth rate
    tol = 0.01 * vf * slope
    assert abs(sigma_td - sigma_fd) < tol, (
        f"V = {v} m/s: co-simulation σ = {sigma_td:+.5f} 1/s, p-k {sigma_fd:+.5f} 1/s (tolerance {tol:.5f})")
    # the frequency of the same root: 1 % (the p-k frequency changes by 3 % over the 6 %)
    assert f_td == pytest.approx(f, rel=0.01)


def rust_master(cli_dir, v, wind, transient, strip):
    """The `fmi`-crate master (examples/iabse_2a_master.rs), built in release next to the CLI
    (`scripts/test-all` builds it before pytest and sets AERODECK_NO_BUILD=1)."""
    if os.environ.get("AERODECK_NO_BUILD") != "1":
        subprocess.run(["cargo", "build", "-q", "--release", "--example", "iabse_2a_master"],
                       cwd=ROOT, check=True)
    exe = TARGET / "release" / "examples" / "iabse_2a_master"
    assert exe.exists(), f"{exe} missing (cargo build --release --example iabse_2a_master)"
    out = subprocess.run([str(exe), "--speed", f"{v!r}", "--wind", str(wind), "--transient", f"{transient!r}",
                          "--fmu", str(strip)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def test_rust_master_gives_the_fmpy_masters_statistics(strip71, tmp_path):
    """Two importers, one coupled bridge: fmpy and the `fmi` crate drive the same strip FMU
    with the same wind file (bit-equal inputs), so the statistics agree to round-off. The
    masters sum the modal projections in different orders (einsum against loops) and
    discretise with different matrix exponentials (scipy against nalgebra): ≈ 1e-15 per
    operation, kept at that level by the damped, stable system over 10 s, so 1e-9 relative is
    far above round-off and far below any difference of coupling (a one-step lag in one
    channel changes σ by ≈ 1e-3)."""
    v, total, transient, h = 45.0, 10.0, 2.0, 0.0125
    path = tmp_path / "wind.csv"
    wind = bridge_example.wind_field(v, total, h, seed=5, path=path)
    br = bridge_example.Bridge()
    t, q, status = bridge_example.simulate(br, v, total, h, wind=wind, fmu_path=strip71)
    assert status == "ok"
    skip = int(round(transient / h))
    s = bridge_example.node_std(br, q, skip)
    rust = rust_master(TARGET, v, path, transient, strip71)
    for name, node in (("mid", bridge_example.MID), ("quarter", bridge_example.QUARTER)):
        for r, key in enumerate(["y", "z", "theta_half_b"]):
            assert rust[f"std_{key}_{name}"] == pytest.approx(s[node - 1, r], rel=1e-9, abs=0), f"{key} {name}"
    assert np.allclose(rust["modal_std"], q[skip:].std(axis=0), rtol=1e-9, atol=0)
    scale = np.abs(q).max(axis=0)
    assert np.all(np.abs(np.array(rust["q_final"]) - q[-1]) <= 1e-9 * scale)


class OneSection:
    """The section of iabse_2a_section.toml as a one-node "bridge" for the master: three unit
    modes y, z, θ with the configuration's frequencies, damping and masses (L = 1 m), the
    structure the library integrates itself in `aerodeck simulate --config`."""

    def __init__(self, cfg):
        s = cfg["structure"]
        self.phi = np.eye(3)[:, None, :]                            # (modes, nodes, 3)
        self.f = np.array([s["frequency"][k] for k in ("y", "z", "theta")])
        self.xi = np.array([s["damping_ratio"][k] for k in ("y", "z", "theta")])
        length = cfg["section"]["length"]
        self.m = np.array([s["mass"], s["mass"], s["inertia"]]) * length
        self.strip = np.array([length])
        self.chord, self.n_nodes, self.mode_ids = cfg["section"]["chord"], 1, [1, 2, 3]

    def motion(self, q):
        return np.einsum("mjr,m->jr", self.phi, q)

    def project(self, f):
        return np.einsum("mjr,jr->m", self.phi, f)


def test_cosimulation_of_one_section_is_the_library_run(cli, forces_fmu, tmp_path):
    """The master's coupling (one AeroDeckForces instance, explicit predictor–corrector at
    the communication step H) against the library's own monolithic run of the same section
    (`aerodeck simulate --config`, RK4 of structure + aero states at H/8, the wind samples
    interpolated linearly as the master's corrector takes the forces linear over a step): 30 s
    at 45 m/s from the static state in the midspan turbulence of the bridge. The
    co-simulation must converge to the library run: the rms difference at H = 12.5 ms under
    2·(ω_θ H)² = 1e-3 of the response's rms in z and θ, and at least halved at H/2 (measured
    4e-5, 8e-5 and a quarter of that at H/2: second order; holding the wind instead lags the
    response by half a sample, 5e-3, and does not shrink)."""
    import tomllib
    cfg = tomllib.loads(bridge_example.SECTION_CONFIG)
    v, total = 45.0, 30.0
    fine = 0.0125 / 2
    u, w = bridge_example.wind_field(v, total, fine, seed=3)
    node = bridge_example.MID - 1
    wind = tmp_path / "wind.csv"
    t_fine = np.arange(len(u)) * fine
    np.savetxt(wind, np.column_stack([t_fine, u[:, node], w[:, node]]), delimiter=",", header="time,u,w",
               comments="", fmt="%.17g")
    out = tmp_path / "lib"
    subprocess.run([cli, "simulate", "-q", "--config", str(bridge_example.SECTION_FILE), "--wind", str(wind),
                    "--duration", f"{total}", "--out", str(out), "--set", f"wind.mean_speed={v}",
                    "--set", f"run.dt={fine}", "--set", "run.substeps=4", "--set", "run.input_hold=false"],
                   check=True, capture_output=True)
    lib = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True, skip_header=1)  # after the units line
    sec = OneSection(cfg)
    errors = []
    for every in (2, 1):  # H = 12.5 ms, then 6.25 ms
        h = fine * every
        t, q, status = bridge_example.simulate(sec, v, total, h, wind=(u[::every, [node]], w[::every, [node]]),
                                               fmu_path=forces_fmu)
        assert status == "ok"
        ref = {k: lib[k][::every] - lib[k][0] for k in ("z", "theta")}
        assert len(ref["z"]) == len(t)
        errors.append([np.sqrt(np.mean((q[:, i] - ref[k]) ** 2)) / ref[k].std()
                       for i, k in ((1, "z"), (2, "theta"))])
    (ez, et), (ez2, et2) = errors
    # second-order coupling: relative error ≈ (ω_θ H)² = (2π·0.278 Hz·12.5 ms)² = 4.8e-4
    assert ez < 1e-3 and et < 1e-3, f"H = 12.5 ms: rms difference {ez:.2e} (z), {et:.2e} (θ) of the rms"
    assert ez2 <= 0.5 * ez and et2 <= 0.5 * et, f"H/2: {ez2:.2e}, {et2:.2e} against {ez:.2e}, {et:.2e}"


def test_buffeting_cosimulation_is_the_frequency_domain_within_its_standard_error(strip71):
    """FD = TD at one speed: the co-simulated σ of z at midspan and quarter span and of θ·B/2
    at midspan (60 s after 20 s at 45 m/s, seed 11, H = 12.5 ms) against the multimode
    frequency-domain σ of the same section model linearised (``--section``). The record's
    relative standard error is 1/(2√(B_e T)) with the FD statistical bandwidth B_e (Bendat &
    Piersol §8.2): 18-20 % for z (B_e ≈ 0.11-0.12 Hz), 29 % for θ (0.051 Hz); 3 SE per
    quantity, three quantities: P(false failure) < 1 %. The transient 20 s is 2.4 decay
    times 1/(ζω) = 1/B_e ≈ 8.5 s of the z modes; θ's build-up (variance as 1 − e^(−2t/25 s)) biases
    its σ low by ≈ 2 %. The FD's coherence of node pairs farther apart than 745/C (75 m for
    u, 115 m for w) was once lost, 4-19 % of σ_z mid at 15-60 m/s: ``tests/bridge.rs``
    checks the modal force spectrum pair by pair (README, IABSE 2a)."""
    v, duration, transient = 45.0, 60.0, 20.0
    fd = bridge_example.fd_buffeting([v], [], section=bridge_example.SECTION_FILE)["rows"][0]
    br = bridge_example.Bridge()
    row, _, _ = bridge_example.td_buffeting(br, v, duration, transient, 0.0125, 11, strip71, fd)
    for key, name, r in (("z", "mid", 1), ("z", "quarter", 1), ("theta_half_b", "mid", 2)):
        se = fd[f"std_{key}_{name}"] * 0.5 / math.sqrt(fd[f"bandwidth_{name}"][r] * duration)
        td = row[f"std_{key}_{name}"]
        assert abs(td - fd[f"std_{key}_{name}"]) < 3 * se, (
            f"σ_{key} {name}: co-simulation {td:.4f} m, frequency domain {fd[f'std_{key}_{name}']:.4f} m ± {se:.4f} m")
