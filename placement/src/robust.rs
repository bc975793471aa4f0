//! M1 (robust) and M2b (unoptimised) designs: eigenvectors chosen in the spaces S_j (eq. 21),
//! gain by eq. (22), made in a [`Placer`] whose buffers are reused from design to design (as are
//! those of M2, `rank_one`).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::dense::copy_matrix;
use crate::dense::eigen::eigenvalues_in_place;
use crate::enclosure::Enclosure;
use crate::gain::{real_lambda, GainInputs, GainWorkspace};
use crate::input::{check_finite, check_multiplicity, check_system, OrderedPoles};
use crate::pole_spaces::{numerical_rank, Bases, InputBasis, PoleSpaces};
use crate::rank_one::RankOneWorkspace;
use crate::spectrum::{eigenvalues, sort_poles};
use crate::tits_yang::{Outcome, Sweeper};
use crate::{Design, PlaceError, RobustOptions, WarmStart};

/// M1: Kautsky–Nichols–Van Dooren with the Tits–Yang update, as scipy's
/// `place_poles(a, b, poles, method='YT', rtol, maxiter)`.
///
/// `warm`: the X of a previous design on a nearby system (same poles) replaces the initial
/// eigenvectors: the sweeps project its columns onto the new spaces S_j, so `maxiter = 1` is a
/// one-sweep redesign ([`WarmStart`]). Since no initial X is built from the spaces' bases then,
/// a warm design takes them in whatever orthonormal form is cheapest (from the PIF structure of
/// eq. 15–16 when B has n − m zero rows); a cold one takes scipy's, whose gain it reproduces.
/// With m = 1 or m = n there is no freedom to optimise and no sweep is done.
pub fn place_robust(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
    opts: &RobustOptions,
    warm: Option<WarmStart<'_>>,
) -> Result<Design, PlaceError> {
    let mut out = Design::empty();
    Placer::default().robust(a, b, poles, opts, warm, &mut out)?;
    Ok(out)
}

/// M2b: the robust design stopped before its first sweep (X = normalised sums of the S_j bases).
pub fn place_unoptimised(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex64],
) -> Result<Design, PlaceError> {
    let mut out = Design::empty();
    Placer::default().unoptimised(a, b, poles, &mut out)?;
    Ok(out)
}

/// The buffers of M1, M2b and M2 designs for one size (n states, m inputs). A design of the size
/// of the previous one, written into the `Design` of the previous one, allocates nothing (the
/// online redesign's case); a new size re-sizes the buffers. After an error the `Design`
/// written into holds no design: its entries are unspecified until the next success.
#[derive(Default)]
pub struct Placer {
    size: (usize, usize),
    buffers: Option<Buffers>,
}

pub(crate) struct Buffers {
    pub ordered: OrderedPoles,
    basis: InputBasis,
    spaces: PoleSpaces,
    sweeper: Sweeper,
    pub gain: GainWorkspace,
    enclosure: Enclosure,
    x: DMatrix<f64>,
    pub closed: DMatrix<f64>,
    pub rank_one: RankOneWorkspace,
}

impl Buffers {
    fn with_size(n: usize, m: usize) -> Self {
        Buffers {
            ordered: OrderedPoles::with_capacity(n),
            basis: InputBasis::with_size(n, m),
            spaces: PoleSpaces::with_size(n, m),
            sweeper: Sweeper::with_size(n, m),
            gain: GainWorkspace::with_size(n, m),
            enclosure: Enclosure::with_size(n),
            x: DMatrix::zeros(n, n),
            closed: DMatrix::zeros(n, n),
            rank_one: RankOneWorkspace::with_size(n),
        }
    }
}

impl Placer {
    /// A placer with its buffers sized for n states and m inputs, so that even its first
    /// design of that size allocates nothing. Sizes no system can have (m = 0 or m > n) size
    /// nothing: designs of that size are refused as [`PlaceError::Shape`] anyway.
    pub fn with_size(n: usize, m: usize) -> Self {
        let mut placer = Placer::default();
        if (1..=n).contains(&m) {
            placer.buffers(n, m);
        }
        placer
    }

