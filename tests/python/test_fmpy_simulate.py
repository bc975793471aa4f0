"""`ghv simulate` against FMPy's `simulate_fmu` on an FMU neither of them produced: the C lag of
tests/c/lag.c, built here with gcc. Both masters step it on the same grid under the same held
input, and both end where the slave ends the simulation (fmi2Terminated), so their results
must be the same numbers."""

import csv
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

# u steps at grid points, written twice at each step (left and right value): FMPy reads a
# table linearly interpolated with events at repeated times, ghv holds each row until the next;
# on this table both hold u constant over every step.
U_TABLE = [(0.0, 1.0), (0.5, 1.0), (0.5, -2.0), (0.73, -2.0), (0.73, 0.25), (1.2, 0.25)]


@pytest.fixture(scope="module")
def lag_fmu(tmp_path_factory, repo_root) -> pathlib.Path:
    work = tmp_path_factory.mktemp("lag")
    so = work / "Lag.so"
    subprocess.run(
        ["gcc", "-shared", "-fPIC", "-O2", "-o", str(so), str(repo_root / "tests/c/lag.c"), "-lm"],
        check=True,
    )
    fmu = work / "Lag.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(repo_root / "tests/c/lag.xml", "modelDescription.xml")
        z.write(so, "binaries/linux64/Lag.so")
    return fmu


def ghv_simulate(ghv_bin, fmu, work: pathlib.Path, sets: dict, t_end: float, step: float):
    table = work / "u.csv"
    table.write_text("time,u\n" + "".join(f"{t!r},{u!r}\n" for t, u in U_TABLE))
    out = work / "ghv.csv"
    args = [str(ghv_bin), "simulate", str(fmu), "--input", str(table), "--out", str(out)]
    for name, value in sets.items():
        args += ["--set", f"{name}={value!r}"]
    args += ["--t-end", repr(t_end), "--step", repr(step)]
    subprocess.run(args, check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "y"]
    return np.array([[float(c) for c in r] for r in rows[1:]])


def fmpy_simulate(fmu, sets: dict, t_end: float, step: float):
    signal = np.array(U_TABLE, dtype=[("time", np.float64), ("u", np.float64)])
    res = simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        start_values=sets,
        input=signal,
        stop_time=t_end,
        output_interval=step,
        output=["y"],
    )
    return np.column_stack([res["time"], res["y"]])


def test_the_lag_validates(lag_fmu):
    assert validate_fmu(str(lag_fmu)) == []


@pytest.mark.parametrize(
    "sets",
    [{"tau": 0.3, "y0": 0.5}, {"tau": 0.3, "y0": 0.5, "end_at": 0.555}],
    ids=["to the stop time", "ended by the slave"],
)
def test_ghv_and_fmpy_give_the_same_result(ghv_bin, lag_fmu, tmp_path, sets):
    ghv = ghv_simulate(ghv_bin, lag_fmu, tmp_path, sets, t_end=1.2, step=0.01)
    fmpy = fmpy_simulate(lag_fmu, sets, t_end=1.2, step=0.01)
    last = sets.get("end_at", 1.2)
    assert ghv[-1, 0] == pytest.approx(last, abs=1e-12)
    assert ghv.shape == fmpy.shape
    # The same grid, computed from k in both, the same steps, the same held input: the same
    # bits.
    np.testing.assert_array_equal(ghv, fmpy)
