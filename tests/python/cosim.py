"""A two-FMU co-simulation master written with FMPy's FMU2Slave API.

The same scheme as `ghv run` (README, "Master scheme"): fixed-step Jacobi. At each
communication point t_k = k h both FMUs' outputs are read and recorded as row k, every input
is set from the other FMU's outputs (connections by name, interfaces §2), then both FMUs step
from t_k over h. A run stops early, as `ghv run` does, when the plant refuses a step
(fmi2Discard/fmi2Error) or |α_r| exceeds 10°.
"""

import math
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

# Plant output -> controller input; controller output -> plant input (interfaces §2).
PLANT_TO_CONTROLLER = [("V", "V"), ("gamma", "gamma"), ("h", "h"), ("alpha", "alpha"), ("q", "q")]
CONTROLLER_TO_PLANT = [("throttle_cmd", "throttle"), ("elevon_cmd", "elevon")]
ALPHA_LIMIT_RAD = math.radians(10.0)
METHODS = {"M1": 1, "M2": 2, "M2b": 3}


class Slave:
    """One FMU instance with its variables by name."""

    def __init__(self, path, name):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output"]

    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, name, value):
        var = self.vars[name]
        if var.type == "Real":
            self.fmu.setReal([var.valueReference], [float(value)])
        elif var.type == "Integer":
            self.fmu.setInteger([var.valueReference], [int(value)])
        elif var.type == "Boolean":
            self.fmu.setBoolean([var.valueReference], [bool(value)])
        else:
            raise TypeError(f"{name}: unsupported type {var.type}")

    def read_outputs(self):
        """Every output's value, in XML order."""
        values = {}
        reals = [v for v in self.outputs if v.type == "Real"]
        ints = [v for v in self.outputs if v.type == "Integer"]
        bools = [v for v in self.outputs if v.type == "Boolean"]
        if reals:
            values.update(zip((v.name for v in reals), self.fmu.getReal([v.valueReference for v in reals])))
        if ints:
            values.update(zip((v.name for v in ints), map(float, self.fmu.getInteger([v.valueReference for v in ints]))))
        if bools:
            values.update(zip((v.name for v in bools), map(float, self.fmu.getBoolean([v.valueReference for v in bools]))))
        return [values[v.name] for v in self.outputs]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def run_case(plant_path, controller_path, method="M1", dv=300.0, dh=3660.0, t_end=400.0, step=0.01):
    """Fly the tracking case; returns (columns, rows as an (N, ncol) array, lost_control or None)."""
    plant = Slave(plant_path, "plant")
    ctrl = Slave(controller_path, "controller")
    try:
        for s in (plant, ctrl):
            s.fmu.instantiate()
            s.fmu.setupExperiment(startTime=0.0)
        ctrl.set("method", METHODS[method])
        for s in (plant, ctrl):
            s.fmu.enterInitializationMode()
        # The trim point: the plant's outputs once initialised (it starts at its own trim).
        plant.fmu.exitInitializationMode()
        v0, h0 = plant.fmu.getReal([plant.vr("V"), plant.vr("h")])
        ctrl.set("V_ref", v0 + dv)
        ctrl.set("h_ref", h0 + dh)
        ctrl.fmu.exitInitializationMode()

        columns = ["t"] + [v.name for v in plant.outputs] + [v.name for v in ctrl.outputs]
        n_steps = int(round(t_end / step))
        rows = []
        lost = None
        alpha_col = columns.index("alpha")
        for k in range(n_steps + 1):
            t = k * step
            p_out = plant.read_outputs()
            c_out = ctrl.read_outputs()
            row = [t] + p_out + c_out
            rows.append(row)
            if abs(row[alpha_col]) > ALPHA_LIMIT_RAD:
                lost = f"|alpha| exceeded 10 deg at t = {t}"
                break
            if k == n_steps:
                break
            p = dict(zip((v.name for v in plant.outputs), p_out))
            c = dict(zip((v.name for v in ctrl.outputs), c_out))
            for src, dst in PLANT_TO_CONTROLLER:
                ctrl.set(dst, p[src])
            for src, dst in CONTROLLER_TO_PLANT:
                plant.set(dst, c[src])
            try:
                plant.fmu.doStep(t, step)
            except FMICallException as e:
                lost = f"plant refused the step at t = {t}: {e}"
                break
            ctrl.fmu.doStep(t, step)
        return columns, np.array(rows), lost
    finally:
        plant.close()
        ctrl.close()
