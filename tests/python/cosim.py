"""A two-FMU co-simulation master written with FMPy's FMU2Slave API: the reference that `ghv run`
is checked against, so it follows the same scheme call for call (harness README, "Master
scheme"; harness/src/run.rs):

- the grid t_k = k h, k = 0…n, n = ⌈t_end/h − 1e-9⌉, the last point clipped to t_end, each
  step from t_k over t_{k+1} − t_k (not h: the difference is rounded the same way in both);
- the plant gets its flight condition V0, h0 and is initialised first; in its Initialization
  Mode its trim values are read (TRIM_RENAMED and every calculated parameter named like a
  controller parameter: A0_ij, B0_ij), and its connected outputs at t = 0 are the trim; the
  controller gets those trim values, then `method`, before initialisation, `V_ref` = trim V +
  dv and `h_ref` = trim h + dh and the plant's connected outputs during it; the plant then
  gets the controller's first commands, still in its Initialization Mode, which it then leaves,
  and only then is row 0 read;
- fixed-step Jacobi: both FMUs step from t_k; at t_{k+1} the connected outputs of both and row
  k + 1 are read, and then every input is set from them (connections by name, interfaces §2):
  FMI 2.0 §4.2.4 allows no read after a set without a step between, so outputs with direct
  feedthrough show the inputs held over the step that ended;
- control is lost when a step is refused (FMPy raises on fmi2Discard/fmi2Error), a connected
  output is not finite or an input is refused (row k + 1 is then not recorded: the flight ends
  at t_k), or |α_r| > 10° at t_{k+1} (that row is recorded, the last).

Speed: value references and value buffers are ctypes arrays made once, with numpy views over
them; each FMU costs two fmi2GetReal (the connected outputs, then the row; plus one per
Integer/Boolean output group) and one fmi2SetReal per step.
"""

import math
import shutil
import sys
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

# (source, output, input on the other FMU), as harness/src/connect.rs.
CONNECTIONS = [
    ("plant", "V", "V"),
    ("plant", "gamma", "gamma"),
    ("plant", "h", "h"),
    ("plant", "alpha", "alpha"),
    ("plant", "q", "q"),
    ("controller", "throttle_cmd", "throttle"),
    ("controller", "elevon_cmd", "elevon"),
]
# (plant variable, controller parameter) of the trim values named differently, as
# harness/src/connect.rs TRIM_RENAMED; the rigid model A0_ij, B0_ij has the same names on both.
TRIM_RENAMED = [
    ("V0", "V_trim"),
    ("gamma0", "gamma_trim"),
    ("h0", "h_trim"),
    ("trim_alpha", "alpha_trim"),
    ("trim_throttle", "throttle_trim"),
    ("trim_elevon", "elevon_trim"),
]
ALPHA_LIMIT_RAD = math.radians(10.0)
METHODS = {"M1": 1, "M2": 2, "M2b": 3}

_CTYPES = {"Real": (fmi2Real, np.float64), "Integer": (fmi2Integer, np.int32),
           "Enumeration": (fmi2Integer, np.int32), "Boolean": (fmi2Boolean, np.int32)}


def start_values(md):
    """Every variable's start value by name (None where it has none), as the XML writes it."""
    return {v.name: v.start for v in md.modelVariables}


def time_grid(t_end, step):
    """(n, t) with t the n + 1 communication points from 0, as harness/src/master.rs TimeGrid
    (the same checks, slack and points)."""
    eps = sys.float_info.epsilon
    if not (math.isfinite(t_end) and math.isfinite(step) and step > 0 and t_end > 0):
        raise ValueError(f"bad grid: t_end {t_end}, step {step}")
    rounding = eps * abs(t_end)
    if step < 8.0 * rounding:
        raise ValueError(f"bad grid: step {step} below the time resolution at {t_end}")
    slack = 1e-9 + 16.0 * rounding / step
    n = max(math.ceil(t_end / step - slack), 1)
    return n, [k * step for k in range(n)] + [t_end]


