"""A third master nobody here wrote: `fmi-sim`, rust-fmi's single-FMU simulator from crates.io
(scripts/fmi-sim installs a pinned version into target/tools), runs each FMU alone and
must give the bits `ghv simulate` and `ghv run` give.

The two masters share no code: fmi-sim loads the FMU with its own unpacking, XML reading and
`fmi` crate bindings, keeps its results in Arrow arrays and writes its own CSV. They differ
where their schemes differ, and the tests are built around that, not around a tolerance:

- fmi-sim always passes its output interval h to `fmi2DoStep`, `ghv` passes t_{k+1} − t_k with
  t_k = k·h, so the grid is h = 2⁻⁷ s, where both are exact (but for the controller's default
  experiment at 0.01 s, whose trim inputs hold it at rest, so the rounding of h cannot enter);
- fmi-sim interpolates inputs linearly and takes the left value at a repeated time, `ghv` holds
  each row from its time on, so input changes are written as a repeated time halfway between
  grid points, where both set the same value at every point;
- both read a row before they set that time's inputs (FMI 2.0 §4.2.4), so even the outputs
  ModelStructure declares with direct inputs (the plant's forces, the controller's errors)
  agree everywhere.
"""

import csv
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description

import cosim
import summary

H = 2.0**-7  # s: a step both masters' grids hold exactly


def fmi_sim(fmi_sim_bin, fmu, work: pathlib.Path, *, interval, stop, table=None, sets=()):
    """(column names, rows) of one `fmi-sim co-simulation` of fmu, every output at every step;
    Booleans as 0/1, as ghv writes them."""
    out = work / "fmi-sim.csv"
    args = [str(fmi_sim_bin), "--model", str(fmu), "-o", str(out)]
    if table is not None:
        args += ["-i", str(table)]
    args += ["co-simulation", "--output-interval", repr(interval), "-f", repr(stop)]
    for name, value in dict(sets).items():
        args += ["--init-values", f"{name}={value!r}"]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, f"fmi-sim failed:\n{done.stderr[-2000:]}"
    with open(out, newline="") as f:
        reader = csv.reader(f)
        names = next(reader)
        cell = {"true": 1.0, "false": 0.0}
        rows = np.array([[cell[x] if x in cell else float(x) for x in r] for r in reader])
    return names, rows.reshape(-1, len(names))


def ghv_simulate(ghv_bin, fmu, work: pathlib.Path, *, step, stop, table=None, sets=()):
    out = work / "ghv.csv"
    args = [str(ghv_bin), "simulate", str(fmu), "--step", repr(step), "--t-end", repr(stop),
            "--out", str(out)]
    if table is not None:
        args += ["--input", str(table)]
    for name, value in dict(sets).items():
        args += ["--set", f"{name}={value!r}"]
    subprocess.run(args, check=True, capture_output=True)
    return summary.read_csv(out)


def write_halfway_table(path: pathlib.Path, names, first, changes):
    """An input table both masters read alike: the values `first` of the inputs `names` from
    0, then each (k, values) of `changes` in force from halfway between grid points k − 1 and
    k, written twice (left and right value) at that time, and a last row far ahead, so that no
    point lies beyond the table. Every cell is written as a float: fmi-sim infers a column's
    type from its text, and a column of whole numbers would read as integers."""
    now = list(first)
    rows = [[0.0, *now]]
    for k, values in changes:
        t = (k - 0.5) * H
        rows.append([t, *now])
        now = list(values)
        rows.append([t, *now])
    rows.append([1e6, *now])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", *names])
        for r in rows:
            w.writerow([repr(float(x)) for x in r])


def direct_outputs(fmu) -> dict:
    """Output name -> the inputs its ModelStructure entry lists among its dependencies, for the
    outputs that list any."""
    md = read_model_description(str(fmu))
    inputs_of = {u.variable.name: {d.name for d in (u.dependencies or []) if d.causality == "input"}
                 for u in md.outputs}
    return {name: inputs for name, inputs in inputs_of.items() if inputs}


def assert_same_bits(names_a, a, names_b, b):
    """Every cell equal to the bit."""
    assert names_a == names_b
    assert a.shape == b.shape
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    for j, name in enumerate(names_a):
        np.testing.assert_array_equal(a[:, j], b[:, j], err_msg=name)


@pytest.mark.parametrize("fmu_name, interval, stop", [
    # The open-loop vehicle leaves its aerodynamic fits at 18.8 s and is lost at 19.7 s, where
    # the plant ends the simulation (fmi2Terminated); fmi-sim then records the last point a
    # second time, which ghv does not, so the comparison stops before.
    ("ElasticGHV.fmu", H, 18.0),
    # The controller's default experiment: 40 000 redesigns, at rest on its own trim inputs.
    ("AdaptivePIF.fmu", 0.01, 400.0),
], ids=["plant", "controller"])
def test_each_fmu_alone_gives_the_same_bits_in_fmi_sim(fmi_sim_bin, ghv_bin, fmu_dir, tmp_path,
                                                       fmu_name, interval, stop):
    fmu = fmu_dir / fmu_name
    names, rows = fmi_sim(fmi_sim_bin, fmu, tmp_path, interval=interval, stop=stop)
    ghv_names, ghv_rows = ghv_simulate(ghv_bin, fmu, tmp_path, step=interval, stop=stop)
    assert len(rows) == round(stop / interval) + 1
    assert_same_bits(names, rows, ghv_names, ghv_rows)


