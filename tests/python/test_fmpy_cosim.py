"""FMPy flies the plant and controller FMUs together and must agree with `ghv run`.

Both masters use the same packed FMUs, the same Jacobi scheme and the same step (cosim.py), so
their trajectories must be the same doubles: any difference is a bug in one of them. Each case
is flown once per session by each master; the tests compare the results by column name.
"""

import json
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import cosim
import summary

REL = 1e-9
# The paper's case (interfaces §3) and two on the other side of the trim, slowing down and
# losing height: a descent that drives the throttle to its lower limit (both methods lose the
# vehicle within seconds, so this compares the loss-of-control path), and a gentle one that
# M1 flies. Those are flown for 200 s to save CI time: the filtered commands
# (ω_n = 0.05 rad/s) have settled to 0.05 % of the step by then. And the paper's steps from
# another flight condition, where both masters copy the plant's trim values into the
# controller (README, "Using the FMUs in another master").
PAPER = {"V0": 3026.0, "h0": 30000.0}
CASES = {
    "paper": {**PAPER, "dv": 300.0, "dh": 3660.0, "t_end": 400.0, "step": 0.01},
    "descent": {**PAPER, "dv": -200.0, "dh": -2000.0, "t_end": 200.0, "step": 0.01},
    "gentle_descent": {**PAPER, "dv": -50.0, "dh": -500.0, "t_end": 200.0, "step": 0.01},
    "other_condition": {"V0": 3100.0, "h0": 31000.0, "dv": 300.0, "dh": 3660.0, "t_end": 200.0,
                        "step": 0.01},
}
RUNS = [(case, method) for case in CASES for method in ("M1", "M2")]


@pytest.fixture(scope="session")
def ghv_run(ghv_bin, plant_fmu, controller_fmu, tmp_path_factory):
    """case name -> output directory of one `ghv run --method both` of that case."""
    done = {}

    def run(case):
        if case not in done:
            out = tmp_path_factory.mktemp(f"ghv-{case}")
            c = CASES[case]
            subprocess.run(
                [str(ghv_bin), "run", "--method", "both", f"--V0={c['V0']!r}", f"--h0={c['h0']!r}",
                 f"--dv={c['dv']!r}", f"--dh={c['dh']!r}",
                 f"--t-end={c['t_end']!r}", f"--step={c['step']!r}", "--plant", plant_fmu,
                 "--controller", controller_fmu, "--out", str(out)],
                check=True, stdout=subprocess.DEVNULL)
            done[case] = out
        return done[case]

    return run


@pytest.fixture(scope="session")
def fmpy_run(plant_fmu, controller_fmu):
    """(case, method) -> the FMPy co-simulation of it (closed, rows kept)."""
    done = {}

    def run(case, method):
        if (case, method) not in done:
            done[case, method] = cosim.fly(plant_fmu, controller_fmu, method=method, **CASES[case])
        return done[case, method]

    return run


@pytest.fixture(scope="session")
def ghv_csv(ghv_run):
    """(case, method) -> (column names, rows) of ghv run's CSV."""
    done = {}

    def read(case, method):
        if (case, method) not in done:
            done[case, method] = summary.read_csv(ghv_run(case) / f"{method}.csv")
        return done[case, method]

    return read


def _ghv_summary(ghv_run, case):
    return json.loads((ghv_run(case) / "summary.json").read_text())


