"""FMU state through FMPy: fmi2GetFMUstate/fmi2SetFMUstate and (de)serialisation reproduce a
trajectory exactly, for each FMU alone with scripted inputs and for the two in the loop."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import cosim

STEP = 0.01
N_SAVE, N_END = 100, 300  # save the state at t = 1 s, fly on to 3 s
CASE = {"method": "M1", "dv": 300.0, "dh": 3660.0, "t_end": N_END * STEP, "step": STEP}

def _scripted_inputs(slave):
    """Inputs at step k: each Real input's start value plus a small sinusoid of its own
    frequency, so the plant manoeuvres and the controller's identifier has something to fit
    (the plant's throttle and elevon, the controller's measured states)."""
    inputs = [v for v in slave.md.modelVariables if v.causality == "input" and v.type == "Real"]
    start = np.array([float(v.start) for v in inputs])
    scale = np.maximum(np.abs(start), 1.0) * 1e-3
    freq = 1.0 + np.arange(len(inputs))
    vrs = [v.valueReference for v in inputs]

    def at(k):
        return vrs, list(start + scale * np.sin(freq * k * STEP))

    return at

class Alone:
    """One FMU stepped alone over the grid k·STEP with scripted inputs, outputs recorded."""

    def __init__(self, path, name):
        self.slave = cosim.Slave(path, name)
        self.inputs = _scripted_inputs(self.slave)
        self.rows = np.full((N_END + 1, len(self.slave.output_names)), np.nan)

    def start(self):
        fmu = self.slave.fmu
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        self.slave.read(self.rows[0])

    def fly(self, k_from, k_to):
        for k in range(k_from, k_to):
            self.slave.fmu.setReal(*self.inputs(k))
            self.slave.fmu.doStep(k * STEP, STEP, noSetFMUStatePriorToCurrentPoint=False)
            self.slave.read(self.rows[k + 1])
        return self.rows.copy()

@pytest.fixture(params=["plant", "controller"])
def fmu_path(request, plant_fmu, controller_fmu):
    return {"plant": plant_fmu, "controller": controller_fmu}[request.param]

def test_fmu_alone_restored_state_reflies_identically(fmu_path):
    run = Alone(fmu_path, "alone")
    try:
        run.start()
        run.fly(0, N_SAVE)
        state = run.slave.fmu.getFMUstate()
        first = run.fly(N_SAVE, N_END)
        run.slave.fmu.setFMUstate(state)
        again = run.fly(N_SAVE, N_END)
        run.slave.fmu.freeFMUstate(state)
    finally:
        run.slave.close()
    assert np.all(np.isfinite(first))
    # The outputs moved after the save, so equality says the state was restored.
    assert np.any(first[N_END] != first[N_SAVE])
    assert np.array_equal(first, again)

def test_fmu_alone_serialized_state_resumes_in_a_fresh_instance(fmu_path):
    run, fresh = Alone(fmu_path, "saved"), Alone(fmu_path, "restored")
    try:
        run.start()
        run.fly(0, N_SAVE)
        state = run.slave.fmu.getFMUstate()
        data = run.slave.fmu.serializeFMUstate(state)
        assert run.slave.fmu.serializeFMUstate(state) == data
        first = run.fly(N_SAVE, N_END)

        fresh.start()
        restored = fresh.slave.fmu.deSerializeFMUstate(data)
        fresh.slave.fmu.setFMUstate(restored)
        again = fresh.fly(N_SAVE, N_END)
        fresh.slave.fmu.freeFMUstate(restored)
        run.slave.fmu.freeFMUstate(state)
    finally:
        run.slave.close()
        fresh.slave.close()
    assert np.array_equal(first[N_SAVE + 1:], again[N_SAVE + 1:])

def test_damaged_or_foreign_serialized_state_is_refused(plant_fmu, controller_fmu):
    plant, controller = Alone(plant_fmu, "plant"), Alone(controller_fmu, "controller")
    try:
        plant.start()
        controller.start()
        state = plant.slave.fmu.getFMUstate()
        data = plant.slave.fmu.serializeFMUstate(state)
        plant.slave.fmu.freeFMUstate(state)
        middle = len(data) // 2
        flipped = data[:middle] + bytes([data[middle] ^ 0x01]) + data[middle + 1:]
        for bad in (data[:-1], flipped):
            with pytest.raises(FMICallException):
                plant.slave.fmu.deSerializeFMUstate(bad)
        # A plant's state is not a controller's, whatever its bytes say inside.
        with pytest.raises(FMICallException):
            controller.slave.fmu.deSerializeFMUstate(data)
    finally:
        plant.slave.close()
        controller.slave.close()

def _uninterrupted(plant_fmu, controller_fmu):
    return cosim.fly(plant_fmu, controller_fmu, **CASE).trajectory

def test_coupled_loop_restored_state_reflies_identically(plant_fmu, controller_fmu):
    with cosim.CoSimulation(plant_fmu, controller_fmu, **CASE) as sim:
        sim.start()
        sim.advance(N_SAVE, no_set_fmu_state_prior=False)
        # Saved between setting the inputs and stepping: the inputs are in the FMUs' states.
        state = sim.get_state()
        sim.advance(no_set_fmu_state_prior=False)
        first = sim.trajectory.copy()
        sim.set_state(state)
        sim.advance(no_set_fmu_state_prior=False)
        again = sim.trajectory.copy()
        sim.free_state(state)
    assert sim.lost_control is None and len(first) == N_END + 1
    assert np.array_equal(first, again)
    # Saving a state does not disturb the flight either.
    assert np.array_equal(first, _uninterrupted(plant_fmu, controller_fmu))

def test_coupled_loop_serialized_states_resume_in_fresh_instances(plant_fmu, controller_fmu):
    with cosim.CoSimulation(plant_fmu, controller_fmu, **CASE) as sim:
        sim.start()
        sim.advance(N_SAVE, no_set_fmu_state_prior=False)
        plant_state, controller_state, k = sim.get_state()
        data = (sim.plant.fmu.serializeFMUstate(plant_state),
                sim.controller.fmu.serializeFMUstate(controller_state))
        sim.free_state((plant_state, controller_state, k))
        sim.advance()
        first = sim.trajectory.copy()
    with cosim.CoSimulation(plant_fmu, controller_fmu, **CASE) as fresh:
        fresh.start()
        restored = (fresh.plant.fmu.deSerializeFMUstate(data[0]),
                    fresh.controller.fmu.deSerializeFMUstate(data[1]), k)
        fresh.set_state(restored)
        fresh.advance()
        again = fresh.trajectory.copy()
        fresh.free_state(restored)
    assert fresh.lost_control is None
    assert np.array_equal(first[k + 1:], again[k + 1:])
    assert again[-1, 0] == CASE["t_end"]
