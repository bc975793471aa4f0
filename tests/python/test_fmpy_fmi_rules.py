"""Both FMUs in FMPy against the FMI 2.0 rules an FMI vendor checks: initial unknowns in
Initialization Mode (§4.2.4), status kinds without an answer (§4.2.3), stopTime (§2.1.6), the
logger's categories (§2.2.4), a parameter set out of its range (§2.2.3), FMU-state edge
cases (§2.1.8), and a call that overlaps another on the same instance (a master calls an
instance's functions one at a time)."""

import ctypes
import math

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Discard,
    fmi2DoStepStatus,
    fmi2Error,
    fmi2PendingStatus,
    fmi2Warning,
    defaultCallbacks,
)

from cosim import start_values


class Slave:
    """An FMPy slave of one FMU whose logger records (status, category, message)."""

    def __init__(self, path, logging_on=True):
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.variables = md.modelVariables
        self.start = start_values(md)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rules")
        self.lines = []
        # Called once, from inside the logger, at the next line.
        self.on_line = None

        def record(_env, _name, status, category, message):
            self.lines.append((status, category.decode(), message.decode()))
            hook, self.on_line = self.on_line, None
            if hook:
                hook()

        self._logger = fmi2CallbackLoggerTYPE(record)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def free(self):
        self.fmu.freeInstance()


def _after_exit(path, **parameters):
    """The variables' values once initialisation ends with `parameters` set before it."""
    s = Slave(path)
    s.set(**parameters)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    return s


def test_plant_inputs_saturate_at_their_limits(plant_fmu):
    # Plant spec §9: only the inputs are clipped. A warning, not an exception in FMPy; one line
    # names both inputs where they start to saturate.
    s = _after_exit(plant_fmu)
    s.lines.clear()
    s.set(throttle=1.5, elevon=-1.0)
    assert s.get("throttle", "elevon") == [1.0, -math.radians(20.0)]
    assert len(s.lines) == 1, s.lines
    message = s.lines[0][2]
    assert "throttle = 1.5 " in message and "saturates at 1 " in message, message
    assert "elevon = -1 " in message, message
    s.set(throttle=2.0)
    assert len(s.lines) == 1, s.lines
    assert s.get("throttle") == [1.0]
    s.fmu.doStep(0.0, 0.01)
    s.free()


def test_plant_initial_unknowns_follow_the_condition_set_in_initialization_mode(plant_fmu):
    s = Slave(plant_fmu)
    s.set(V0=3100.0)
    s.fmu.setupExperiment(startTime=0.0, stopTime=10.0)
    s.fmu.enterInitializationMode()
    v, trim, throttle = s.get("V", "trim_throttle", "throttle")
    assert v == 3100.0
    # An input not set holds its start value (FMI 2.0 §2.2.7), the trim at the default
    # condition, not the new one's.
    assert throttle == float(s.start["throttle"]) != trim
    s.set(h0=31000.0)
    h, trim_elevon = s.get("h", "trim_elevon")
    assert h == 31000.0
    s.fmu.exitInitializationMode()
    names = ("V", "h", "trim_throttle", "trim_elevon", "throttle", "alpha")
    reference = _after_exit(plant_fmu, V0=3100.0, h0=31000.0)
    expected = reference.get(*names)
    assert s.get(*names) == expected
    assert [v, h, trim_elevon] == [expected[0], expected[1], expected[3]]
    assert expected[2] != _after_exit(plant_fmu).get("trim_throttle")[0]
    assert s.lines == []
    s.free()
    reference.free()


