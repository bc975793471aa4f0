"""The win64 binaries of the FMUs: `ghv.exe`, the master cross-built for Windows by
scripts/portable, loads each FMU's `binaries/win64` library under Wine and flies the paper's
case as the Linux `ghv` flies it from `binaries/linux64`.

The two flights are not bit for bit the same: the elementary functions of the Windows build
(sin and cos from MinGW-w64's own library, exp, pow and others from msvcrt, here Wine's)
round differently from glibc's in the last bit, and the closed loop carries that on. They must agree to rounding: every recorded variable within 1e-8
of its column's largest magnitude, every figure of the summary to 1e-9.

scripts/test sets GHV_WIN_GHV (ghv.exe) and WINEPATH (the folder of the Wine stand-in of
tests/c/bcryptprimitives.c); run without it the tests are skipped, since they need the cross-build and Wine.
"""

import csv
import json
import os
import pathlib
import shutil
import subprocess
import zipfile

import pytest

FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"


@pytest.fixture(scope="module")
def win_ghv() -> pathlib.Path:
    if "GHV_WIN_GHV" not in os.environ:
        pytest.skip("GHV_WIN_GHV not set: scripts/test cross-builds ghv.exe and installs Wine")
    assert shutil.which("wine"), "wine is not installed"
    return pathlib.Path(os.environ["GHV_WIN_GHV"])


@pytest.fixture(scope="module")
def wine(win_ghv, tmp_path_factory):
    """wine(args, cwd): ghv.exe's completed process, in a Wine prefix of its own."""
    env = dict(os.environ, WINEPREFIX=str(tmp_path_factory.mktemp("wineprefix")),
               WINEDEBUG="-all", GHV_FONT=FONT)

    def run(args, cwd):
        return subprocess.run(["wine", str(win_ghv), *args], cwd=cwd, env=env,
                              capture_output=True, text=True, timeout=600)

    return run


def test_each_fmu_carries_both_platforms_and_the_runtime_notice(fmu_dir):
    for model in ["ElasticGHV", "AdaptivePIF"]:
        with zipfile.ZipFile(fmu_dir / f"{model}.fmu") as z:
            assert z.read(f"binaries/linux64/{model}.so")[:4] == b"\x7fELF"
            assert z.read(f"binaries/win64/{model}.dll")[:2] == b"MZ"
            entry = z.read("documentation/licenses/license.txt").decode()
            assert f"binaries/win64/{model}.dll" in entry, entry
            assert "mingw-w64-runtime" in entry, entry
            notice = z.read("documentation/licenses/third-party/mingw-w64-runtime/copyright")
            assert b"mingw-w64" in notice


def test_ghv_exe_reads_the_fmu_and_names_its_platforms(wine, plant_fmu, tmp_path):
    done = wine(["info", plant_fmu], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Platforms     linux64, win64" in done.stdout, done.stdout


def _rows(path: pathlib.Path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


def test_the_windows_libraries_fly_the_paper_case_as_the_linux_ones(
        wine, ghv_bin, plant_fmu, controller_fmu, tmp_path):
    args = ["run", "--method", "m1", "--plant", plant_fmu, "--controller", controller_fmu]
    done = wine([*args, "--out", "win"], tmp_path)
    assert done.returncode == 0, done.stderr
    linux = subprocess.run([str(ghv_bin), *args, "--out", "linux"], cwd=tmp_path,
                           capture_output=True, text=True)
    assert linux.returncode == 0, linux.stderr
    # The same verdicts on the same claims (the measured figures beneath them are compared
    # below: the damped modes' ratios, of vibrations died out to rounding, differ in their
    # second digit).
    def verdicts(out):
        lines = out.splitlines()[1:]
        return [line for line in lines if line[:1].isalpha() and "results" not in line]
    assert verdicts(done.stdout) == verdicts(linux.stdout), done.stdout
    assert len(verdicts(done.stdout)) == 8, done.stdout

    head, win_rows = _rows(tmp_path / "win" / "M1.csv")
    linux_head, linux_rows = _rows(tmp_path / "linux" / "M1.csv")
    assert head == linux_head and len(win_rows) == len(linux_rows) == 40_001
    for j, name in enumerate(head):
        scale = max(abs(r[j]) for r in linux_rows)
        worst = max(abs(a[j] - b[j]) for a, b in zip(win_rows, linux_rows))
        assert worst <= 1e-8 * scale, f"{name}: {worst} of {scale}"

    win = json.loads((tmp_path / "win" / "summary.json").read_text())["runs"]["M1"]
    lin = json.loads((tmp_path / "linux" / "summary.json").read_text())["runs"]["M1"]
    assert win.keys() == lin.keys()
    # A final error is a difference of nearly equal numbers: compared against its maximum.
    near = {"v_err_final": 1e-9 * lin["v_err_max"], "h_err_final": 1e-9 * lin["h_err_max"]}
    for key, value in lin.items():
        if key == "wall_s":
            continue
        if isinstance(value, (float, list)):
            assert win[key] == pytest.approx(value, rel=1e-9, abs=near.get(key, 0.0)), key
        else:
            assert win[key] == value, key
    assert win["stable"] and win["designs"] == 40_000
