"""IABSE 2a bridge: paired co-simulations in the same wind (one seed) at several mean deck
angles and turbulence scales, so differences between them carry almost none of the
sampling error of one record. σ(full)/σ(half turbulence) is 2 for a linear deck; the change
of σ between angles is the effect of the static coefficients' curvature (README, IABSE 2a,
the nonlinear case).

    .venv/bin/python examples/python/iabse_2a_paired.py --section examples/python/iabse_2a_section_bb3t.toml \\
        --speed 45 --angles 0,1.5
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import iabse_2a_bridge as b  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--section", type=Path, default=b.SECTION_FILE, help="section configuration (TOML)")
    p.add_argument("--speed", type=float, default=45.0, help="mean speed [m/s]")
    p.add_argument("--angles", default="0,1.5", help="mean deck angles θ0 [deg]")
    p.add_argument("--scales", default="1,0.5", help="turbulence scales [-] applied to the same wind")
    p.add_argument("--duration", type=float, default=60.0, help="record after the transient [s]")
    p.add_argument("--transient", type=float, default=20.0, help="discarded start [s]")
    p.add_argument("--step", type=float, default=0.0125, help="communication step H [s]")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    b.SECTION_CONFIG = a.section.read_text()
    bridge = b.Bridge()
    total = a.transient + a.duration
    u, w = b.wind_field(a.speed, total, a.step, a.seed)
    skip = int(round(a.transient / a.step))
    rows = []
    for angle in [float(x) for x in a.angles.split(",") if x]:
        for scale in [float(x) for x in a.scales.split(",") if x]:
            t0 = time.time()
            _, q, status = b.simulate(bridge, a.speed, total, a.step, wind=(scale * u, scale * w),
                                      angle=math.radians(angle))
            if status != "ok":
                sys.exit(f"θ0 = {angle}°, scale {scale}: {status}")
            s = b.node_std(bridge, q, skip)
            row = {"angle_deg": angle, "scale": scale}
            for name, node in (("mid", b.MID), ("quarter", b.QUARTER)):
                for r, key in enumerate(["y", "z", "theta_half_b"]):
                    row[f"std_{key}_{name}"] = float(s[node - 1, r])
            rows.append(row)
            print(f"θ0 = {angle:g}°, turbulence × {scale:g}: mid σ_y, σ_z, σ_θB/2 = {s[b.MID - 1, 0]:.4f}, "
                  f"{s[b.MID - 1, 1]:.4f}, {s[b.MID - 1, 2]:.4f} m ({time.time() - t0:.0f} s)", file=sys.stderr)
    print(json.dumps({"speed": a.speed, "seed": a.seed, "duration_s": a.duration, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