def test_writing_every_start_value_changes_nothing(plant_fmu, controller_fmu):
    """FMI 2.0 §2.2.7: a master need not write start values, so one that writes every one
    (some do) flies as one that writes none: here with the plant's condition moved, whose trim
    is not the inputs' start values, and the controller with its trim point moved."""
    moved = {plant_fmu: {"V0": 3100.0, "h0": 31000.0},
             controller_fmu: {"V_trim": 3100.0, "h_trim": 31000.0}}
    for path, condition in moved.items():
        flights = []
        for write_starts in (False, True):
            s = Slave(path)
            if write_starts:
                for v in s.variables:
                    settable = v.causality in ("input", "parameter") and v.variability != "constant"
                    if settable and v.type == "Real" and v.name not in condition:
                        s.set(**{v.name: float(v.start)})
            s.set(**condition)
            s.fmu.setupExperiment(startTime=0.0)
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()
            outputs = [v.name for v in s.variables if v.causality == "output" and v.type == "Real"]
            flight = [s.get(*outputs)]
            for k in range(10):
                s.fmu.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
                flight.append(s.get(*outputs))
            assert s.lines == [], s.lines
            flights.append(flight)
            s.free()
        assert flights[0] == flights[1], path


def test_controller_design_figures_read_in_initialization_mode(controller_fmu):
    s = Slave(controller_fmu)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    kappa, bound = s.get("kappa_X", "eq25_bound")
    designs = s.fmu.getInteger([s.vr["designs"]])[0]
    s.fmu.exitInitializationMode()
    assert (kappa, bound) == tuple(s.get("kappa_X", "eq25_bound"))
    assert kappa > 1.0 and bound > 0.0 and designs == 1
    s.free()


def test_status_kinds_without_an_answer_are_discards_and_stepping_goes_on(plant_fmu,
                                                                         controller_fmu):
    for path in (plant_fmu, controller_fmu):
        s = Slave(path)
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        s.fmu.doStep(0.0, 0.01)
        with pytest.raises(FMICallException) as e:
            s.fmu.getStatus(fmi2DoStepStatus)
        assert e.value.status == fmi2Discard
        with pytest.raises(FMICallException) as e:
            s.fmu.getStringStatus(fmi2PendingStatus)
        assert e.value.status == fmi2Discard
        assert [line[1] for line in s.lines] == ["logStatusDiscard", "logStatusDiscard"]
        s.fmu.doStep(0.01, 0.01)
        s.free()


def test_fmpys_own_run_of_the_plant_alone_ends_where_the_vehicle_is_lost(plant_fmu, capsys):
    """The open-loop plant diverges after about 20 s: its discarded step ends the simulation
    (fmi2Terminated, FMI 2.0 §4.2.3), so FMPy's simulate_fmu returns the flight up to the last
    step it took, and the one warning, logged with debug logging off, says why (the discard's
    own message would be a debug one, §2.1.3)."""
    res = simulate_fmu(plant_fmu, stop_time=30.0, output_interval=0.01, output=["alpha"])
    assert 19.0 < res["time"][-1] < 20.5, res["time"][-1]
    assert abs(res["alpha"][-1]) < math.radians(30.0) < abs(res["alpha"][-1]) * 1.2
    printed = capsys.readouterr().out.splitlines()
    assert not any(line.startswith(("[DISCARD]", "[ERROR]")) for line in printed), printed
    ends = [line for line in printed if "the simulation ends at t = " in line]
    assert len(ends) == 1 and ends[0].startswith("[WARNING]"), printed
    assert "is beyond ±30 deg" in ends[0], ends


def test_stop_time_ends_fmpy_runs_and_refuses_a_step_beyond(plant_fmu, controller_fmu):
    # simulate_fmu passes stopTime and steps up to it exactly.
    res = simulate_fmu(plant_fmu, stop_time=0.3, output_interval=0.01, output=["V"])
    assert len(res) == 31 and res["time"][-1] == pytest.approx(0.3)
    for path in (plant_fmu, controller_fmu):
        s = Slave(path)
        s.fmu.setupExperiment(startTime=0.0, stopTime=0.05)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        t = 0.0
        for _ in range(5):
            s.fmu.doStep(t, 0.01)
            t += 0.01
        with pytest.raises(FMICallException) as e:
            s.fmu.doStep(t, 0.01)
        assert e.value.status == fmi2Error
        assert "past stopTime" in s.lines[-1][2]
        s.free()


