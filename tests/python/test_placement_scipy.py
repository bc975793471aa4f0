"""Cross-check of the Rust robust pole placement (M1) against scipy.signal.place_poles(method='YT').

The Rust side runs through the `place_json` example of the pole-placement crate (JSON in, JSON
out). The paper's system in design coordinates comes from the controller crate's
`design_system` example (the initial model, augmented and scaled as the controller does).
"""

import json
import pathlib
import subprocess
import warnings

import numpy as np
import pytest
from scipy.signal import place_poles

GAIN_RTOL = 1e-8  # controller-spec §4: the cold design reproduces scipy's gain
# Random systems: the same algorithm, the same sweeps, but rounding in another order, which the
# sweeps amplify on the worse-conditioned systems (up to 3.5e-5 in gain and 2.2e-5 in κ₂ on
# these 60, the worst an n = 9 system with κ₂ ≈ 8.6e3; most agree to 1e-9), and scipy's LAPACK
# rounds by the kernels it picks for the CPU. The issue asks for κ₂ within 10 % of scipy's or
# better; both gain and κ₂ are held to 1e-3 here.
RANDOM_RTOL = 1e-3
RANDOM_SYSTEMS = 60
SCIPY_POLE_RTOL = 1e-4
CLOSED_LOOP_POLE_RTOL = 1e-8


@pytest.fixture(scope="module")
def place_json(repo_root, release_dir) -> pathlib.Path:
    subprocess.run(
        ["cargo", "build", "--release", "-p", "pole-placement", "--example", "place_json"],
        cwd=repo_root,
        check=True,
    )
    return release_dir / "examples" / "place_json"


@pytest.fixture(scope="module")
def paper_system(rust_example) -> dict:
    # The system the controller designs on, from its own code: a fallback to the rounded
    # matrices printed in plant-spec §8 would compare scipy with Rust on another system and
    # hide a broken example.
    return rust_example("ghv-controller", "design_system")


