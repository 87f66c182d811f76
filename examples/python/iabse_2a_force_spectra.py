"""IABSE 2a: buffeting forces of the FIXED deck (motion held at zero) by co-simulation against
the frequency domain's force spectra: generalised modal force PSDs S_Qn(f), the point force
PSD at one node and the coherence of the forces of two nodes.

    .venv/bin/python examples/python/iabse_2a_force_spectra.py --speed 60 --duration 800 [--seed 1]

Time domain: the ``AeroDeckForcesStrip71`` sections of ``iabse_2a_bridge.py`` with y = z = θ = 0
and their rates, in the admittance-filtered wind of ``aerodeck bridge wind --admittance``;
forces F_j(t) (strip lengths L_j) and Q_n(t) = Σ_j φ_n(j)·F_j; Welch PSDs (Hann, 50 % overlap).
Frequency domain (the model of ``bridge::buffeting``, summed here independently over node pairs
as in tests/bridge.rs): S_Q(f) = χ(f)² Σ_c S_c(f) P_c Coh_c P_cᵀ
with P_c[n, j] = L_j Σ_r φ_n(j)_r a_rc, a_rc = ∂F_r/∂g_c [N/m per m/s] the sections' own gust
derivatives (central differences on the FMU about the mean state), Coh Davenport's.
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from iabse_2a_bridge import FORCES_STRIP, Bridge, StripSections, internal_step_for, wind_field  # noqa: E402

WIND = Path(__file__).resolve().parents[2] / "data" / "iabse-2a" / "wind.toml"


def von_karman(f, sigma, length, v, component):
    fr = f * length / v
    if component == 0:
        return sigma ** 2 * 4 * (length / v) / (1 + 70.8 * fr ** 2) ** (5 / 6)
    return sigma ** 2 * 4 * (length / v) * (1 + 755.2 * fr ** 2) / (1 + 283.2 * fr ** 2) ** (11 / 6)


def davenport(f, b, v):
    x = 7 * f * b / v
    return np.where(x > 1e-8, 2 * (x - 1 + np.exp(-x)) / np.maximum(x, 1e-300) ** 2, 1.0)


def gust_derivatives(secs, n, v):
    """a[r, c] = ∂F_r/∂g_c [N/m per m/s] of the sections at rest (central differences, g = ±1e-4 V)."""
    a = np.zeros((3, 2))
    for c in range(2):
        rows = np.zeros((n, 11))
        rows[:, c] = 1e-4 * v
        secs.set_inputs(rows)
        fp = secs.forces() / secs.strips
        rows[:, c] = -1e-4 * v
        secs.set_inputs(rows)
        fm = secs.forces() / secs.strips
        a[:, c] = (fp[0] - fm[0]) / (2e-4 * v)
    return a


def fixed_deck_forces(bridge, v, duration, h, seed, linear=None):
    """Nodal forces (steps, nodes, 3) [N, N, N m] of the fixed deck in the wind of `seed`, and a.
    With `linear` (a) the forces are L_j·a·(u, w)_j instead of the FMU's."""
    u, w = wind_field(v, duration, h, seed)
    n = bridge.n_nodes
    if linear is not None:
        g = np.stack([u[:-1], w[:-1]], axis=-1)
        return np.einsum("rc,kjc,j->kjr", linear, g, bridge.strip), linear, (u[:-1], w[:-1])
    secs = StripSections(FORCES_STRIP, bridge.strip, v, internal_step_for(v))
    a = gust_derivatives(secs, n, v)
    rows = np.zeros((n, 11))
    secs.set_inputs(rows)
    secs.exit_init()
    steps = len(u) - 1
    f = np.empty((steps, n, 3))
    for k in range(steps):
        rows[:, 0], rows[:, 1] = u[k], w[k]
        secs.set_inputs(rows)
        f[k] = secs.forces()
        secs.do_step(k * h, h)
    secs.free()
    return f, a, (u[:steps], w[:steps])


