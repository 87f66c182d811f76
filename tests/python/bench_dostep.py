"""Median wall time of fmi2DoStep of AeroDeckSection.fmu from fmpy: 10 ms communication
step, 1 ms internal step, V = 6 m/s with a small gust set before each step (the cost does not
depend on the amplitude; a stable case keeps the run going).

    .venv/bin/python tests/python/bench_dostep.py [path/to/AeroDeckSection.fmu]
"""

import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy import extract

ROOT = Path(__file__).resolve().parents[2]


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "fmu" / "AeroDeckSection.fmu")
    with tempfile.TemporaryDirectory(prefix="aerodeck-bench-") as unzipdir:
        run(path, unzipdir)


def run(path, unzipdir):
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=unzipdir), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["internal_step"], vr["V"]], [1e-3, 6.0])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    h, t, samples = 0.01, 0.0, []
    for k in range(6000):
        fmu.setReal([vr["w"]], [0.05 * math.sin(2 * math.pi * 0.5 * t)])
        start = time.perf_counter_ns()
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        samples.append(time.perf_counter_ns() - start)
        t += h
    fmu.terminate()
    fmu.freeInstance()
    samples = samples[1000:]  # warm-up
    print(f"fmpy fmi2DoStep (H = 10 ms, internal 1 ms): median {statistics.median(samples) / 1e3:.1f} us "
          f"over {len(samples)} steps (p10 {statistics.quantiles(samples, n=10)[0] / 1e3:.1f} us, "
          f"p90 {statistics.quantiles(samples, n=10)[-1] / 1e3:.1f} us)")


if __name__ == "__main__":
    main()