class _Buffer:
    """A ctypes array and a numpy view of it."""

    def __init__(self, ctype, dtype, values):
        self.c = (ctype * len(values))(*values)
        self.np = np.frombuffer(self.c, dtype=dtype) if values else np.empty(0, dtype)


class Slave:
    """One FMU instance, its outputs read as a row of floats in model-description order."""

    def __init__(self, path, name):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.vars = {v.name: v for v in self.md.modelVariables}
        outputs = [v for v in self.md.modelVariables
                   if v.causality == "output" and v.type in _CTYPES]
        self.output_names = [v.name for v in outputs]
        # One (getter, vrs, values, positions in the row) per base type present.
        getters = {"Real": self.fmu.fmi2GetReal, "Integer": self.fmu.fmi2GetInteger,
                   "Enumeration": self.fmu.fmi2GetInteger, "Boolean": self.fmu.fmi2GetBoolean}
        self._groups = []
        for ty in ("Real", "Integer", "Enumeration", "Boolean"):
            pos = [i for i, v in enumerate(outputs) if v.type == ty]
            if pos:
                ctype, dtype = _CTYPES[ty]
                vrs = _Buffer(fmi2ValueReference, np.uint32, [outputs[i].valueReference for i in pos])
                self._groups.append((getters[ty], vrs.c, len(pos), _Buffer(ctype, dtype, [0] * len(pos)),
                                     np.array(pos)))

    def variable(self, name, causalities):
        v = self.vars.get(name)
        if v is None or v.causality not in causalities:
            raise KeyError(f"{self.md.modelName} has no {'/'.join(causalities)} {name}")
        return v

    def real(self, name, causalities):
        """The Real variable `name` of one of `causalities`, or None."""
        v = self.vars.get(name)
        return v if v is not None and v.causality in causalities and v.type == "Real" else None

    def set(self, name, value):
        """Sets a parameter or input by name, converted to its type."""
        v = self.variable(name, ("parameter", "input"))
        vr = [v.valueReference]
        if v.type == "Real":
            self.fmu.setReal(vr, [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger(vr, [int(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        else:
            raise TypeError(f"{name}: unsupported type {v.type}")

    def read(self, row):
        """Every output into `row` (a float64 array view of len(output_names))."""
        component = self.fmu.component
        for get, vrs, n, values, pos in self._groups:
            get(component, vrs, n, values.c)
            row[pos] = values.np

    def close(self):
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


class Link:
    """Real outputs of one FMU to Real inputs of another, by name: one fmi2GetReal reads them
    all into `values`, one fmi2SetReal sets them."""

    def __init__(self, src, dst, pairs):
        src_vrs, vrs = [], []
        for out, inp in pairs:
            o = src.variable(out, ("output",))
            i = dst.variable(inp, ("input",))
            if o.type != "Real" or i.type != "Real":
                raise TypeError(f"{out} -> {inp}: only Real connections")
            src_vrs.append(o.valueReference)
            vrs.append(i.valueReference)
        self.names = [out for out, _ in pairs]
        self.src, self.dst = src, dst
        self.src_vrs = _Buffer(fmi2ValueReference, np.uint32, src_vrs).c
        self.vrs = _Buffer(fmi2ValueReference, np.uint32, vrs).c
        self.values = _Buffer(fmi2Real, np.float64, [0.0] * len(vrs))

    def read(self):
        self.src.fmu.fmi2GetReal(self.src.fmu.component, self.src_vrs, len(self.names), self.values.c)

    def non_finite(self, who, t):
        """A sentence naming the first connected output that is not finite, or None."""
        bad = np.flatnonzero(~np.isfinite(self.values.np))
        if bad.size == 0:
            return None
        i = int(bad[0])
        return f"the {who}'s output {self.names[i]} is {self.values.np[i]} at t = {t} s"

    def write(self):
        self.dst.fmu.fmi2SetReal(self.dst.fmu.component, self.vrs, len(self.names), self.values.c)


def trim_copies(plant, controller):
    """[(plant name, plant vr, controller vr)]: the plant's trim values the controller's trim
    point and initial model take, those that both FMUs have (harness/src/connect.rs
    trim_copies)."""
    same_name = [(v.name, v.name) for v in plant.md.modelVariables
                 if v.causality == "calculatedParameter"]
    copies = []
    for src, dst in TRIM_RENAMED + same_name:
        s = plant.real(src, ("parameter", "calculatedParameter"))
        d = controller.real(dst, ("parameter",))
        if s is not None and d is not None:
            copies.append((src, s.valueReference, d.valueReference))
    return copies


class CoSimulation:
    """The plant and controller FMUs flying a tracking case from the plant's trim at (V0, h0);
    rows are recorded as they are read.

    `start()` initialises and records row 0, `advance(k)` flies to communication point k (the
    end by default); between the two, `get_state()`/`set_state()` snapshot and restore both
    FMUs and the master's position, so a stretch can be flown twice. `copy_trim=False` leaves
    the controller's trim point and initial model at its defaults (the paper's condition);
    `plant_parameters` (name -> value) are set on the plant before its initialisation.
    """

    def __init__(self, plant_path, controller_path, method="M1", V0=3026.0, h0=30000.0,
                 dv=300.0, dh=3660.0, t_end=400.0, step=0.01, copy_trim=True,
                 plant_parameters=()):
        self.method, self.dv, self.dh, self.t_end, self.step = method, dv, dh, t_end, step
        self.plant_parameters = dict(plant_parameters)
        self.V0, self.h0, self.copy_trim = V0, h0, copy_trim
        self.n, self.t = time_grid(t_end, step)
        self.plant = Slave(plant_path, "plant")
        self.controller = Slave(controller_path, "controller")
        names = list(self.plant.output_names)
        ident = self.controller.md.coSimulation.modelIdentifier
        names += [f"{ident}.{c}" if c in names else c for c in self.controller.output_names]
        self.columns = ["t"] + names
        self.rows = np.full((self.n + 1, len(self.columns)), np.nan)
        self._p = slice(1, 1 + len(self.plant.output_names))
        self._c = slice(self._p.stop, len(self.columns))
        by_source = {s: [(o, i) for src, o, i in CONNECTIONS if src == s] for s in ("plant", "controller")}
        self._to_controller = Link(self.plant, self.controller, by_source["plant"])
        self._to_plant = Link(self.controller, self.plant, by_source["controller"])
        self._alpha = self._to_controller.names.index("alpha")
        self.k = 0  # the last recorded row
        self.lost_control = None
        self.v_cmd = self.h_cmd = math.nan
        self.wall_s = 0.0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.plant.close()
        self.controller.close()

    @property
    def trajectory(self):
        """The rows flown, t_0 … t_reached."""
        return self.rows[: self.k + 1]

    @property
    def t_reached(self):
        return self.t[self.k]

    def start(self):
        started = time.perf_counter()
        p, c = self.plant, self.controller
        to_c, to_p = self._to_controller, self._to_plant
        p.fmu.instantiate()
        p.fmu.setupExperiment(startTime=0.0, stopTime=self.t_end)
        for name, value in (("V0", self.V0), ("h0", self.h0)):
            if p.real(name, ("parameter",)) is not None:
                p.set(name, value)
        for name, value in self.plant_parameters.items():
            p.set(name, value)
        p.fmu.enterInitializationMode()
        # The calculated parameters follow V0, h0 from here on.
        copies = trim_copies(p, c) if self.copy_trim else []
        trim = p.fmu.getReal([vr for _, vr, _ in copies]) if copies else []
        # The plant leaves Initialization Mode once it has the controller's first commands.
        to_c.read()
        start = {"V": to_c.values.np[to_c.names.index("V")], "h": to_c.values.np[to_c.names.index("h")]}
        if (start["V"], start["h"]) != (self.V0, self.h0):
            raise ValueError(f"the plant started at V = {start['V']}, h = {start['h']}, "
                             f"not at V0 = {self.V0}, h0 = {self.h0}")
        self.v_cmd = start["V"] + self.dv
        self.h_cmd = start["h"] + self.dh
        c.fmu.instantiate()
        c.fmu.setupExperiment(startTime=0.0, stopTime=self.t_end)
        if copies:
            c.fmu.setReal([vr for _, _, vr in copies], trim)
        c.set("method", METHODS[self.method])
        c.fmu.enterInitializationMode()
        c.set("V_ref", self.v_cmd)
        c.set("h_ref", self.h_cmd)
        to_c.write()
        c.fmu.exitInitializationMode()
        to_p.read()
        to_p.write()
        p.fmu.exitInitializationMode()
        row = self.rows[0]
        row[0] = self.t[0]
        p.read(row[self._p])
        c.read(row[self._c])
        self.k = 0
        self.wall_s += time.perf_counter() - started

    def advance(self, k_stop=None, no_set_fmu_state_prior=True):
        """Flies from the current point to point `k_stop`; returns False once control is lost.

        `no_set_fmu_state_prior` is doStep's promise not to go back; pass False to be able to
        restore a state saved before."""
        k_stop = self.n if k_stop is None else k_stop
        started = time.perf_counter()
        p_step, c_step = self.plant.fmu.fmi2DoStep, self.controller.fmu.fmi2DoStep
        p_comp, c_comp = self.plant.fmu.component, self.controller.fmu.component
        p_read, c_read = self.plant.read, self.controller.read
        to_c, to_p = self._to_controller, self._to_plant
        flag = 1 if no_set_fmu_state_prior else 0
        rows, t, alpha = self.rows, self.t, self._alpha
        try:
            while self.lost_control is None and self.k < k_stop:
                k = self.k
                tk, h = t[k], t[k + 1] - t[k]
                # Both FMUs step before either failure is looked at, as ghv run does.
                failures = []
                for who, step_fn, comp in (("plant", p_step, p_comp), ("controller", c_step, c_comp)):
                    try:
                        step_fn(comp, tk, h, flag)
                    except FMICallException as e:
                        failures.append(f"the {who} refused the step from t = {tk} s: {e}")
                if failures:
                    self.lost_control = failures[0]
                    break
                to_c.read()
                to_p.read()
                self.lost_control = to_c.non_finite("plant", t[k + 1]) or to_p.non_finite("controller", t[k + 1])
                if self.lost_control is not None:
                    break
                # The row before the inputs are set (FMI 2.0 §4.2.4: no read after a set
                # without a step between); it counts only if the inputs are taken.
                row = rows[k + 1]
                row[0] = t[k + 1]
                p_read(row[self._p])
                c_read(row[self._c])
                try:
                    to_c.write()
                    to_p.write()
                except FMICallException as e:
                    self.lost_control = f"an input was refused at t = {t[k + 1]} s: {e}"
                    row[:] = np.nan
                    break
                self.k = k + 1
                a = to_c.values.np[alpha]
                if abs(a) > ALPHA_LIMIT_RAD:
                    self.lost_control = f"|alpha| reached {math.degrees(abs(a)):.2f} deg at t = {t[k + 1]} s"
                    break
        finally:
            self.wall_s += time.perf_counter() - started
        return self.lost_control is None

    def get_state(self):
        """Both FMUs' states and the master's position (its inputs are inside the FMUs' states)."""
        return self.plant.fmu.getFMUstate(), self.controller.fmu.getFMUstate(), self.k

    def set_state(self, state):
        plant_state, controller_state, k = state
        self.plant.fmu.setFMUstate(plant_state)
        self.controller.fmu.setFMUstate(controller_state)
        self.k = k
        self.rows[k + 1:] = np.nan
        self.lost_control = None

    def free_state(self, state):
        self.plant.fmu.freeFMUstate(state[0])
        self.controller.fmu.freeFMUstate(state[1])


def fly(plant_path, controller_path, **case):
    """Flies a whole case; returns the CoSimulation (closed, its rows kept)."""
    with CoSimulation(plant_path, controller_path, **case) as sim:
        sim.start()
        sim.advance()
        if sim.lost_control is None:
            sim.plant.fmu.terminate()
            sim.controller.fmu.terminate()
    return sim
