"""fmpy tests of the strip FMU (AeroDeckStrip16: 16 sections in one instance): validation,
structured array naming with one value-reference block per channel, and equality with 16
AeroDeckSection instances driven by fmpy with the same inputs."""

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

N = 16
H = 0.01  # communication step [s]
CHANNELS = ["y", "z", "theta", "ydot", "zdot", "thetadot", "Fy", "Fz", "Ftheta", "alpha", "slow_angle"]


def test_validate_strip_fmu_finds_no_problem(strip_fmu):
    problems = validate_fmu(strip_fmu)
    assert problems == [], problems


def blocks(md):
    """{channel: [value references of channel[1..N]]} of a model description."""
    out = {}
    for v in md.modelVariables:
        out.setdefault(v.name.split("[")[0], []).append(v)
    return out


def test_channels_are_structured_contiguous_blocks(strip_fmu):
    md = read_model_description(strip_fmu)
    assert md.variableNamingConvention == "structured"
    by = blocks(md)
    for name in ["u", "w"] + CHANNELS + ["status"]:
        names = [v.name for v in by[name]]
        assert names == [f"{name}[{i}]" for i in range(1, N + 1)], names
        vrs = [v.valueReference for v in by[name]]
        assert vrs == list(range(vrs[0], vrs[0] + N)), name
    assert [v.name for v in by["V"]] == ["V"], "the mean speed is the deck's"


def instance(path, tmp, name):
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(tmp), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return md, fmu


def test_strip_equals_sections_driven_by_fmpy(strip_fmu, section_fmu, tmp_path):
    """Same inputs, same arithmetic (the batched engine runs the single section's): equal
    bit for bit, tolerance 0, every output of every section after every step."""
    md, strip = instance(strip_fmu, extract(strip_fmu, unzipdir=tmp_path / "strip"), "strip")
    by = blocks(md)
    inputs = [v.valueReference for name in ("u", "w") for v in by[name]]
    outputs = [v.valueReference for name in CHANNELS for v in by[name]]
    section_dir = extract(section_fmu, unzipdir=tmp_path / "section")
    sections = [instance(section_fmu, section_dir, f"section{i}") for i in range(N)]
    vr = {v.name: v.valueReference for v in sections[0][0].modelVariables}
    t, rng = 0.0, np.random.default_rng(19)
    for k in range(100):
        u, w = rng.normal(0.0, 0.5, N), rng.normal(0.0, 0.5, N)  # per-section gusts [m/s], seeded
        strip.setReal(inputs, np.concatenate([u, w]).tolist())
        strip.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        got = np.array(strip.getReal(outputs)).reshape(len(CHANNELS), N)
        for i, (_, fmu) in enumerate(sections):
            fmu.setReal([vr["u"], vr["w"]], [u[i], w[i]])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            expected = fmu.getReal([vr[c] for c in CHANNELS])
            assert got[:, i].tolist() == expected, f"step {k}, section {i + 1}"
        t += H
    assert np.ptp(got[CHANNELS.index("theta")]) > 0.0, "the sections respond differently"
    for fmu in [strip] + [f for _, f in sections]:
        fmu.terminate()
        fmu.freeInstance()
