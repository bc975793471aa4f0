"""The metrics of `summary.json` recomputed with numpy from a recorded trajectory, from their
definitions in harness/README.md ("Outputs of `ghv run`"), independently of harness/src/summary.rs.

Over the samples flown t_0 … t_reached; V*, h* are the controller's filtered commands (eq. 33);
the commanded values are the plant's trim at t_0 plus the increments. A maximum or minimum over
a non-finite sample is NaN (`_max`, `_min`), as summary.json's null; numpy's own would return
an infinite sample, or pass over a −∞ one.
"""

import csv

import numpy as np

HF_CORNER_RAD_S = 5.0

# Keys whose value is a float computed from the trajectory (eta_* are lists of three).
FLOAT_KEYS = [
    "v_err_max", "h_err_max", "v_err_final", "h_err_final",
    "v_err_max_pct_of_step", "h_err_max_pct_of_step",
    "v_err_max_pct_of_value", "h_err_max_pct_of_value",
    "alpha_min_deg", "alpha_max_deg", "alpha_eff_min_deg", "alpha_eff_max_deg", "throttle_hf_rms", "elevon_hf_rms_deg", "saturated_pct", "saturated_first_t", "kappa_X_max",
    "theta_drift_final",
]
LIST_KEYS = ["eta_max", "eta_rms", "eta_vibration_rms"]
INT_KEYS = ["designs", "designs_rejected", "designs_skipped"]


def read_csv(path):
    """(column names, rows) of a `ghv run` CSV; Python's float() reads the shortest round-trip
    text back to the very same double."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        names = next(reader)
        rows = np.array([[float(x) for x in line] for line in reader], dtype=np.float64)
    return names, rows.reshape(-1, len(names))


def high_pass_rms(u, dt, corner_rad_s=HF_CORNER_RAD_S):
    """RMS of u through s/(s + ω_c) for u held over each step dt: y = u − x, with the low-pass
    x_{k+1} = e^{−ω_c dt} x_k + (1 − e^{−ω_c dt}) u_k, x_0 = u_0."""
    u = np.asarray(u, dtype=np.float64)
    if u.size == 0:
        return 0.0
    a = np.exp(-corner_rad_s * dt)
    x = np.empty_like(u)
    x[0] = u[0]
    for k in range(1, u.size):
        x[k] = a * x[k - 1] + (1.0 - a) * u[k - 1]
    return float(np.sqrt(np.mean((u - x) ** 2)))


def hinge_compliance(model_description):
    """1/(M_i ω_i²) of the three modes (m/N), from the start values of the plant's parameters
    m, Mgen_frac (M_i/m) and omega1..3 in its model description (eq. 3)."""
    start = {v.name: float(v.start) for v in model_description.modelVariables
             if v.causality == "parameter" and v.start is not None}
    mass = start["m"] * start["Mgen_frac"]
    return [1.0 / (mass * start[f"omega{i}"] ** 2) for i in (1, 2, 3)]


def _max(x):
    """max x, or NaN (null in summary.json) when a sample is not finite."""
    return float(x.max()) if np.isfinite(x).all() else float("nan")


def _min(x):
    return -_max(-x)


def _first_time_set(t, flag):
    """t of the first sample whose flag is set, or NaN (null in summary.json) for none."""
    set_at = np.flatnonzero(flag != 0)
    return float(t[set_at[0]]) if set_at.size else float("nan")


def summarise(names, rows, dv, dh, step, compliance):
    """The trajectory-derived entries of one run of `summary.json`; `compliance` is the plant's
    `hinge_compliance`: the vibration of mode i is η_i − compliance[i]·P."""
    col = {n: rows[:, i] for i, n in enumerate(names)}
    v_cmd = col["V"][0] + dv
    h_cmd = col["h"][0] + dh
    v_err = np.abs(col["V"] - col["V_star"])
    h_err = np.abs(col["h"] - col["h_star"])
    etas = [col[f"eta{i}"] for i in (1, 2, 3)]
    return {
        "v_err_max": _max(v_err),
        "h_err_max": _max(h_err),
        "v_err_final": float(v_err[-1]),
        "h_err_final": float(h_err[-1]),
        "v_err_max_pct_of_step": _max(v_err) / abs(dv) * 100.0,
        "h_err_max_pct_of_step": _max(h_err) / abs(dh) * 100.0,
        "v_err_max_pct_of_value": _max(v_err) / v_cmd * 100.0,
        "h_err_max_pct_of_value": _max(h_err) / h_cmd * 100.0,
        "alpha_min_deg": float(np.degrees(_min(col["alpha"]))),
        "alpha_max_deg": float(np.degrees(_max(col["alpha"]))),
        "alpha_eff_min_deg": float(np.degrees(_min(col["alpha_eff"]))),
        "alpha_eff_max_deg": float(np.degrees(_max(col["alpha_eff"]))),
        "eta_max": [_max(np.abs(e)) for e in etas],
        "eta_rms": [float(np.sqrt(np.mean(e ** 2))) for e in etas],
        "eta_vibration_rms": [float(np.sqrt(np.mean((e - c * col["P"]) ** 2)))
                              for e, c in zip(etas, compliance)],
        "throttle_hf_rms": high_pass_rms(col["throttle_cmd"], step),
        "elevon_hf_rms_deg": high_pass_rms(np.degrees(col["elevon_cmd"]), step),
        "saturated_pct": float(np.mean(col["saturated"] != 0) * 100.0),
        "saturated_first_t": _first_time_set(col["t"], col["saturated"]),
        "kappa_X_max": _max(col["kappa_X"]),
        "designs": int(col["designs"][-1]),
        "designs_rejected": int(col["designs_rejected"][-1]),
        "designs_skipped": int(col["designs_skipped"][-1]),
        "theta_drift_final": float(col["theta_drift"][-1]),
        "t_reached": float(col["t"][-1]),
    }
