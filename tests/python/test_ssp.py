"""PaperCase.ssp (`ghv pack`), the paper's closed loop as an SSP 1.0 archive: FMPy reads it and
validates it against the SSP schemas it ships, its connectors and units are the FMUs', and a
master that knows only what the archive says (its components, connections, parameter binding,
stop time and step) flies the very flight of `ghv run`; FMPy's own SSP master flies the paper's
case from it too.
"""

import math
import pathlib
import subprocess
import zipfile

import fmpy.ssp
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, get_connections, read_ssd
from lxml import etree

import cosim
import summary
from ssp_master import NS, OMS_STEP, OSP_STEP, SspMaster, system_structure

SIDES = {"plant": "ElasticGHV", "controller": "AdaptivePIF"}
BASE_UNITS = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"]


@pytest.fixture(scope="module")
def ssd(ssp):
    """FMPy's reading, after its validation against SystemStructureDescription.xsd."""
    return read_ssd(str(ssp), validate=True)


@pytest.fixture(scope="module")
def tree(ssp):
    return system_structure(ssp)


@pytest.fixture(scope="module")
def embedded(ssp, tmp_path_factory):
    """component name -> path of the FMU the archive holds for it."""
    out = tmp_path_factory.mktemp("ssp")
    with zipfile.ZipFile(ssp) as z:
        z.extractall(out)
    return {name: out / "resources" / f"{name}.fmu" for name in SIDES.values()}


def test_fmpy_reads_a_valid_system_of_the_two_fmus(ssd, tree):
    assert ssd.version == "1.0"
    components = {c.name: c for c in find_components(ssd.system)}
    assert set(components) == set(SIDES.values())
    for name, c in components.items():
        assert c.source == f"resources/{name}.fmu"
        assert c.type == "application/x-fmu-sharedlibrary"
    # FMPy 0.3 does not read DefaultExperiment.
    (experiment,) = tree.findall("ssd:DefaultExperiment", NS)
    assert float(experiment.get("startTime")) == 0.0
    assert float(experiment.get("stopTime")) == 400.0


def test_the_archive_holds_the_fmus_ghv_packs(embedded, plant_fmu, controller_fmu):
    for name, packed in ((SIDES["plant"], plant_fmu), (SIDES["controller"], controller_fmu)):
        assert embedded[name].read_bytes() == open(packed, "rb").read(), name


def test_connections_are_the_interfaces(ssd):
    # FMPy resolves every connected input to its source; cosim.CONNECTIONS is the table both
    # masters of the suite fly.
    got = {(a.parent.name, a.name, b.parent.name, b.name) for a, b in get_connections(ssd.system)}
    other = {"plant": SIDES["controller"], "controller": SIDES["plant"]}
    want = {(SIDES[src], out, other[src], inp) for src, out, inp in cosim.CONNECTIONS}
    assert got == want


def test_connectors_are_the_fmus_outputs_and_connected_inputs(tree, embedded):
    connected = {(inp, src) for src, _, inp in cosim.CONNECTIONS}
    for side, name in SIDES.items():
        md = read_model_description(str(embedded[name]))
        variables = {v.name: v for v in md.modelVariables}
        component = tree.find(f"ssd:System/ssd:Elements/ssd:Component[@name='{name}']", NS)
        connectors = component.findall("ssd:Connectors/ssd:Connector", NS)
        names = [c.get("name") for c in connectors]
        outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        inputs = [v.name for v in md.modelVariables
                  if v.causality == "input" and any(i == v.name and s != side for i, s in connected)]
        assert sorted(names) == sorted(outputs + inputs), name
        for c in connectors:
            v = variables[c.get("name")]
            assert c.get("kind") == v.causality, v.name
            (typed,) = list(c)
            assert etree.QName(typed).localname == v.type, v.name
            assert typed.get("unit") == v.unit, v.name
            assert c.get("description") == v.description, v.name


def test_units_are_the_fmus_definitions(tree, embedded):
    defined = {}
    for name in SIDES.values():
        md = read_model_description(str(embedded[name]))
        for u in md.unitDefinitions:
            base = u.baseUnit
            defined[u.name] = ([getattr(base, b) for b in BASE_UNITS], base.factor, base.offset)
    used = {t.get("unit") for t in tree.iterfind(".//ssd:Connector/*", NS)} - {None}
    units = {}
    for u in tree.findall("ssd:Units/ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        units[u.get("name")] = ([int(b.get(x, "0")) for x in BASE_UNITS],
                                float(b.get("factor", "1")), float(b.get("offset", "0")))
    assert set(units) == used
    for name, definition in units.items():
        assert definition == defined[name], name