def _close(a, b, floor=0.0):
    """|a − b| ≤ REL · max(|a|, |b|, floor), elementwise; NaN only against NaN, ±inf only
    against itself."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    with np.errstate(invalid="ignore"):
        near = np.abs(a - b) <= REL * np.maximum(np.maximum(np.abs(a), np.abs(b)), floor)
    return same | (near & np.isfinite(a) & np.isfinite(b))


def _zero_crossing_floor(x):
    """Relative error means nothing where a signal passes through zero: a column that takes
    both signs (or zero) is measured near its crossings against its largest magnitude, so
    the tolerance there is 1e-9 · max |column|. One-signed columns are relative throughout."""
    finite = x[np.isfinite(x)]
    if finite.size and finite.min() <= 0.0 <= finite.max():
        return float(np.abs(finite).max())
    return 0.0


@pytest.mark.parametrize("case,method", RUNS)
def test_fmpy_trajectory_equals_ghv_csv(ghv_csv, fmpy_run, case, method, record_property):
    names, ghv_rows = ghv_csv(case, method)
    sim = fmpy_run(case, method)
    record_property("fmpy_wall_s", sim.wall_s)
    assert sorted(names) == sorted(sim.columns)
    ours = sim.trajectory
    assert ours.shape == ghv_rows.shape, f"FMPy flew to t = {sim.t_reached}, ghv to {ghv_rows[-1, 0]}"
    bad = []
    for name in names:
        a, b = ghv_rows[:, names.index(name)], ours[:, sim.columns.index(name)]
        ok = _close(a, b, floor=_zero_crossing_floor(a))
        if not ok.all():
            k = int(np.argmin(ok))
            bad.append(f"{name} first differs at t = {ghv_rows[k, 0]}: ghv {a[k]!r}, FMPy {b[k]!r}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("case,method", RUNS)
def test_masters_agree_bit_for_bit(ghv_csv, fmpy_run, case, method):
    # Same FMUs, same calls in the same order, same doubles: the tolerance above is not needed.
    names, ghv_rows = ghv_csv(case, method)
    sim = fmpy_run(case, method)
    ours = sim.trajectory[:, [sim.columns.index(n) for n in names]]
    assert ours.shape == ghv_rows.shape
    assert np.array_equal(ours, ghv_rows, equal_nan=True)


@pytest.mark.parametrize("case,method", RUNS)
def test_summary_recomputed_from_fmpy_equals_summary_json(ghv_run, fmpy_run, plant_fmu, case,
                                                           method):
    c = CASES[case]
    sim = fmpy_run(case, method)
    compliance = summary.hinge_compliance(read_model_description(plant_fmu))
    ours = summary.summarise(sim.columns, sim.trajectory, c["dv"], c["dh"], c["step"], compliance)
    doc = _ghv_summary(ghv_run, case)
    assert doc["case"] == c
    theirs = doc["runs"][method]
    wrong = []
    for key in summary.FLOAT_KEYS + summary.LIST_KEYS:
        # JSON has no NaN: serde writes null for a metric with no finite sample.
        value = np.nan if theirs[key] is None else theirs[key]
        if not _close(ours[key], value).all():
            wrong.append(f"{key}: summary.json {theirs[key]!r}, numpy {ours[key]!r}")
    for key in summary.INT_KEYS + ["t_reached"]:
        if ours[key] != theirs[key]:
            wrong.append(f"{key}: summary.json {theirs[key]!r}, numpy {ours[key]!r}")
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("case,method", RUNS)
def test_both_masters_see_the_same_outcome(ghv_run, fmpy_run, case, method):
    sim = fmpy_run(case, method)
    theirs = _ghv_summary(ghv_run, case)["runs"][method]
    assert theirs["stable"] == (sim.lost_control is None), (theirs["lost_control"], sim.lost_control)
    assert theirs["t_reached"] == sim.t_reached
    assert (theirs["lost_control"] is None) == (sim.lost_control is None)


def test_the_cases_cover_full_flights_and_lost_control(fmpy_run):
    # controller-spec / paper: M1 flies the whole paper case, M2 loses the vehicle early; M1
    # flies the gentle descent too, and both lose it in the steep one. So the comparisons above
    # cover full flights in three cases as well as the loss-of-control path of both methods.
    for case in ("paper", "gentle_descent", "other_condition"):
        m1 = fmpy_run(case, "M1")
        assert m1.lost_control is None and m1.t_reached == CASES[case]["t_end"], case
    m2 = fmpy_run("paper", "M2")
    assert m2.lost_control is not None and m2.t_reached < CASES["paper"]["t_end"]
    # README, "Known deviations and limits": descents beyond about 1.25 km hold the throttle at
    # its lower limit and lose even M1 within seconds (its table, of descents at constant
    # speed); this one, -200 m/s with -2000 m, is lost at 2.51 s by M1 and 0.75 s by M2.
    for method in ("M1", "M2"):
        lost = fmpy_run("descent", method)
        assert lost.lost_control is not None and lost.t_reached < 4.0, (method, lost.t_reached)


def test_another_condition_is_tracked_only_with_the_plants_trim_copied(fmpy_run, plant_fmu,
                                                                     controller_fmu):
    # At V0 = 3100 m/s, h0 = 31 km M1 tracks as at the paper's condition (errors < 1 % of the
    # commanded value, gone at the end) because the controller took the plant's trim point and
    # A0, B0 by name; left at its defaults (the paper's condition) it loses the vehicle at once.
    c = CASES["other_condition"]
    sim = fmpy_run("other_condition", "M1")
    compliance = summary.hinge_compliance(read_model_description(plant_fmu))
    s = summary.summarise(sim.columns, sim.trajectory, c["dv"], c["dh"], c["step"], compliance)
    rows, col = sim.trajectory, sim.columns.index
    assert (rows[0, col("V")], rows[0, col("h")]) == (c["V0"], c["h0"])
    assert (rows[0, col("V_star")], rows[0, col("h_star")]) == (c["V0"], c["h0"]), "controller trim"
    assert s["v_err_max_pct_of_value"] < 1.0 and s["h_err_max_pct_of_value"] < 1.0, s
    assert abs(rows[-1, col("V")] - (c["V0"] + c["dv"])) < 0.01 * c["dv"]
    assert abs(rows[-1, col("h")] - (c["h0"] + c["dh"])) < 0.01 * c["dh"]
    assert s["designs_rejected"] == 0
    with cosim.CoSimulation(plant_fmu, controller_fmu, method="M1", copy_trim=False,
                            **{**c, "t_end": 10.0}) as stale:
        stale.start()
        assert not stale.advance()
        assert stale.t_reached < 2.0, stale.lost_control


def test_m2_is_lost_by_saturation_not_by_the_bending_modes(fmpy_run, plant_fmu, controller_fmu):
    # M2's huge gains pin both controls at their limits within 0.06 s and the unstable short
    # period takes α_r past 10° (README). With the elastic modes neither forced by the hinge
    # force nor coupled into α and δ_e (C_Pde = k_n = k_t = 0) the loss comes just as early,
    # so the bending instability of M2's linear loop is not what loses the vehicle.
    elastic = fmpy_run("paper", "M2")
    c = {**CASES["paper"], "t_end": 3.0}
    rigid = cosim.fly(plant_fmu, controller_fmu, method="M2", **c,
                      plant_parameters={"C_Pde": 0.0, "k_n": 0.0, "k_t": 0.0})
    rows, col = rigid.trajectory, rigid.columns.index
    assert np.all(rows[:, col("eta1")] == 0.0), "the modes stay at rest"
    assert rigid.lost_control is not None and elastic.lost_control is not None
    assert abs(rigid.t_reached - elastic.t_reached) <= 0.05, (rigid.t_reached, elastic.t_reached)
    pinned = rows[rows[:, col("t")] >= 0.1]
    assert np.all(pinned[:, col("throttle_cmd")] == 0.0)
    assert np.all(pinned[:, col("elevon_cmd")] == np.deg2rad(-20.0))


def _signal(names, rows, inputs, n, constants=()):
    """The first n rows of a recorded run as an FMPy input signal: recorded columns renamed to
    inputs, plus inputs held at constant values."""
    constants = dict(constants)
    dtype = [("time", np.float64)] + [(dst, np.float64) for _, dst in inputs] + \
        [(name, np.float64) for name in constants]
    sig = np.zeros(n, dtype=dtype)
    sig["time"] = rows[:n, names.index("t")]
    for src, dst in inputs:
        sig[dst] = rows[:n, names.index(src)]
    for name, value in constants.items():
        sig[name] = value
    return sig


REPLAY_S = 20.0


def test_controller_alone_replays_its_closed_loop_commands(ghv_csv, controller_fmu):
    # The controller alone in fmpy.simulate_fmu, its inputs scripted from the plant outputs
    # recorded by ghv run (M1, paper case): FMPy applies input k before the step from t_k, as
    # the Jacobi master does, so the commands must come out as in the closed loop.
    names, rows = ghv_csv("paper", "M1")
    c = CASES["paper"]
    n = int(round(REPLAY_S / c["step"])) + 1
    links = [(o, i) for src, o, i in cosim.CONNECTIONS if src == "plant"]
    outputs = ["throttle_cmd", "elevon_cmd", "V_star", "h_star", "kappa_X", "designs"]
    commands = {"V_ref": rows[0, names.index("V")] + c["dv"], "h_ref": rows[0, names.index("h")] + c["dh"]}
    res = simulate_fmu(controller_fmu, stop_time=REPLAY_S, output_interval=c["step"],
                       input=_signal(names, rows, links, n, commands), output=outputs,
                       start_values={"method": cosim.METHODS["M1"]})
    assert len(res) == n
    assert np.array_equal(res["time"], rows[:n, 0])
    for name in outputs:
        recorded = rows[:n, names.index(name)]
        assert _close(res[name], recorded, floor=_zero_crossing_floor(recorded)).all(), name


def test_plant_alone_replays_its_closed_loop_flight(ghv_csv, plant_fmu):
    # The open-loop unstable plant (+2.6 /s) alone, driven by the commands recorded in the
    # closed loop: only an exact replay stays on the recorded flight for 20 s.
    names, rows = ghv_csv("paper", "M1")
    c = CASES["paper"]
    n = int(round(REPLAY_S / c["step"])) + 1
    links = [(o, i) for src, o, i in cosim.CONNECTIONS if src == "controller"]
    outputs = ["V", "gamma", "h", "alpha", "q", "eta1", "eta2", "eta3"]
    res = simulate_fmu(plant_fmu, stop_time=REPLAY_S, output_interval=c["step"],
                       input=_signal(names, rows, links, n), output=outputs)
    assert len(res) == n
    for name in outputs:
        recorded = rows[:n, names.index(name)]
        assert _close(res[name], recorded, floor=_zero_crossing_floor(recorded)).all(), name
