"""AdaptivePIF through FMI (FMPy), closed around its own initial rigid model.

The plant here is the linear model Δẋ = A0 Δx + B0 Δu whose matrices (and the trim point) are
read from the FMU's own parameter start values, simulated exactly for held inputs. On that plant
the identifier's model is exact, so adaptation must neither drift nor degrade the design:
every step redesigns (controller-spec §5), nothing is rejected, κ₂(X) stays at the initial
design's and the tracking equals the fixed-gain run. With `adapt` off no design ever changes.
"""

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from scipy.linalg import expm

from cosim import start_values

STEP = 0.01
T_END = 60.0
STATES = ["V", "gamma", "h", "alpha", "q"]
TRIM_STATES = ["V_trim", "gamma_trim", "h_trim", "alpha_trim", "q_trim"]


def _linear_plant(s):
    a = np.array([[float(s[f"A0_{i}{j}"]) for j in range(1, 6)] for i in range(1, 6)])
    b = np.array([[float(s[f"B0_{i}{j}"]) for j in range(1, 3)] for i in range(1, 6)])
    m = np.zeros((7, 7))
    m[:5, :5], m[:5, 5:] = a, b
    e = expm(m * STEP)
    return e[:5, :5], e[:5, 5:]


def _fly(path, adapt):
    md = read_model_description(path)
    s = start_values(md)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ad, bd = _linear_plant(s)
    x0 = np.array([float(s[n]) for n in TRIM_STATES])
    u0 = np.array([float(s["throttle_trim"]), float(s["elevon_trim"])])
    unzipped = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="pif")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setBoolean([vr["adapt"]], [adapt])
        fmu.enterInitializationMode()
        fmu.setReal([vr["V_ref"], vr["h_ref"]], [x0[0] + 300.0, x0[2] + 3660.0])
        fmu.exitInitializationMode()
        dx = np.zeros(5)
        rows = []
        for k in range(int(round(T_END / STEP))):
            fmu.setReal([vr[n] for n in STATES], list(x0 + dx))
            u = np.array(fmu.getReal([vr["throttle_cmd"], vr["elevon_cmd"]]))
            v_star, h_star, kappa = fmu.getReal([vr["V_star"], vr["h_star"], vr["kappa_X"]])
            designs, rejected = fmu.getInteger([vr["designs"], vr["designs_rejected"]])
            rows.append((x0[0] + dx[0] - v_star, x0[2] + dx[2] - h_star, kappa, designs, rejected))
            fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
            dx = ad @ dx + bd @ (u - u0)
        fmu.terminate()
        return np.array(rows)
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


@pytest.fixture(scope="module")
def runs(controller_fmu):
    return {adapt: _fly(controller_fmu, adapt) for adapt in (False, True)}


def test_fixed_gains_never_redesign(runs):
    fixed = runs[False]
    assert np.all(fixed[:, 3] == 1) and np.all(fixed[:, 4] == 0)
    assert np.all(fixed[:, 2] == fixed[0, 2])


def test_adaptation_redesigns_every_step_without_rejections(runs):
    adaptive = runs[True]
    k = np.arange(len(adaptive))
    # Row k is read before step k: the initial design plus one per step 1 … k−1.
    assert np.array_equal(adaptive[:, 3], np.maximum(k, 1))
    assert np.all(adaptive[:, 4] == 0)


def test_on_an_exact_model_adaptation_changes_nothing_that_matters(runs):
    fixed, adaptive = runs[False], runs[True]
    assert np.max(np.abs(adaptive[:, 2] / fixed[0, 2] - 1.0)) < 1e-4
    for col in (0, 1):
        scale = np.max(np.abs(fixed[:, col]))
        assert scale > 0.0
        assert np.max(np.abs(adaptive[:, col] - fixed[:, col])) < 1e-3 * scale
