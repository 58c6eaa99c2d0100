"""Speed of the virtual shaker tests on the assembled car (issue 4, item 7).

Prints JSON lines: the bare mj_step cost, the linearised FRF, a stepped sine of 596 lines
(0.5-60 Hz, 0.1 Hz apart, ideal hub actuator) and a multisine at 0.1 Hz resolution, with the
steps each simulated and its floor (steps x bare step cost).

    python benchmarks/frf_speed.py [--lines 596]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import mujoco
import numpy as np

import rig
from rig.excitation import Multisine, SteppedSine
from rig.runner import multisine, stepped_sine

OUTPUTS = ["hub:z", "sprung:z"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=596)
    args = parser.parse_args(argv)
    m = rig.build("assembled", excitation="virtual", friction=False)
    d = rig.settled_data(m)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    step_s = (time.perf_counter() - t0) / n
    print(json.dumps({"bare_mj_step_us": round(step_s * 1e6, 2), "cores": os.cpu_count()}), flush=True)

    f = 0.5 + 0.1 * np.arange(args.lines)
    t0 = time.perf_counter()
    rig.linear_frf(m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=f, quantity="accelerance")
    print(json.dumps({"linear_s": round(time.perf_counter() - t0, 3), "lines": f.size}), flush=True)

    # Warm start (each line begins on the linear steady state): two settle cycles suffice.
    exc = SteppedSine(f_min=0.5, f_max=0.5 + 0.1 * (args.lines - 1), df=0.1, level_n=0.05, settle_cycles=2, settle_s=0.0)
    steps = sum(exc.line(fk, m.opt.timestep)[0].size for fk in exc.frequency_hz)
    t0 = time.perf_counter()
    stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS)
    dt_ss = time.perf_counter() - t0
    print(json.dumps({"stepped_sine_s": round(dt_ss, 2), "stepped_sine_steps": steps,
                      "floor_s": round(steps * step_s, 2), "target_s": 60}), flush=True)

    ms = Multisine(f_min=0.5, f_max=60.0, resolution_hz=0.1, level_n=0.05)
    settle, measure = 1, 2
    ms_steps = (settle + measure) * int(round(ms.period_s / m.opt.timestep))
    t0 = time.perf_counter()
    multisine(m, ms, input="hub:z", outputs=OUTPUTS, settle_periods=settle, measure_periods=measure)
    dt_ms = time.perf_counter() - t0
    print(json.dumps({"multisine_s": round(dt_ms, 2), "multisine_steps": ms_steps,
                      "floor_s": round(ms_steps * step_s, 2), "ratio_to_floor": round(dt_ms / (ms_steps * step_s), 2),
                      "target_ratio": 3}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
