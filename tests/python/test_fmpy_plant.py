"""The ElasticGHV FMU in FMPy: validation, trim hold, an input-signal run, bad calls."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy import extract


def test_plant_fmu_validates(plant_fmu):
    assert validate_fmu(plant_fmu) == []


def test_plant_holds_trim_for_5_s(plant_fmu):
    # The vehicle is open-loop unstable (+2.6 /s), so only a short run can stay at trim: any
    # imbalance in the trim or the integrator grows by e^13 over 5 s and would show here.
    res = simulate_fmu(plant_fmu, stop_time=5.0, output_interval=0.01, output=["V", "alpha", "h"])
    assert len(res) == 501
    assert np.max(np.abs(res["V"] - res["V"][0])) < 1e-6
    assert np.max(np.abs(res["alpha"] - res["alpha"][0])) < 1e-8
    assert res["V"][0] == pytest.approx(3026.0, rel=1e-12)
    assert res["h"][0] == pytest.approx(30000.0, rel=1e-12)


def _start(md, name):
    return float(next(v for v in md.modelVariables if v.name == name).start)


def test_plant_follows_an_elevon_doublet(plant_fmu):
    md = read_model_description(plant_fmu)
    de0 = _start(md, "elevon")
    step = math.radians(0.05)
    t = [0.0, 0.2, 0.2, 0.4, 0.4, 1.0]
    de = [de0, de0, de0 + step, de0 + step, de0 - step, de0 - step]
    signal = np.array(list(zip(t, de)), dtype=[("time", np.float64), ("elevon", np.float64)])
    res = simulate_fmu(plant_fmu, stop_time=1.0, output_interval=0.01, input=signal,
                       output=["alpha", "q", "elevon_eff"])
    # Trailing edge up (negative) gives nose-up pitch rate for C_Mδ < 0: a doublet first
    # pitches one way, then the other, so q must change sign.
    q = res["q"]
    assert np.all(np.isfinite(q))
    assert np.max(np.abs(q)) > 1e-4
    assert np.sign(q[30]) != np.sign(q[70])


def _instance(fmu_path):
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vrs


def test_plant_rejects_bad_calls_and_survives(plant_fmu):
    fmu, vrs = _instance(plant_fmu)
    fmu.instantiate()
    # Stepping before initialisation is a call-order error, not a crash.
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, 0.01)
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.setReal([vrs["throttle"]], [float("nan")])
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.getReal([999999])
    fmu.freeInstance()
