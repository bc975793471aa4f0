"""A master that flies an SSP archive from what it says alone, on FMPy's FMU2Slave: the reference
the SSP tests compare other masters' flights of PaperCase.ssp with (test_ssp.py, test_libcosim.py).
"""

import shutil
import zipfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import find_components, get_connections, read_ssd
from lxml import etree

import cosim

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}


# Where each tool's SSP importer reads the communication step (SSP 1.0 has no field for it).
OMS_STEP = ("ssd:System/ssd:Annotations/ssc:Annotation[@type='org.openmodelica']"
            "/oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster")
OSP_STEP = ("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation"
            "[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm")


def system_structure(ssp_path):
    """The archive's SystemStructure.ssd as an lxml tree."""
    with zipfile.ZipFile(ssp_path) as z:
        return etree.fromstring(z.read("SystemStructure.ssd"))


class SspMaster:
    """Flies an SSP from what it says alone: its components, connections (as FMPy resolves
    them), inline parameter sets (set before initialisation, where SSP applies them: the
    commands are inputs, which these FMUs take then, as OMSimulator, FMPy and libcosim set
    them), stop time and fixed step (read from `tree`, the SSD: FMPy 0.3 reads neither).
    Fixed-step Jacobi, by default on the grid of cosim.time_grid (ghv's); the connections are
    propagated in Initialization Mode, after it and after every step."""

    def __init__(self, ssp_path, tree):
        ssd = read_ssd(str(ssp_path))
        self.dirs = [extract(str(ssp_path))]
        self.slaves = {}
        for c in find_components(ssd.system):
            md = read_model_description(f"{self.dirs[0]}/{c.source}")
            self.dirs.append(extract(f"{self.dirs[0]}/{c.source}"))
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dirs[-1],
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=c.name)
            variables = {v.name: v for v in md.modelVariables}
            values = [(variables[p.name].valueReference, float(p.value))
                      for b in c.parameterBindings for s in b.parameterValues for p in s.parameters]
            self.slaves[c.name] = (fmu, variables, values)
        self.links = [(self.slaves[a.parent.name], a.name, self.slaves[b.parent.name], b.name)
                      for a, b in get_connections(ssd.system)]
        self.t_end = float(tree.find("ssd:DefaultExperiment", NS).get("stopTime"))
        self.step = float(tree.find(OMS_STEP, NS).get("stepSize"))

    def propagate(self):
        for (src, src_vars, _), out, (dst, dst_vars, _), inp in self.links:
            dst.setReal([dst_vars[inp].valueReference], src.getReal([src_vars[out].valueReference]))

    def fly(self, names, grid=None):
        """Rows [t, *names] at every communication point; names as `Component.variable`. `grid`,
        the communication points from 0 to the stop time, replaces ghv's."""
        where = [(self.slaves[n.split(".")[0]], n.split(".")[1]) for n in names]

        def row(t):
            return [t] + [fmu.getReal([variables[v].valueReference])[0]
                          for (fmu, variables, _), v in where]

        for fmu, _, values in self.slaves.values():
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0, stopTime=self.t_end)
            for vr, value in values:
                fmu.setReal([vr], [value])
        for fmu, _, _ in self.slaves.values():
            fmu.enterInitializationMode()
        self.propagate()
        for fmu, _, _ in self.slaves.values():
            fmu.exitInitializationMode()
        self.propagate()
        t = cosim.time_grid(self.t_end, self.step)[1] if grid is None else grid
        rows = [row(t[0])]
        for k in range(len(t) - 1):
            for fmu, _, _ in self.slaves.values():
                fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=t[k + 1] - t[k])
            self.propagate()
            rows.append(row(t[k + 1]))
        for fmu, _, _ in self.slaves.values():
            fmu.terminate()
            fmu.freeInstance()
        for d in self.dirs:
            shutil.rmtree(d, ignore_errors=True)
        return np.array(rows)
