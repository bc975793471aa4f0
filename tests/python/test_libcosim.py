"""The two FMUs in libcosim, the Open Simulation Platform's co-simulation engine (through its
Python binding libcosimpy), a master nobody here wrote: it loads PaperCase.ssp as `ghv pack`
writes it, with nothing said beside it (components, connections, the commands' parameter binding
and the step of the archive's OSP annotation), and flies the paper's case; the same flight
connected by hand from the two .fmu files.

libcosim keeps time in integer nanoseconds and gives the FMUs t_k = k·10⁷ ns converted to
seconds, and each step as the difference of two such times, where ghv computes t_k = k·h: the
grids differ in the last bits, so its flight is compared bit for bit with the
SSD-only master of ssp_master.py flown on libcosim's grid, and with `ghv run`'s to rounding.
"""

import math
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description
from libcosimpy import CosimConstants
from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

import cosim
import summary
from ssp_master import NS, OSP_STEP, SspMaster, system_structure

STEP_NS = 10_000_000
T_END_S = 400.0
N_STEPS = 40_000
# Outputs of both FMUs and two of the controller's locals (the identified model), which
# fmi-sim cannot record.
LOCALS = ["A_hat_12", "B_hat_12"]
COLUMNS = ["ElasticGHV.V", "ElasticGHV.h", "ElasticGHV.alpha_eff", "ElasticGHV.eta1",
           "AdaptivePIF.throttle_cmd", "AdaptivePIF.elevon_cmd", "AdaptivePIF.V_star",
           "AdaptivePIF.h_star", "AdaptivePIF.kappa_X"] + [f"AdaptivePIF.{n}" for n in LOCALS]
# libcosim's own messages at warning and above reach the test's output; its info and debug
# lines (every file it unpacks) do not.
log_output_level(CosimLogLevel.WARNING)


def from_archive(ssp):
    """libcosim's execution of the archive, with the algorithm and step it says."""
    # libcosimpy 0.0.6 crashes the process on an archive without an algorithm: make that a
    # failure of this test instead.
    assert system_structure(ssp).find(OSP_STEP, NS) is not None
    return CosimExecution.from_ssp_file(str(ssp))


def variables(execution, name):
    """The index of the slave `name` and, by variable name, libcosim's description of each of
    its variables."""
    index = execution.slave_index_from_instance_name(name)
    return index, {v.name.decode(): v for v in execution.slave_variables(index)}


def fly(execution):
    """Rows [t, *COLUMNS] after each of the paper case's steps, as libcosim's time-series
    observer records them."""
    observer = CosimObserver.create_time_series(buffer_size=N_STEPS + 1)
    assert execution.add_observer(observer)
    where = []
    for column in COLUMNS:
        component, name = column.split(".")
        index, described = variables(execution, component)
        where.append((index, described[name].reference))
        assert observer.start_time_series(index, described[name].reference, CosimVariableType.REAL)
    assert execution.simulate_until(round(T_END_S * 1e9)), execution.status()
    columns = []
    for index, reference in where:
        # From step 1: libcosimpy 0.0.6 takes a step number 0 for an empty slot, so a read
        # from step 0 loses the last sample.
        times, steps, values = observer.time_series_real_samples(index, reference, from_step=1,
                                                                 sample_count=N_STEPS)
        assert list(steps) == list(range(1, N_STEPS + 1))
        assert list(times) == [k * STEP_NS for k in range(1, N_STEPS + 1)]
        columns.append(values)
    # The row of t = 0 (the trim, before any step) is not among them: flights are compared
    # from the first step on.
    return np.column_stack([[k * STEP_NS / 1e9 for k in range(1, N_STEPS + 1)]] + columns)


@pytest.fixture(scope="module")
def reference(ssp):
    """The SSD-only master's flight on libcosim's time grid."""
    grid = [k * STEP_NS / 1e9 for k in range(N_STEPS + 1)]
    return SspMaster(ssp, system_structure(ssp)).fly(COLUMNS, grid=grid)


