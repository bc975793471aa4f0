"""Shared fixtures of the Python suite: the packed FMUs, the `ghv` binary and the fmi-sim master.

`scripts/test` builds everything and packs the FMUs into target/fmus, passing the paths in
GHV_FMU_DIR and GHV_BIN, and installs the third-party master fmi-sim, passing GHV_FMI_SIM. Run
alone (`pytest tests/python`), the suite builds, packs and installs them itself, so a stale FMU
is never tested by accident.
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _target_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    """The repository's root folder, where the suite builds and finds its sources."""
    return ROOT


@pytest.fixture(scope="session")
def release_dir() -> pathlib.Path:
    """Cargo's release folder (under CARGO_TARGET_DIR when it is set), where builds land."""
    return _target_dir() / "release"


@pytest.fixture(scope="session")
def ghv_bin(release_dir) -> pathlib.Path:
    if "GHV_BIN" in os.environ:
        return pathlib.Path(os.environ["GHV_BIN"])
    subprocess.run(["cargo", "build", "--release", "--workspace"], cwd=ROOT, check=True)
    return release_dir / "ghv"


@pytest.fixture(scope="session")
def fmi_sim_bin() -> pathlib.Path:
    """rust-fmi's fmi-sim, installed by scripts/fmi-sim (the pinned version) unless given."""
    if "GHV_FMI_SIM" in os.environ:
        return pathlib.Path(os.environ["GHV_FMI_SIM"])
    done = subprocess.run([str(ROOT / "scripts" / "fmi-sim")], check=True, capture_output=True,
                          text=True)
    return pathlib.Path(done.stdout.strip())


@pytest.fixture(scope="session")
def fmu_dir(ghv_bin, tmp_path_factory) -> pathlib.Path:
    if "GHV_FMU_DIR" in os.environ:
        return pathlib.Path(os.environ["GHV_FMU_DIR"])
    out = tmp_path_factory.mktemp("fmus")
    subprocess.run([str(ghv_bin), "pack", "--out", str(out)], check=True)
    return out


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> str:
    return str(fmu_dir / "ElasticGHV.fmu")


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir) -> str:
    return str(fmu_dir / "AdaptivePIF.fmu")


@pytest.fixture(scope="session")
def ssp(fmu_dir) -> pathlib.Path:
    """PaperCase.ssp, the closed loop `ghv pack` writes beside the FMUs."""
    return fmu_dir / "PaperCase.ssp"


@pytest.fixture(scope="session")
def rust_example():
    """run(package, example): the JSON an example of the workspace prints. A failing example is
    a test failure, never a reason to compare against something else."""

    def run(package: str, example: str):
        done = subprocess.run(
            ["cargo", "run", "--release", "-q", "-p", package, "--example", example],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, f"{example} example failed:\n{done.stderr}"
        return json.loads(done.stdout)

    return run
