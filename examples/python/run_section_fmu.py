"""Simulate the deck section FMU with fmpy: BB3T configuration 1 at V = 6 m/s in a 2.2 Hz
vertical gust, then print the response.

    cargo run --release -p fmu-build          # writes target/fmu/AeroDeckSection.fmu
    .venv/bin/python examples/python/run_section_fmu.py
"""

import numpy as np
from fmpy import simulate_fmu

fmu = "target/fmu/AeroDeckSection.fmu"

# wind input: time [s], u [m/s], w [m/s], held over each communication step
t = np.arange(0.0, 10.0 + 1e-9, 0.01)
wind = np.zeros(len(t), dtype=[("time", np.float64), ("V", np.float64), ("u", np.float64), ("w", np.float64)])
wind["time"] = t
wind["V"] = 6.0
wind["w"] = 0.1 * np.sin(2 * np.pi * 2.2 * t)

result = simulate_fmu(
    fmu,
    stop_time=10.0,
    output_interval=0.01,                  # communication step H [s]
    input=wind,
    start_values={"internal_step": 1e-3, "rm_self_excited": True},
    output=["z", "theta", "Fz", "Ftheta", "alpha", "status"],
)

theta_deg = np.degrees(result["theta"])
print(f"theta {theta_deg.min():.3f} .. {theta_deg.max():.3f} deg, "
      f"z std {1e3 * result['z'].std():.3f} mm, status {result['status'][-1]}")
