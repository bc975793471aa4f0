"""The FMPy side of scripts/bench-master: the FMPy suite's own loop (tests/python/cosim.py,
CoSimulation.advance) over two lag FMUs connected y -> u both ways, and over the paper case.

Prints `fmpy_master_us_per_step <median>` and `fmpy_paper_m1_s <wall>`.
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "python"))
import cosim  # noqa: E402

STEPS = 100_000
REPEATS = 5
STEP_S = 0.01


def lag_pair(lag_fmu):
    """A CoSimulation whose 'plant' and 'controller' are two lags, y of each into u of the
    other, started at rest: advance() then runs the suite's stepping loop unchanged."""
    sim = cosim.CoSimulation.__new__(cosim.CoSimulation)
    sim.t_end, sim.step = STEPS * STEP_S, STEP_S
    sim.n, sim.t = cosim.time_grid(sim.t_end, STEP_S)
    sim.plant = cosim.Slave(lag_fmu, "a")
    sim.controller = cosim.Slave(lag_fmu, "b")
    sim.columns = ["t", "y", "b.y"]
    sim.rows = np.full((sim.n + 1, 3), np.nan)
    sim._p, sim._c = slice(1, 2), slice(2, 3)
    # The loop checks |alpha| on this connected value (the one y -> u of 'plant' to
    # 'controller'); the lags stay at rest, far inside the limit.
    sim._alpha = 0
    sim._to_controller = cosim.Link(sim.plant, sim.controller, [("y", "u")])
    sim._to_plant = cosim.Link(sim.controller, sim.plant, [("y", "u")])
    sim.k, sim.lost_control, sim.wall_s = 0, None, 0.0
    for s in (sim.plant, sim.controller):
        s.fmu.instantiate()
        s.fmu.setupExperiment(startTime=0.0, stopTime=sim.t_end)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
    sim.rows[0] = 0.0
    return sim


def main(lag_fmu, plant_fmu, controller_fmu):
    per_step = []
    for _ in range(REPEATS):
        with lag_pair(lag_fmu) as sim:
            started = time.perf_counter()
            assert sim.advance(), sim.lost_control
            per_step.append((time.perf_counter() - started) / sim.n)
    print(f"fmpy_master_us_per_step {statistics.median(per_step) * 1e6:.4f}")
    sim = cosim.fly(plant_fmu, controller_fmu, method="M1")
    assert sim.lost_control is None, sim.lost_control
    print(f"fmpy_paper_m1_s {sim.wall_s:.3f}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