def assert_same_flight(flown, reference):
    assert flown.shape == reference[1:].shape
    differ = [name for i, name in enumerate(COLUMNS, start=1)
              if not np.array_equal(flown[:, i], reference[1:, i])]
    assert not differ, [
        f"{name} first differs at t = {flown[np.argmax(flown[:, i] != reference[1:, i]), 0]} s"
        for i, name in enumerate(COLUMNS, start=1) if name in differ]


def test_libcosim_sees_the_fmus_variables_as_their_model_descriptions_declare(ssp, plant_fmu,
                                                                             controller_fmu):
    execution = from_archive(ssp)
    assert execution.num_slaves() == 2
    for name, path in (("ElasticGHV", plant_fmu), ("AdaptivePIF", controller_fmu)):
        _, seen = variables(execution, name)
        declared = {v.name: v for v in read_model_description(path).modelVariables}
        assert set(seen) == set(declared), name
        for v in declared.values():
            causality = CosimVariableCausality(seen[v.name].causality).name
            assert (seen[v.name].reference, causality) == (
                v.valueReference, v.causality.replace("calculatedParameter",
                                                      "calculated_parameter").upper()), v.name


def test_libcosim_flies_the_paper_case_from_the_archive_alone(ssp, reference, ghv_bin, plant_fmu,
                                                              controller_fmu, tmp_path):
    # No step given: libcosim takes its algorithm and step from the archive's annotation.
    flown = fly(from_archive(ssp))
    assert_same_flight(flown, reference)
    # The paper's claims: V and h end on their commands, tracked within 1 %, |α| within 2°.
    v, h, alpha_eff = flown[:, 1], flown[:, 2], flown[:, 3]
    v_star, h_star = flown[:, 7], flown[:, 8]
    assert math.isclose(v[-1], 3326.0, rel_tol=1e-3) and math.isclose(h[-1], 33660.0, rel_tol=1e-3)
    assert np.max(np.abs(v - v_star)) < 0.01 * 3326.0
    assert np.max(np.abs(h - h_star)) < 0.01 * 33660.0
    assert np.degrees(np.max(np.abs(alpha_eff))) < 2.0
    # And ghv run's flight of the same case, on ghv's grid, to the grids' rounding.
    out = tmp_path / "ghv"
    subprocess.run([str(ghv_bin), "run", "--method", "m1", "--plant", plant_fmu,
                    "--controller", controller_fmu, "--record", ",".join(LOCALS),
                    "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    names, ghv = summary.read_csv(out / "M1.csv")
    want = ghv[1:, [names.index(c.split(".")[1]) for c in COLUMNS]]
    scale = np.ptp(want, axis=0)
    assert np.all(np.max(np.abs(flown[:, 1:] - want), axis=0) <= 1e-9 * scale)


def test_libcosim_flies_the_fmus_connected_by_hand_as_it_flies_the_archive(reference, plant_fmu,
                                                                            controller_fmu):
    execution = CosimExecution.from_step_size(STEP_NS)
    slaves = {"plant": CosimLocalSlave(plant_fmu, "ElasticGHV"),
              "controller": CosimLocalSlave(controller_fmu, "AdaptivePIF")}
    for slave in slaves.values():
        assert execution.add_local_slave(slave) >= 0
    described = {side: variables(execution, name)
                 for side, name in (("plant", "ElasticGHV"), ("controller", "AdaptivePIF"))}
    for src, output, inp in cosim.CONNECTIONS:
        dst = "controller" if src == "plant" else "plant"
        (i, out_vars), (j, in_vars) = described[src], described[dst]
        status = execution.connect_real_variables(i, out_vars[output].reference,
                                                  j, in_vars[inp].reference)
        assert status == CosimConstants.success, (output, inp)
    j, controller = described["controller"]
    for name, value in (("V_ref", 3326.0), ("h_ref", 33660.0)):
        assert execution.real_initial_value(j, controller[name].reference, value)
    assert_same_flight(fly(execution), reference)