    /// The buffers for n states and m inputs, new if the last design had another size.
    pub(crate) fn buffers(&mut self, n: usize, m: usize) -> &mut Buffers {
        if self.size != (n, m) {
            self.buffers = None;
            self.size = (n, m);
        }
        self.buffers.get_or_insert_with(|| Buffers::with_size(n, m))
    }

    /// [`place_robust`] into `out`.
    pub fn robust(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
        opts: &RobustOptions,
        warm: Option<WarmStart<'_>>,
        out: &mut Design,
    ) -> Result<(), PlaceError> {
        if opts.maxiter == 0
            || opts.rtol.is_nan()
            || opts.rtol > 1.0
            || opts.gain_rtol.is_nan()
            || opts.gain_rtol < 0.0
        {
            return Err(PlaceError::BadOptions(format!(
                "maxiter must be ≥ 1, rtol ≤ 1 and gain_rtol ≥ 0, got {opts:?}"
            )));
        }
        if let Some(w) = warm {
            let given = [Some(("warm X", w.x)), w.v.map(|v| ("warm V", v))];
            for (name, m) in given.into_iter().flatten() {
                if m.shape() != a.shape() {
                    return Err(PlaceError::Shape(format!(
                        "{name} is {}×{}, A is {}×{}",
                        m.nrows(),
                        m.ncols(),
                        a.nrows(),
                        a.ncols()
                    )));
                }
                check_finite(m.as_slice(), name)?;
            }
        }
        self.design(a, b, poles, warm, out, |spaces, sweeper, x, inputs| {
            sweeper.iterate(spaces, x, opts, inputs)
        })
    }

    /// [`place_unoptimised`] into `out`.
    pub fn unoptimised(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
        out: &mut Design,
    ) -> Result<(), PlaceError> {
        self.design(a, b, poles, None, out, |_, _, _, _| {
            Ok(Outcome {
                sweeps: 0,
                converged: false,
            })
        })
    }

    /// The common frame: checks, spaces S_j, initial X (scipy's, or a warm start's X, which
    /// lets the spaces take any bases and gives κ₂'s sweeps its V), `improve` (the sweeps, or
    /// nothing), gain, achieved poles.
    fn design(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        poles: &[Complex64],
        warm: Option<WarmStart<'_>>,
        out: &mut Design,
        improve: impl FnOnce(
            &PoleSpaces,
            &mut Sweeper,
            &mut DMatrix<f64>,
            GainInputs<'_>,
        ) -> Result<Outcome, PlaceError>,
    ) -> Result<(), PlaceError> {
        check_system(a, b)?;
        let (n, m) = b.shape();
        let w = self.buffers(n, m);
        w.ordered.order(poles, n)?;
        w.basis.factor(b)?;
        check_multiplicity(&w.ordered, m)?;
        out.fit(n, m);
        if m == n {
            return square_input(a, b, &w.ordered, out);
        }
        // With one input each eigenvector is fixed by its pole up to scale: a warm X from
        // another system would be kept unprojected (no sweep runs) and give a wrong gain.
        let warm = warm.filter(|_| m > 1);
        let bases = if warm.is_some() {
            Bases::Any
        } else {
            Bases::Scipy
        };
        w.spaces.compute(a, &w.basis, &w.ordered, bases)?;
        match warm {
            Some(start) => copy_matrix(&mut w.x, start.x),
            None => w.spaces.initial_x(&mut w.x),
        }
        let outcome = if m > 1 {
            let inputs = GainInputs {
                a,
                basis: &w.basis,
                poles: &w.ordered,
            };
            improve(&w.spaces, &mut w.sweeper, &mut w.x, inputs)?
        } else {
            Outcome {
                sweeps: 0,
                converged: true,
            }
        };
        let kappa_start = warm.and_then(|start| start.v);
        let kappa = w.gain.kappa(&w.x, w.ordered.real.len(), kappa_start)?;
        if kappa * n as f64 * f64::EPSILON >= 1.0 {
            // Every x_j ⟂ a left eigenvector w with wᵀB = 0 (eq. 21): singular X flags such a mode.
            return Err(uncontrollable_mode(a, b)?
                .map_or_else(|| singular_x(kappa), PlaceError::Uncontrollable));
        }
        // The sweeps end with an LU of this very X.
        let factored = (outcome.sweeps > 0).then(|| w.sweeper.lu_of_x());
        w.gain
            .gain(a, &w.basis, &w.x, factored, &w.ordered, &mut out.k)?;
        copy_matrix(&mut out.x, &w.x);
        out.kappa = kappa;
        copy_matrix(&mut out.v, w.gain.singular_vectors());
        out.sweeps = outcome.sweeps;
        out.converged = outcome.converged;
        // `gain` has refused a K that is not finite.
        closed_loop(a, b, &out.k, &mut w.closed);
        out.pole_bound = w
            .enclosure
            .enclose(a, b, &w.closed, &w.gain, &w.ordered, out);
        if out.pole_bound.is_some() {
            sort_poles(&mut out.poles);
            Ok(())
        } else {
            computed_poles(&mut w.closed, out)
        }
    }
}

