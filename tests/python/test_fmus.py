"""fmpy tests of the two FMUs: validation, equality with the CLI under the same input-hold
rule, the zero-order-hold discretisation error against the continuous-wind CLI run,
variable communication steps and a diverging run."""

import csv
import math
import subprocess
import tomllib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2LastSuccessfulTime, fmi2Terminated
from fmpy import extract
from fmpy.validation import validate_fmu

CASE = "bb3t-c1-test1-3"
H = 0.01  # communication step [s] = CLI run.dt
INTERNAL = 1e-3  # FMU internal_step [s] = run.dt / run.substeps
DURATION = 5.0  # [s]: 11 periods of the 2.2 Hz gust (enough for the equality checks; the CLI runs the whole 80 s)
STATES = ["z", "theta", "zdot", "thetadot", "slow_angle"]


@pytest.mark.parametrize("which", ["section_fmu", "forces_fmu"])
def test_validate_fmu_finds_no_problem(which, request):
    problems = validate_fmu(request.getfixturevalue(which))
    assert problems == [], problems


def case_config(cli, tmp_path):
    subprocess.run([cli, "cases", "--export", str(tmp_path / "cases")], check=True, capture_output=True)
    with open(tmp_path / "cases" / f"{CASE}.toml", "rb") as f:
        return tomllib.load(f)


def gust(cfg, t):
    """w(t) of the case, evaluated as HarmonicGust::w does (same libm sin, same order)."""
    return sum(h["amplitude"] * math.sin(2.0 * math.pi * h["frequency"] * t + math.radians(h.get("phase_deg", 0.0)))
               for h in cfg["wind"]["harmonics"])


