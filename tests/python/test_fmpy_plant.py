"""The ElasticGHV FMU in FMPy: validation, trim hold, an elevon doublet against the plant's
linearisation, bad calls."""

import math

import numpy as np
import pytest
from scipy.linalg import expm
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


@pytest.fixture(scope="module")
def linearization(rust_example) -> dict:
    """The plant's trim and 11-state (A, B) at the paper's point, from the plant crate's own
    linearisation."""
    return rust_example("ghv-plant", "linearization")


# Small enough for the quadratic terms (drag in δ_e) to stay well inside 1 % of the peaks, as
# in fmu-plant/tests/linear_response.rs.
DOUBLET_RAD = math.radians(0.01)
DOUBLET_STEP = 0.01


def _doublet(k):
    """Elevon increment over communication step k: 0 until 0.2 s, +a until 0.4 s, then −a."""
    return 0.0 if k < 20 else DOUBLET_RAD if k < 40 else -DOUBLET_RAD


def test_plant_follows_an_elevon_doublet(plant_fmu, linearization):
    names = linearization["states"]
    a, b = np.array(linearization["a"]), np.array(linearization["b"])
    steps = 100
    fmu, vrs = _instance(plant_fmu)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    states = [vrs[n] for n in names]
    x = np.empty((steps + 1, len(names)))
    x[0] = fmu.getReal(states)
    de0 = fmu.getReal([vrs["elevon"]])[0]
    for k in range(steps):
        fmu.setReal([vrs["elevon"]], [de0 + _doublet(k)])
        fmu.doStep(k * DOUBLET_STEP, DOUBLET_STEP)
        x[k + 1] = fmu.getReal(states)
    fmu.terminate()
    fmu.freeInstance()
    np.testing.assert_allclose(x[0], linearization["x"], rtol=1e-12, atol=1e-15)

    # The same doublet through ẋ = A Δx + B Δu, exact for an input held over each step.
    n = len(names)
    aug = np.zeros((n + 2, n + 2))
    aug[:n, :n], aug[:n, n:] = a, b
    phi = expm(aug * DOUBLET_STEP)
    linear = np.zeros_like(x)
    for k in range(steps):
        linear[k + 1] = phi[:n, :n] @ linear[k] + phi[:n, n:] @ np.array([0.0, _doublet(k)])
    moved = x - x[0]
    for i, name in enumerate(names):
        peak = np.max(np.abs(linear[:, i]))
        worst = np.max(np.abs(moved[:, i] - linear[:, i]))
        assert peak > 0.0, name
        assert worst <= 0.01 * peak, f"{name}: FMU − linear = {100 * worst / peak:.2f} % of the peak {peak:e}"

    # Positive δ_e is trailing edge down and C_Mδ < 0 (plant spec §2, §5): the +a pulse pitches
    # the nose down, the −a one back up.
    q = moved[:, names.index("q")]
    assert b[names.index("q"), 1] < 0.0
    assert q[40] < 0.0 < q[100], (q[40], q[100])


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
