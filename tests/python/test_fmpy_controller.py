"""The AdaptivePIF FMU alone in FMPy: validation, trim commands at trim, the command filter P(s)."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from cosim import start_values


def test_controller_fmu_validates(controller_fmu):
    assert validate_fmu(controller_fmu) == []


def _starts(fmu_path):
    return start_values(read_model_description(fmu_path))


def test_controller_at_trim_outputs_trim_commands(controller_fmu):
    s = _starts(controller_fmu)
    res = simulate_fmu(controller_fmu, stop_time=2.0, output_interval=0.01,
                       output=["throttle_cmd", "elevon_cmd", "V_star", "h_star"])
    # Inputs keep their start values, which are the trim outputs of the plant: the controller
    # sees zero deviation and zero error, so nothing moves (identification only sees zeros).
    assert np.allclose(res["throttle_cmd"], float(s["throttle_trim"]), rtol=0, atol=1e-12)
    assert np.allclose(res["elevon_cmd"], float(s["elevon_trim"]), rtol=0, atol=1e-12)
    assert np.allclose(res["V_star"], float(s["V_trim"]), rtol=0, atol=1e-9)


def test_v_ref_step_moves_v_star_along_p_of_s(controller_fmu):
    s = _starts(controller_fmu)
    v0 = float(s["V_trim"])
    dv = 300.0
    res = simulate_fmu(controller_fmu, stop_time=200.0, output_interval=0.01,
                       start_values={"V_ref": v0 + dv, "adapt": False}, output=["V_star", "h_star"])
    t = res["time"]
    # P(s) = wn^2/(s^2 + 2 zeta wn s + wn^2), wn = 0.05, zeta = 1 (critically damped):
    # the unit step response is 1 - (1 + wn t) e^{-wn t}.
    wn = 0.05
    expected = v0 + dv * (1.0 - (1.0 + wn * t) * np.exp(-wn * t))
    assert np.max(np.abs(res["V_star"] - expected)) < 1e-6 * dv
    assert np.max(np.abs(res["h_star"] - float(s["h_trim"]))) < 1e-9


def test_redesign_tolerance_skips_redesigns_in_fmpy(controller_fmu):
    """The parameter `redesign_tolerance` reaches the controller through FMPy: with a huge
    tolerance every due redesign is skipped, with the default (0) none is."""
    s = _starts(controller_fmu)
    assert float(s["redesign_tolerance"]) == 0.0
    command = {"V_ref": float(s["V_trim"]) + 300.0}
    counters = ["designs", "designs_skipped", "designs_rejected"]
    held = simulate_fmu(controller_fmu, stop_time=1.0, output_interval=0.01,
                        start_values={**command, "redesign_tolerance": 1e9}, output=counters)
    steps = len(held["time"]) - 1
    assert steps >= 99
    assert np.all(held["designs"] == 1)
    # A redesign is due at every step k >= 1; the last output follows step k = steps - 1.
    assert held["designs_skipped"][-1] == steps - 1
    default = simulate_fmu(controller_fmu, stop_time=1.0, output_interval=0.01,
                           start_values=command, output=counters)
    assert np.all(default["designs_skipped"] == 0)
    assert default["designs"][-1] + default["designs_rejected"][-1] == steps


# Design coordinates of controller-spec §4 (V in 100 m/s, h in km, angles and q in deg, elevon
# in deg), written here from the spec rather than read from the Rust code.
_STATE_SCALE = np.array([1e-2, 180 / np.pi, 1e-3, 180 / np.pi, 180 / np.pi])
_REGRESSOR_SCALE = np.concatenate([_STATE_SCALE, [1.0, 180 / np.pi]])


def _theta_names():
    """Names of Θ̂ = [Â B̂]'s locals and of the A0, B0 parameters they start from, row-major."""
    hats = [[f"A_hat_{i}{j}" for j in range(1, 6)] + [f"B_hat_{i}{j}" for j in (1, 2)]
            for i in range(1, 6)]
    starts = [[n.replace("_hat_", "0_") for n in row] for row in hats]
    return hats, starts


def test_identified_model_is_readable_and_theta_drift_is_its_move(controller_fmu):
    """FMPy records the locals A_hat_ij, B_hat_ij: Θ̂ starts at [A0 B0], learns from the
    commands of a V_ref step (the measurements held at trim), and `theta_drift` is
    ‖Θ̂ − Θ0‖_F / ‖Θ0‖_F in design coordinates, recomputed here with numpy. Without
    adaptation Θ̂ stays [A0 B0]."""
    s = _starts(controller_fmu)
    md = read_model_description(controller_fmu)
    hats, starts = _theta_names()
    causality = {v.name: v.causality for v in md.modelVariables}
    assert {causality[n] for row in hats for n in row} == {"local"}
    theta0 = np.array([[float(s[n]) for n in row] for row in starts])
    flat = [n for row in hats for n in row]
    command = {"V_ref": float(s["V_trim"]) + 300.0}
    res = simulate_fmu(controller_fmu, stop_time=5.0, output_interval=0.01,
                       start_values=command, output=flat + ["theta_drift"])
    theta = np.stack([res[n] for n in flat], axis=-1).reshape(-1, 5, 7)
    assert np.array_equal(theta[0], theta0)
    scale = _STATE_SCALE[:, None] / _REGRESSOR_SCALE[None, :]
    moved = np.linalg.norm((theta - theta0) * scale, axis=(1, 2))
    expected = moved / np.linalg.norm(theta0 * scale)
    assert expected[-1] > 0.0
    assert np.allclose(res["theta_drift"], expected, rtol=1e-12, atol=0)
    fixed = simulate_fmu(controller_fmu, stop_time=5.0, output_interval=0.01,
                         start_values={**command, "adapt": False},
                         output=flat + ["theta_drift"])
    assert np.all(fixed["theta_drift"] == 0.0)
    for n, m in zip(flat, (m for row in starts for m in row)):
        assert np.all(fixed[n] == float(s[m])), n
