//! Checks of the caller's matrices and poles, and the pole order all designs use.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::PlaceError;

/// The requested poles in scipy's YT order: real ones ascending, then each complex pair with its
/// Im < 0 member first (pairs sorted by that member, real part then imaginary part).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OrderedPoles {
    /// Real poles, ascending.
    pub real: Vec<f64>,
    /// The Im > 0 member a + ib of each pair, in pair order.
    pub upper: Vec<Complex64>,
}

impl OrderedPoles {
    pub fn len(&self) -> usize {
        self.real.len() + 2 * self.upper.len()
    }

    /// All poles, a pair as (a − ib, a + ib).
    pub fn listed(&self) -> Vec<Complex64> {
        let reals = self.real.iter().map(|&r| Complex64::new(r, 0.0));
        let pairs = self.upper.iter().flat_map(|&p| [p.conj(), p]);
        reals.chain(pairs).collect()
    }
}

/// Requires a finite square A (n × n), a finite B (n × m) with 1 ≤ m ≤ n.
pub(crate) fn check_system(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<(), PlaceError> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n {
        return Err(PlaceError::Shape(format!(
            "A must be square and non-empty, got {}×{}",
            a.nrows(),
            a.ncols()
        )));
    }
    if b.nrows() != n || b.ncols() == 0 || b.ncols() > n {
        return Err(PlaceError::Shape(format!(
            "B must be {n}×m with 1 ≤ m ≤ {n}, got {}×{}",
            b.nrows(),
            b.ncols()
        )));
    }
    check_finite(a, "A")?;
    check_finite(b, "B")
}

pub(crate) fn check_finite(m: &DMatrix<f64>, name: &'static str) -> Result<(), PlaceError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PlaceError::NonFinite(name))
    }
}

/// Pairs the complex poles exactly (as scipy does, no tolerance) and orders them.
pub(crate) fn order_poles(poles: &[Complex64], n: usize) -> Result<OrderedPoles, PlaceError> {
    if poles.len() != n {
        return Err(PlaceError::Shape(format!(
            "{} poles requested for {n} states",
            poles.len()
        )));
    }
    if poles.iter().any(|p| !p.re.is_finite() || !p.im.is_finite()) {
        return Err(PlaceError::NonFinite("poles"));
    }
    let mut real: Vec<f64> = poles.iter().filter(|p| p.im == 0.0).map(|p| p.re).collect();
    real.sort_by(f64::total_cmp);
    let mut lower: Vec<Complex64> = poles.iter().filter(|p| p.im < 0.0).copied().collect();
    lower.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let mut unmatched: Vec<Complex64> = poles.iter().filter(|p| p.im > 0.0).copied().collect();
    let mut upper = Vec::with_capacity(lower.len());
    for p in lower {
        let at = unmatched
            .iter()
            .position(|&q| q == p.conj())
            .ok_or(PlaceError::UnpairedComplex(p))?;
        upper.push(unmatched.swap_remove(at));
    }
    if let Some(&p) = unmatched.first() {
        return Err(PlaceError::UnpairedComplex(p));
    }
    Ok(OrderedPoles { real, upper })
}

/// A pole may appear at most rank(B) times: each copy needs its own eigenvector in the
/// m-dimensional space S_j.
pub(crate) fn check_multiplicity(poles: &OrderedPoles, rank_b: usize) -> Result<(), PlaceError> {
    let listed = poles.listed();
    match listed
        .iter()
        .find(|&&p| listed.iter().filter(|&&q| q == p).count() > rank_b)
    {
        Some(&p) => Err(PlaceError::RepeatedPole(p, rank_b)),
        None => Ok(()),
    }
}