# Each FMU under steps of its inputs from their start values (the trim), with one parameter set
# before initialisation: the plant under an elevon doublet and a throttle step (mild and short:
# the open-loop vehicle diverges), the controller
# under command steps and measurements that jump (so its errors, with direct feedthrough, move
# at once). Changes as (grid index, input, value).
STEPPED = {
    "plant": ("ElasticGHV.fmu", 2.0,
              [(32, "elevon", -0.1356), (64, "elevon", -0.1396), (96, "elevon", -0.1376),
               (128, "throttle", 0.065)],
              {"zeta1": 0.03}),
    "controller": ("AdaptivePIF.fmu", 30.0,
                   [(64, "V_ref", 3326.0), (640, "h_ref", 33660.0), (1280, "V", 3030.0),
                    (2560, "q", 0.001)],
                   {"lambda_id": 4.0}),
}


def start_values_of_inputs(fmu) -> dict:
    md = read_model_description(str(fmu))
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}


@pytest.mark.parametrize("case", STEPPED)
def test_inputs_stepped_between_grid_points_give_the_same_bits(fmi_sim_bin, ghv_bin, fmu_dir,
                                                               tmp_path, case):
    fmu_name, stop, changes, sets = STEPPED[case]
    fmu = fmu_dir / fmu_name
    inputs = start_values_of_inputs(fmu)

    def table_of(changes, work):
        now, steps = dict(inputs), []
        for k, name, value in changes:
            now[name] = value
            steps.append((k, list(now.values())))
        work.mkdir(exist_ok=True)
        write_halfway_table(work / "inputs.csv", list(inputs), list(inputs.values()), steps)
        return work / "inputs.csv"

    table = table_of(changes, tmp_path)
    names, rows = fmi_sim(fmi_sim_bin, fmu, tmp_path, interval=H, stop=stop, table=table,
                          sets=sets)
    ghv_names, ghv_rows = ghv_simulate(ghv_bin, fmu, tmp_path, step=H, stop=stop, table=table,
                                       sets=sets)
    # Both read a point's row before setting its inputs (FMI 2.0 §4.2.4 allows no read after
    # a set without a step between), so even the outputs depending directly on an input agree
    # where it changed: every value, to the bit.
    direct = direct_outputs(fmu)
    assert any(changed in depends_on for _, changed, _ in changes
               for depends_on in direct.values()), "outputs with direct inputs among those stepped"
    assert_same_bits(names, rows, ghv_names, ghv_rows)
    # ...and each step did reach the FMU at its point, neither before nor after: without it,
    # every row up to its point is the same, and the row after it is not.
    for i, (k, changed, _) in enumerate(changes):
        work = tmp_path / f"without-{i}"
        table = table_of(changes[:i] + changes[i + 1:], work)
        _, without = ghv_simulate(ghv_bin, fmu, work, step=H, stop=stop, table=table, sets=sets)
        assert np.array_equal(rows[:k + 1], without[:k + 1]), (changed, k)
        assert not np.array_equal(rows[k + 1], without[k + 1]), (changed, k)


REPLAY_S = 20.0


@pytest.fixture(scope="module")
def closed_loop(ghv_bin, plant_fmu, controller_fmu, tmp_path_factory):
    """(names, rows) of `ghv run --method m1` of the paper's case on the 2⁻⁷ s grid."""
    out = tmp_path_factory.mktemp("ghv-run-h7")
    subprocess.run([str(ghv_bin), "run", "--method", "m1", f"--step={H!r}",
                    f"--t-end={REPLAY_S!r}", "--plant", plant_fmu, "--controller",
                    controller_fmu, "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    return summary.read_csv(out / "M1.csv")


@pytest.mark.parametrize("fmu_name, source, state_output", [
    ("AdaptivePIF.fmu", "plant", "throttle_cmd"),
    ("ElasticGHV.fmu", "controller", "alpha"),
], ids=["controller", "plant"])
def test_each_fmu_alone_replays_the_closed_loop_bit_for_bit(fmi_sim_bin, fmu_dir, tmp_path,
                                                            closed_loop, fmu_name, source,
                                                            state_output):
    # Each FMU alone in fmi-sim, its inputs the other FMU's outputs as ghv run recorded them
    # (M1, paper case, 20 s): its outputs must be the closed loop's, bit for bit, the open-loop
    # unstable plant (+2.6 /s) included, and those with direct inputs (the plant's forces, the
    # controller's errors) too, whose inputs change at every point here: both masters read a
    # row before they set that point's inputs.
    names, rows = closed_loop
    assert rows[-1, 0] == REPLAY_S
    links = [(o, i) for src, o, i in cosim.CONNECTIONS if src == source]
    commands = {}
    if source == "plant":
        commands = {"V_ref": rows[0, names.index("V")] + 300.0,
                    "h_ref": rows[0, names.index("h")] + 3660.0}
    fmu = fmu_dir / fmu_name
    table = tmp_path / "replay.csv"
    col = [names.index(src) for src, _ in links]
    held = list(commands.values())
    write_halfway_table(table, [dst for _, dst in links] + list(commands),
                        [*rows[0, col], *held],
                        ((k, [*rows[k, col], *held]) for k in range(1, len(rows))))
    sim_names, sim_rows = fmi_sim(fmi_sim_bin, fmu, tmp_path, interval=H, stop=REPLAY_S,
                                  table=table)
    assert len(sim_rows) == len(rows)
    np.testing.assert_array_equal(sim_rows[:, 0], rows[:, 0])
    compared = sim_names[1:]
    assert state_output in compared and set(direct_outputs(fmu)) <= set(compared)
    for name in compared:
        np.testing.assert_array_equal(sim_rows[:, sim_names.index(name)],
                                      rows[:, names.index(name)], err_msg=name)