def test_errors_reach_the_logger_with_debug_logging_off(plant_fmu):
    s = Slave(plant_fmu, logging_on=False)
    s.fmu.setDebugLogging(False, [])
    with pytest.raises(FMICallException):
        s.get("V")  # a read before Initialization Mode is illegal
    assert [(line[0], line[1]) for line in s.lines] == [(fmi2Error, "logStatusError")]
    s.free()


def test_a_parameter_out_of_range_is_discarded_and_the_instance_goes_on(plant_fmu,
                                                                        controller_fmu):
    # FMI 2.0 §2.2.3: "on a fixed or tunable parameter fmi2Status = fmi2Discard is returned".
    # Said with logging off too (nothing else repeats it); the value the parameter had stays.
    for path, name, bad in ((plant_fmu, "max_step", -1.0), (controller_fmu, "alpha_id", 2.0)):
        s = Slave(path, logging_on=False)
        with pytest.raises(FMICallException) as e:
            s.set(**{name: bad})
        assert e.value.status == fmi2Discard
        assert len(s.lines) == 1 and s.lines[0][:2] == (fmi2Discard, "logStatusDiscard"), s.lines
        assert f"for {name} " in s.lines[0][2] and "keeps the value it had" in s.lines[0][2]
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        assert s.get(name) == [float(s.start[name])]
        s.fmu.exitInitializationMode()
        s.fmu.doStep(0.0, 0.01)
        s.free()


def test_unknown_log_category_warns_and_the_instance_lives_on(plant_fmu):
    s = Slave(plant_fmu)
    s.fmu.setDebugLogging(True, ["logEvents", "logStatusDiscard"])
    assert "logEvents" in s.lines[-1][2] and s.lines[-1][1] == "logStatusWarning"
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, 0.01)
    s.free()


def test_a_call_from_inside_the_logger_is_refused_and_the_instance_lives_on(plant_fmu,
                                                                          controller_fmu):
    """A logger that calls back into the instance it logs for (a master's plug-in might) makes
    calls that overlap the one logging: each refused with fmi2Error and its own line (the
    second as the first: a refusal leaves the logging call's hold on the instance), while the
    call that logged ends as without them and the instance goes on."""
    for path in (plant_fmu, controller_fmu):
        s = Slave(path)
        output = next(v for v in s.variables if v.causality == "output" and v.type == "Real")
        nested = []

        def reenter():
            for _ in range(2):
                try:
                    nested.append(s.fmu.getReal([output.valueReference]))
                except FMICallException as e:
                    nested.append(e.status)

        s.on_line = reenter
        s.fmu.setDebugLogging(True, ["logEvents"])
        assert nested == [fmi2Error, fmi2Error], path
        assert [line[0] for line in s.lines] == [fmi2Warning, fmi2Error, fmi2Error], s.lines
        assert "logEvents" in s.lines[0][2]
        for line in s.lines[1:]:
            assert "another call on this instance is still running" in line[2]
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        s.fmu.doStep(0.0, 0.01)
        assert math.isfinite(s.fmu.getReal([output.valueReference])[0])
        s.free()


def test_freeing_a_null_state_pointer_is_ignored_and_a_larger_buffer_serializes(plant_fmu):
    s = Slave(plant_fmu)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, 0.01)
    assert s.fmu.fmi2FreeFMUstate(s.fmu.component, None) == 0
    state = s.fmu.getFMUstate()
    exact = s.fmu.serializeFMUstate(state)
    larger = (ctypes.c_char * (len(exact) + 32))()
    assert s.fmu.fmi2SerializeFMUstate(s.fmu.component, state, larger, len(larger)) == 0
    assert bytes(larger)[:len(exact)] == bytes(exact)
    s.fmu.freeFMUstate(state)
    assert s.lines == []
    s.free()
