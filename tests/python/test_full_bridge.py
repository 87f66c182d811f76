"""Full-bridge co-simulation (examples/python/full_bridge_coupling.py) at reduced cost:
10 AeroDeckForces instances on a 40 m modal span (2 vertical + 2 torsional modes; the
midpoint sums of the sine modes are exact for any N above the mode number, so the coupled
modal equations are the generalised section's with 10 segments as with 20), 10 s records,
H = 1 ms, a coarse bracket bisected to 0.5 %. The coupled flutter speed must agree
within 2 % with the section-level flutter speed of the generalised section (``aerodeck
flutter --case bb3t-c2-test2-1``, ≈ 15.07 m/s with the calibrated reconstructed bb3t data).

Slow (≈ 1-3 min on 2 cores): marked ``slow``; deselect with ``-m "not slow"``.
"""

import importlib.util
import sys

import numpy as np
import pytest

from conftest import ROOT

spec = importlib.util.spec_from_file_location("full_bridge_coupling", ROOT / "examples" / "python" / "full_bridge_coupling.py")
fbc = importlib.util.module_from_spec(spec)
sys.modules["full_bridge_coupling"] = fbc
spec.loader.exec_module(fbc)

pytestmark = pytest.mark.slow


def test_modal_projection_is_the_generalised_section():
    """Midpoint sums: Σ L φ_n φ_m = ℓ/2 δ_nm, so M_n = m ℓ/2 and the modes decouple."""
    bridge = fbc.Bridge(n_segments=20, n_modes=3)
    phi = bridge.shapes()
    gram = bridge.seg_length * phi @ phi.T
    assert np.allclose(gram, 0.5 * bridge.span * np.eye(3), atol=1e-12)
    for kind, n, f, zeta, m in bridge.modes():
        mu = bridge.mass if kind == "z" else bridge.inertia
        assert m == pytest.approx(0.5 * mu * bridge.span, rel=1e-12)


def test_zoh_oscillator_is_exact():
    f, zeta, m, h = 2.08, 0.0039, 51.8, 5e-3
    phi, gamma = fbc.zoh_oscillator(f, zeta, m, h)
    w = 2 * np.pi * f
    wd = w * np.sqrt(1 - zeta ** 2)
    x = np.array([1.0, 0.0])
    for _ in range(200):
        x = phi @ x
    t = 200 * h
    exact = np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    assert x[0] == pytest.approx(exact, rel=1e-9)
    # a held force gives the static deflection Q/K in the limit: the fixed point of
    # x = Φx + Γ·1, x = (I − Φ)⁻¹Γ, exactly (the limit of the iteration)
    x = np.linalg.solve(np.eye(2) - phi, gamma * 1.0)
    assert x[0] == pytest.approx(1.0 / (m * w * w), rel=1e-9)
    assert abs(x[1]) < 1e-9 / (m * w)


@pytest.fixture(scope="module")
def section(cli):
    """`aerodeck flutter` of the generalised section of the 2-mode span (once per module)."""
    return fbc.section_flutter(cli=cli, sets=fbc.section_sets(fbc.Bridge(n_segments=10, n_modes=2)))


def test_full_bridge_flutter_agrees_with_the_section(forces_fmu, section):
    bridge = fbc.Bridge(n_segments=10, n_modes=2)
    ref = section["flutter_speed"]
    vf, runs, (lo, hi) = fbc.find_flutter(bridge, [0.95 * ref, 1.05 * ref], tol=0.005, duration=10.0, h=1e-3,
                                          fmu_path=forces_fmu)
    assert (hi[0] - lo[0]) / vf <= 0.005 + 1e-12
    assert lo[1] < 0 < hi[1]
    assert abs(vf - ref) / ref < 0.02, f"coupled {vf:.4f} m/s against the section's {ref:.4f} m/s"
    # the first torsional mode is the one that flutters, near the section's flutter frequency
    assert runs[hi[0]].frequency == pytest.approx(section["flutter_frequency"], rel=0.03)


def test_growth_above_flutter_is_smooth(forces_fmu, section):
    """2 % above the flutter speed the coupled run grows as flutter does: no numerical blow-up
    (an instability of the coupling or the RM states grows orders of magnitude faster than
    flutter, so a last-third growth rate under twice the first third's tells them apart;
    the QSTC nonlinearity only lowers it as the amplitude grows), and z oscillates about the
    static deflection: over 5–35 s (≈ 49 cycles at 1.64 Hz) a partial cycle moves the mean of
    a zero-mean oscillation by under 1 % of its amplitude, so 10 % of the rms is a wide bound."""
    bridge = fbc.Bridge(n_segments=10, n_modes=2)
    ref = section["flutter_speed"]
    rec = fbc.simulate(bridge, round(1.02 * ref, 3), duration=39.0, h=1e-3, fmu_path=forces_fmu)
    assert rec.info["status"] == "ok"
    thirds = [(3.0, 15.0), (15.0, 27.0), (27.0, 39.0)]
    sigma = []
    for a, b in thirds:
        m = (rec.t >= a) & (rec.t < b)
        sigma.append(fbc.growth_rate(rec.t[m] - a, rec.qt[m, 0], skip=0.0)[0])
    assert sigma[0] > 0 and sigma[-1] > 0, f"growth rates {sigma} 1/s: the run must grow above flutter"
    assert sigma[-1] < 2 * sigma[0], f"growth rates {sigma} 1/s over {thirds} s: the growth accelerates"
    m = (rec.t >= 5.0) & (rec.t < 35.0)
    z = rec.qz[m, 0]
    assert abs(z.mean()) < 0.1 * z.std(), f"mid-span z mean {z.mean():.2e} m, rms {z.std():.2e} m about the static deflection"