fn singular_x(kappa: f64) -> PlaceError {
    PlaceError::Numerical(format!("eigenvector matrix X is singular (κ₂ = {kappa:e})"))
}

/// An eigenvalue μ of A failing the PBH test, rank [A − μI, B] < n, if there is one.
fn uncontrollable_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<Option<Complex64>, PlaceError> {
    let n = a.nrows();
    let m = b.ncols();
    for mu in eigenvalues(a)? {
        let mut pbh = DMatrix::<Complex64>::zeros(n, n + m);
        pbh.columns_mut(0, n)
            .copy_from(&(a.map(|v| Complex64::new(v, 0.0)) - DMatrix::identity(n, n) * mu));
        pbh.columns_mut(n, m)
            .copy_from(&b.map(|v| Complex64::new(v, 0.0)));
        if numerical_rank(pbh)? < n {
            return Ok(Some(mu));
        }
    }
    Ok(None)
}

/// m = n: B is invertible, X = I is optimal (κ₂ = 1) and K = B⁻¹ (A − Λ_r).
fn square_input(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ordered: &OrderedPoles,
    out: &mut Design,
) -> Result<(), PlaceError> {
    let n = a.nrows();
    out.k = b
        .clone()
        .lu()
        .solve(&(a - real_lambda(ordered)))
        .ok_or_else(|| PlaceError::Numerical("B is singular".into()))?;
    out.x.fill_with_identity();
    out.kappa = 1.0;
    out.v.fill_with_identity();
    out.sweeps = 0;
    out.converged = true;
    closed_loop_poles(a, b, &mut DMatrix::zeros(n, n), out)
}

/// Checks `out.k` and fills in the achieved poles eig(A − B K) by the QR algorithm, `closed`
/// (n × n) as scratch.
pub(crate) fn closed_loop_poles(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    closed: &mut DMatrix<f64>,
    out: &mut Design,
) -> Result<(), PlaceError> {
    if !out.k.as_slice().iter().all(|v| v.is_finite()) {
        return Err(PlaceError::Numerical("gain is not finite".into()));
    }
    closed_loop(a, b, &out.k, closed);
    computed_poles(closed, out)
}

/// `out.poles` = eig(`closed`) by the QR algorithm (`closed` is overwritten).
fn computed_poles(closed: &mut DMatrix<f64>, out: &mut Design) -> Result<(), PlaceError> {
    out.pole_bound = None;
    let n = closed.nrows();
    eigenvalues_in_place(closed.as_mut_slice(), n, &mut out.poles)?;
    sort_poles(&mut out.poles);
    Ok(())
}

/// A − B K into `closed` (n × n).
pub(crate) fn closed_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    closed: &mut DMatrix<f64>,
) {
    copy_matrix(closed, a);
    closed.gemm(-1.0, b, k, 1.0);
}