def welch(x, y, h, seg):
    """One-sided Welch cross-spectrum (Hann, 50 % overlap) of the columns of x, y: (f, S, segments)."""
    win = np.hanning(seg)[:, None]
    starts = range(0, len(x) - seg + 1, seg // 2)
    acc = 0
    for s in starts:
        fx = np.fft.rfft((x[s:s + seg] - x[s:s + seg].mean(axis=0)) * win, axis=0)
        fy = np.fft.rfft((y[s:s + seg] - y[s:s + seg].mean(axis=0)) * win, axis=0)
        acc = acc + fx * np.conj(fy)
    return np.fft.rfftfreq(seg, h), 2 * h * acc / len(starts) / (win ** 2).sum(), len(starts)


def fd_force_spectra(bridge, a, v, f, nodes=()):
    """Frequency-domain S_Qn(f) (modes diagonal) and, for `nodes` (i, j) 0-based, the point
    force PSD of F_z at i, F_z at j and their cross-spectrum [per metre of strip]."""
    import tomllib
    wt = tomllib.loads(WIND.read_text())
    tu, co = wt["turbulence"], wt["coherence"]
    sig = (tu["I_u"] * v, tu["I_w"] * v)
    lengths = (tu["L_u"], tu["L_w"])
    decay = ((co["C_uy"], co["C_uz"]), (co["C_wy"], co["C_wz"]))
    dx = bridge.x[:, None] - bridge.x[None, :]
    dz = bridge.z[:, None] - bridge.z[None, :]
    chi2 = davenport(f, bridge.chord, v) ** 2
    sq = np.zeros((len(f), len(bridge.f)))
    point = np.zeros((len(f), 3))
    for c in range(2):
        dist = np.hypot(decay[c][0] * dx, decay[c][1] * dz)
        p = np.einsum("j,mjr,r->mj", bridge.strip, bridge.phi, a[:, c])       # (modes, nodes)
        spec = von_karman(f, sig[c], lengths[c], v, c) * chi2
        for k, fk in enumerate(f):
            coh = np.exp(-fk * dist / v)
            sq[k] += spec[k] * np.einsum("mi,ij,mj->m", p, coh, p)
            if nodes:
                i, j = nodes
                point[k] += spec[k] * a[1, c] ** 2 * np.array([1.0, 1.0, coh[i, j]])
    return sq, point


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--speed", type=float, default=60.0)
    p.add_argument("--duration", type=float, default=800.0, help="record [s]")
    p.add_argument("--step", type=float, default=0.0125, help="communication step [s]")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--segment", type=float, default=80.0, help="Welch segment [s]")
    p.add_argument("--pair", default="36,37", help="two nodes for the force coherence")
    p.add_argument("--json", help="write the band table here")
    p.add_argument("--linear", action="store_true",
                   help="forces L_j·a·(u, w) with the FMU's gust derivatives a, not the FMU run (long records)")
    a = p.parse_args(argv)
    bridge = Bridge()
    v, h = a.speed, a.step
    lin = None
    if a.linear:
        secs = StripSections(FORCES_STRIP, bridge.strip, v, internal_step_for(v))
        lin = gust_derivatives(secs, bridge.n_nodes, v)
        secs.free()
    forces, deriv, (u, w) = fixed_deck_forces(bridge, v, a.duration, h, a.seed, lin)
    if not a.linear:
        g = np.stack([u, w], axis=-1)
        fl = np.einsum("rc,kjc,j->kjr", deriv, g, bridge.strip)
        fc = forces - forces.mean(axis=0)
        res = np.sqrt(((fc - fl) ** 2).mean(axis=(0, 1)) / (fl ** 2).mean(axis=(0, 1)))
        print(f"FMU forces against L·a·g: relative rms residual (y, z, θ) {res}")
    c = bridge.chord
    print(f"gust derivatives a_rc [N/m per m/s] (rows y, z, θ; columns u, w):\n{deriv}")
    print("  per ½ρVB s_r:", (deriv / (0.5 * 1.22 * v * c * np.array([[1], [1], [c]]))).round(4).tolist())
    q = np.einsum("mjr,kjr->km", bridge.phi, forces)
    seg = int(round(a.segment / h))
    f, s_td, nseg = welch(q, q, h, seg)
    s_td = s_td.real
    i, j = (int(n) - 1 for n in a.pair.split(","))
    fz = forces[:, [i, j], 1] / bridge.strip[[i, j]]
    _, s_pt, _ = welch(fz[:, [0, 0, 1]], fz[:, [0, 1, 1]], h, seg)
    sel = (f > 0) & (f <= 0.5)
    s_fd, pt_fd = fd_force_spectra(bridge, deriv, v, f[sel], (i, j))
    # relative SE of a band mean ≈ 1/√(K·bins/2) for K segments (50 % overlap, Hann: neighbouring
    # bins and segments correlate, so K·bins/2 is a conservative count of independent averages)
    edges = [0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.15, 0.2, 0.3, 0.5]
    fs = f[sel]
    out = {"V": v, "duration_s": a.duration, "seed": a.seed, "segments": nseg, "bands": []}
    print(f"V = {v:g} m/s, {a.duration:g} s, seed {a.seed}, {nseg} segments of {a.segment:g} s")
    print(f"band [Hz]  | TD/FD of S_Q, vertical modes 2 3 5 6 7 10 12 | F_z node {i + 1} | coh {i + 1}-{j + 1} TD FD | bins")
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = (fs > lo) & (fs <= hi)
        if not b.any():
            continue
        ratio = [float(s_td[sel][b, m].mean() / s_fd[b, m].mean()) for m in range(len(bridge.f))]
        pt = float(s_pt[sel][b, 0].real.mean() / pt_fd[b, 0].mean())
        coh_td = float(s_pt[sel][b, 1].real.mean() / math.sqrt(s_pt[sel][b, 0].real.mean() * s_pt[sel][b, 2].real.mean()))
        coh_fd = float(pt_fd[b, 2].mean() / pt_fd[b, 0].mean())
        se = 1 / math.sqrt(nseg * b.sum() / 2)
        vert = [ratio[m - 1] for m in (2, 3, 5, 6, 7, 10, 12)]
        print(f"{lo:4.2f}-{hi:4.2f} | " + " ".join(f"{r:5.2f}" for r in vert)
              + f" | {pt:5.2f} | {coh_td:5.2f} {coh_fd:5.2f} | {b.sum()} (SE {se:.2f})")
        out["bands"].append({"band_hz": [lo, hi], "ratio_modal": ratio, "ratio_point_fz": pt,
                             "coherence_td": coh_td, "coherence_fd": coh_fd, "relative_se": se})
    out["gust_derivatives"] = deriv.tolist()
    out["sigma_w_td"] = w.std(axis=0).tolist()[:3]
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