def run_cli(cli, tmp_path, name, *sets):
    out = tmp_path / name
    args = [cli, "simulate", "--case", CASE, "--duration", str(DURATION), "--out", str(out),
            "--set", f"run.dt={H}", "--set", f"run.substeps={round(H / INTERNAL)}"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    with open(out / "timeseries.csv") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def wind_input(cfg, n):
    t = np.array([k * H for k in range(n + 1)])
    signals = np.zeros(n + 1, dtype=[("time", np.float64), ("V", np.float64), ("u", np.float64), ("w", np.float64)])
    signals["time"] = t
    signals["V"] = cfg["wind"]["mean_speed"]
    signals["w"] = [gust(cfg, tk) for tk in t]
    return signals


def simulate_section(section_fmu, signals, **kwargs):
    return simulate_fmu(section_fmu, start_time=0.0, stop_time=DURATION, output_interval=H, input=signals,
                        start_values={"internal_step": INTERNAL, **kwargs.pop("start_values", {})},
                        output=STATES + ["Fz", "alpha", "status"], **kwargs)


def test_section_equals_cli_with_the_same_hold_rule(section_fmu, cli, tmp_path):
    cfg = case_config(cli, tmp_path)
    n = round(DURATION / H)
    fmu = simulate_section(section_fmu, wind_input(cfg, n))
    ref = run_cli(cli, tmp_path, "hold", "run.input_hold=true")
    assert len(fmu) == len(ref["time"]) == n + 1
    assert np.allclose(fmu["time"], ref["time"], rtol=0, atol=1e-9)
    # Same model, same held samples, same n = H/internal_step RK4 steps: the only difference
    # is the CLI's CSV printing with 11 significant digits (relative 5e-11), hence 1e-9
    # relative to the channel's range.
    for name in STATES:
        scale = np.max(np.abs(ref[name]))
        assert scale > 0, name
        err = np.max(np.abs(fmu[name] - ref[name])) / scale
        assert err < 1e-9, f"{name}: relative difference {err:.2e}"
    # the wind input is the CLI's: fmpy samples outputs after each step with the input held
    # from the step start, so direct-feedthrough outputs are compared one sample later
    assert np.allclose(np.array([gust(cfg, k * H) for k in range(n + 1)]), ref["w"], rtol=1e-9, atol=1e-12)
    assert np.all(fmu["status"] == 0)


def test_zero_order_hold_error_is_bounded(section_fmu, cli, tmp_path):
    """Against the continuous-wind CLI run. Holding a harmonic input over H equals delaying
    it by H/2 (plus an amplitude factor sinc(wH/2) = 1 - 1.2e-3 at 2.2 Hz and a ripple near
    1/H = 100 Hz that the 2 Hz structure filters out), so the response is delayed by about
    H/2: |theta_zoh - theta| <= (H/2) max|thetadot| to first order. 1.5x margin for the
    second-order terms; and the difference must be there (at least 30 % of the bound)."""
    cfg = case_config(cli, tmp_path)
    n = round(DURATION / H)
    fmu = simulate_section(section_fmu, wind_input(cfg, n))
    ref = run_cli(cli, tmp_path, "continuous")
    for name, rate in [("theta", "thetadot"), ("z", "zdot")]:
        bound = 0.5 * H * np.max(np.abs(ref[rate]))
        diff = np.max(np.abs(fmu[name] - ref[name]))
        assert diff <= 1.5 * bound, f"{name}: {diff:.3e} > 1.5 x {bound:.3e}"
        assert diff >= 0.3 * bound, f"{name}: {diff:.3e} is suspiciously small against {bound:.3e}"


def slave(path, name, tmp_path):
    """An instantiated FMU2Slave, unpacked under pytest's tmp_path (which pytest prunes),
    not in a fresh system temp dir that nobody removes."""
    md = read_model_description(path)
    unzipdir = extract(path, unzipdir=str(tmp_path / name))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vrs


def test_variable_communication_steps(section_fmu, tmp_path):
    """With constant inputs the model is autonomous, so steps that are whole multiples of
    internal_step give the same RK4 sequence whatever their grouping: a 0.02 s step equals
    two 0.01 s steps up to the rounding of h = H/n (1e-12 relative)."""
    def run(steps):
        fmu, vr = slave(section_fmu, f"variable-{len(steps)}", tmp_path)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setReal([vr["w"], vr["u"]], [0.3, 0.5])
        t, out = 0.0, {}
        for h in steps:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            out[round(t, 9)] = fmu.getReal([vr["theta"], vr["z"]])
        fmu.terminate()
        fmu.freeInstance()
        return out

    uniform = run([0.01] * 200)
    variable = run([0.01, 0.005, 0.005, 0.02, 0.003, 0.007, 0.05] * 20)
    common = sorted(set(uniform) & set(variable))
    assert len(common) >= 40
    for t in common:
        assert np.allclose(variable[t], uniform[t], rtol=1e-12, atol=1e-15), t


def test_diverging_case_discards_with_last_successful_time(section_fmu, tmp_path):
    """bb3t configuration 2 (Table 2.5) at V = 17 m/s: above its flutter speed (14.9 m/s with the
    calibrated reconstructed data), below torsional divergence. The flutter grows into a limit
    cycle of |θ| ≈ 0.5 rad (the RMs at high angles are stabilising), so the run is declared
    diverging at 0.3 rad."""
    config2 = {"f_z": 1.37, "f_theta": 2.08, "zeta_z": 0.0058, "zeta_theta": 0.0039, "V": 17.0,
               "divergence_angle": 0.3}
    fmu, vr = slave(section_fmu, "flutter", tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr[k] for k in config2], list(config2.values()))
    # the gust is on from the start, as simulate_fmu applies its input before initialisation
    # (the auxiliary states start in steady state for the initial inputs), and off after the
    # first step: the perturbation the flutter grows from (a steady start alone would only
    # grow from round-off)
    fmu.setReal([vr["w"]], [0.5])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t, k = 0.0, 0
    with pytest.raises(FMICallException) as failure:
        while t < 300.0:
            if k == 1:
                fmu.setReal([vr["w"]], [0.0])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            t, k = t + H, k + 1
    assert failure.value.status == fmi2Discard
    assert fmu.getBooleanStatus(fmi2Terminated)
    assert fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(t, abs=1e-9)
    assert fmu.getInteger([vr["status"]]) == [1]
    theta, fz = fmu.getReal([vr["theta"], vr["Fz"]])
    assert math.isfinite(theta) and math.isfinite(fz) and abs(theta) <= 0.3
    fmu.terminate()
    fmu.freeInstance()

    # simulate_fmu stops cleanly at the last successful time
    gust_step = np.array([(0.0, 17.0, 0.0, 0.5), (H, 17.0, 0.0, 0.0), (300.0, 17.0, 0.0, 0.0)],
                         dtype=[("time", np.float64), ("V", np.float64), ("u", np.float64), ("w", np.float64)])
    result = simulate_fmu(section_fmu, stop_time=300.0, output_interval=H, start_values=config2, input=gust_step,
                          output=["theta", "status"])
    assert result["time"][-1] == pytest.approx(t, abs=1e-9)
    assert np.all(np.isfinite(result["theta"]))