def test_the_commands_are_the_paper_case_bound_as_a_valid_parameter_set(tree, embedded, ssp):
    plant = {v.name: v for v in read_model_description(str(embedded[SIDES["plant"]])).modelVariables}
    (parameter_set,) = tree.findall(
        f"ssd:System/ssd:Elements/ssd:Component[@name='{SIDES['controller']}']"
        "/ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet", NS)
    # The SSD schema takes inline content laxly: the parameter set's own schema checks it.
    schemas = pathlib.Path(fmpy.ssp.__file__).parent / "schema"
    schema = etree.XMLSchema(etree.parse(str(schemas / "SystemStructureParameterValues.xsd")))
    schema.assertValid(etree.ElementTree(parameter_set))
    values = {p.get("name"): (float(p.find("ssv:Real", NS).get("value")), p.find("ssv:Real", NS).get("unit"))
              for p in parameter_set.findall("ssv:Parameters/ssv:Parameter", NS)}
    assert values == {
        "V_ref": (float(plant["V0"].start) + 300.0, "m/s"),
        "h_ref": (float(plant["h0"].start) + 3660.0, "m"),
    }
    assert values["V_ref"][0] == 3326.0 and values["h_ref"][0] == 33660.0
    # SSV §6.3.1: a value's unit is one its parameter set defines.
    defined = {u.get("name") for u in parameter_set.iterfind("ssv:Units/ssc:Unit", NS)}
    assert {unit for _, unit in values.values()} <= defined


def test_the_step_is_the_papers_in_omsimulators_and_libcosims_annotations(tree):
    (master,) = tree.findall(OMS_STEP, NS)
    assert float(master.get("stepSize")) == 0.01
    # OMSimulator's importer refuses the annotation without the master's name, and reads a
    # tolerance left out as 0.
    assert master.get("description") == "oms-ma"
    assert float(master.get("relativeTolerance")) > 0.0
    # libcosim reads its algorithm from the default experiment (test_libcosim.py flies it).
    (algorithm,) = tree.findall(OSP_STEP, NS)
    assert float(algorithm.get("baseStepSize")) == 0.01


def test_a_master_reading_only_the_ssp_flies_ghv_runs_flight(ssp, tree, ghv_bin, plant_fmu,
                                                                controller_fmu, tmp_path):
    # ghv run with no case options flies the paper's case with M1 (method's default): the
    # archive must say everything that takes, the trim copies included (none at the default
    # condition), so the two flights are the same doubles.
    out = tmp_path / "ghv"
    subprocess.run([str(ghv_bin), "run", "--method", "m1", "--plant", plant_fmu,
                    "--controller", controller_fmu, "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    names, ghv = summary.read_csv(out / "M1.csv")
    columns = {"ElasticGHV.V": "V", "ElasticGHV.h": "h", "ElasticGHV.alpha_eff": "alpha_eff",
               "ElasticGHV.eta1": "eta1", "AdaptivePIF.throttle_cmd": "throttle_cmd",
               "AdaptivePIF.elevon_cmd": "elevon_cmd", "AdaptivePIF.kappa_X": "kappa_X"}
    flown = SspMaster(ssp, tree).fly(list(columns))
    want = ghv[:, [names.index("t")] + [names.index(c) for c in columns.values()]]
    assert flown.shape == want.shape
    assert np.array_equal(flown, want), [
        f"{name} first differs at t = {want[int(np.argmax(flown[:, i + 1] != want[:, i + 1])), 0]}"
        for i, name in enumerate(columns) if not np.array_equal(flown[:, i + 1], want[:, i + 1])]
    # And it is the paper's flight: V and h end on their commands.
    assert math.isclose(flown[-1, 1], 3326.0, rel_tol=1e-2)
    assert math.isclose(flown[-1, 2], 33660.0, rel_tol=1e-2)


def test_fmpys_own_ssp_master_flies_the_paper_case(ssd, tree, ssp):
    # FMPy 0.3's simulate_ssp applies only the parameter set it is given, by hierarchical name,
    # not the SSD's bindings, and reads neither the stop time nor the step: it gets those. It starts every connection at 0, so its first
    # step is flown on zero commands while the controller holds its output on a measured
    # V = 0 (with a warning); the loop must recover from that and track.
    bound = ParameterSet(name="from the SSD", parameters=[
        Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
        for c in find_components(ssd.system) for b in c.parameterBindings
        for s in b.parameterValues for p in s.parameters])
    assert len(bound.parameters) == 2
    stop = float(tree.find("ssd:DefaultExperiment", NS).get("stopTime"))
    step = float(tree.find(OMS_STEP, NS).get("stepSize"))
    result = simulate_ssp(str(ssp), stop_time=stop, step_size=step, parameter_set=bound)
    # It accumulates its time (and records it before each step): the last row is near stop.
    assert result["time"][-1] >= stop - 1.5 * step
    v, h = result["ElasticGHV.V"], result["ElasticGHV.h"]
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(h))
    # The paper's claims: tracking within 1 % of the command, |α| within 2°.
    assert abs(v[-1] - 3326.0) < 0.01 * 3326.0
    assert abs(h[-1] - 33660.0) < 0.01 * 33660.0
    assert np.max(np.abs(v - result["AdaptivePIF.V_star"])) < 0.01 * 3326.0
    assert np.max(np.abs(h - result["AdaptivePIF.h_star"])) < 0.01 * 33660.0
    assert np.degrees(np.max(np.abs(result["ElasticGHV.alpha_eff"]))) < 2.0