def _rust(exe: pathlib.Path, problem: dict) -> dict:
    run = subprocess.run([str(exe)], input=json.dumps(problem), capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def _scipy(a, b, poles, maxiter=30):
    return _scipy_and_convergence(a, b, poles, maxiter)[0]


def _scipy_and_convergence(a, b, poles, maxiter=30):
    """scipy's design, and whether its stopping test fired (scipy warns when it did not)."""
    with warnings.catch_warnings(record=True) as caught:
        # The stopping test never fires on the paper's system: 30 sweeps are scipy's design.
        warnings.simplefilter("always", UserWarning)
        ref = place_poles(a, b, poles, method="YT", maxiter=maxiter)
    return ref, not any("Convergence was not reached" in str(w.message) for w in caught)


def _kappa(x: np.ndarray) -> float:
    """κ₂ with each complex eigenvector scaled to unit norm (controller-spec §4)."""
    return float(np.linalg.cond(x / np.linalg.norm(x, axis=0)))


def _as_complex(pairs) -> np.ndarray:
    return np.array([complex(re, im) for re, im in pairs])


def _pole_error(achieved: np.ndarray, requested: np.ndarray) -> float:
    """Largest relative distance from each requested pole to the nearest achieved one."""
    return max(np.min(np.abs(achieved - r)) / abs(r) for r in requested)


# gain_rtol 0: scipy's iteration to the sweep; None: the default, which stops once the sweeps
# still to come would move the gain by less than 1e-11 (relative): at 13 of scipy's 30 sweeps
# on this system.
@pytest.mark.parametrize("maxiter, gain_rtol", [(1, None), (30, 0.0), (30, None)])
def test_paper_gain_equals_scipy(place_json, paper_system, maxiter, gain_rtol):
    a, b = np.array(paper_system["a"]), np.array(paper_system["b"])
    poles = _as_complex(paper_system["poles"])
    ref = _scipy(a, b, poles, maxiter)
    problem = {**paper_system, "method": "robust", "maxiter": maxiter}
    if gain_rtol is not None:
        problem["gain_rtol"] = gain_rtol
    got = _rust(place_json, problem)
    k = np.array(got["k"])
    rel = np.linalg.norm(k - ref.gain_matrix) / np.linalg.norm(ref.gain_matrix)
    assert rel <= GAIN_RTOL, f"relative gain difference {rel:.3e}"
    if maxiter == 1 or gain_rtol == 0.0:
        assert got["sweeps"] == maxiter
    else:
        assert got["converged"] and got["sweeps"] < maxiter, got["sweeps"]
    assert abs(got["kappa"] / _kappa(ref.X) - 1) < 1e-6


def test_paper_closed_loop_has_the_requested_poles(place_json, paper_system):
    a, b = np.array(paper_system["a"]), np.array(paper_system["b"])
    poles = _as_complex(paper_system["poles"])
    got = _rust(place_json, {**paper_system, "method": "robust"})
    achieved = np.linalg.eigvals(a - b @ np.array(got["k"]))
    assert _pole_error(achieved, poles) < 1e-8
    assert _pole_error(_as_complex(got["poles"]), poles) < 1e-8


def _random_problem(rng: np.random.Generator, inputs: int = 2):
    n = int(rng.integers(inputs + 1, 10))
    a = rng.standard_normal((n, n))
    b = rng.standard_normal((n, inputs))
    pairs = int(rng.integers(0, n // 2 + 1))
    upper = -rng.uniform(0.2, 3, pairs) + 1j * rng.uniform(0.2, 3, pairs)
    real = -rng.uniform(0.2, 5, n - 2 * pairs)
    return a, b, np.concatenate([real, upper, upper.conj()])


def test_random_systems_match_scipy_sweeps_gain_conditioning_and_poles(place_json):
    rng = np.random.default_rng(20240607)
    for trial in range(RANDOM_SYSTEMS):
        a, b, poles = _random_problem(rng)
        ref, scipy_converged = _scipy_and_convergence(a, b, poles)
        problem = {
            "a": a.tolist(),
            "b": b.tolist(),
            "poles": [[p.real, p.imag] for p in poles],
            "method": "robust",
        }
        # scipy's iteration to the sweep, without the stationarity stop.
        got = _rust(place_json, {**problem, "gain_rtol": 0.0})
        # scipy's stopping test (rtol 1e-3 on det X) fires after 2-8 sweeps on all but two of
        # these systems: the sweep count tells whether Rust stops where scipy does.
        assert got["sweeps"] == ref.nb_iter, f"trial {trial}: {got['sweeps']} sweeps vs scipy's {ref.nb_iter}"
        assert got["converged"] == scipy_converged, f"trial {trial}: converged {got['converged']}"
        kappa_ref = _kappa(ref.X)
        assert abs(got["kappa"] / kappa_ref - 1) <= RANDOM_RTOL, (
            f"trial {trial}: κ₂ {got['kappa']:.6g} vs scipy {kappa_ref:.6g}"
        )
        k = np.array(got["k"])
        rel = np.linalg.norm(k - ref.gain_matrix) / np.linalg.norm(ref.gain_matrix)
        assert rel <= RANDOM_RTOL, f"trial {trial}: relative gain difference {rel:.3e}"
        closed = a - b @ k
        # M1's eigenvectors are well conditioned, so the eigenvalues computed back from the gain
        # are the requested ones to near rounding (worst ≈ 6e-11 on these systems): 1e-8 flat.
        err = _pole_error(np.linalg.eigvals(closed), poles)
        assert err < CLOSED_LOOP_POLE_RTOL, f"trial {trial}: pole error {err:.3e}"
        # scipy's own X leaves residuals of ~1e-10 in eq. (20) on some of these systems, so its
        # poles are checked loosely: the same poles, not the same digits.
        theirs = _pole_error(np.linalg.eigvals(a - b @ ref.gain_matrix), poles)
        assert theirs < SCIPY_POLE_RTOL, f"trial {trial}: scipy pole error {theirs:.3e}"
        # The default design, which may stop before scipy's rule or sweep limit, keeps the gain.
        stopped = np.array(_rust(place_json, problem)["k"])
        rel = np.linalg.norm(stopped - ref.gain_matrix) / np.linalg.norm(ref.gain_matrix)
        assert rel <= RANDOM_RTOL, f"trial {trial}: default design's gain off by {rel:.3e}"


def test_three_input_one_sweep_gain_equals_scipy(place_json):
    """One sweep from the initial X is a smooth function of the data, so with m = 3 (rank-2
    update matrices of size 3 × 3) the Rust gain must match scipy's closely too."""
    rng = np.random.default_rng(7)
    for trial in range(20):
        a, b, poles = _random_problem(rng, inputs=3)
        ref = _scipy(a, b, poles, maxiter=1)
        problem = {
            "a": a.tolist(),
            "b": b.tolist(),
            "poles": [[p.real, p.imag] for p in poles],
            "method": "robust",
            "maxiter": 1,
        }
        k = np.array(_rust(place_json, problem)["k"])
        rel = np.linalg.norm(k - ref.gain_matrix) / np.linalg.norm(ref.gain_matrix)
        assert rel <= GAIN_RTOL, f"trial {trial}: relative gain difference {rel:.3e}"
