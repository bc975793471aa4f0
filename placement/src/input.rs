//! Checks of the caller's matrices and poles, and the pole order all designs use.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::PlaceError;

/// The requested poles in scipy's YT order: real ones ascending, then each complex pair with its
/// Im < 0 member first (pairs sorted by that member, real part then imaginary part).
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct OrderedPoles {
    /// Real poles, ascending.
    pub real: Vec<f64>,
    /// The Im > 0 member a + ib of each pair, in pair order.
    pub upper: Vec<Complex64>,
    /// Which requested poles are already paired (scratch of [`Self::order`]).
    paired: Vec<bool>,
}

impl OrderedPoles {
    /// Room for n poles, so that ordering n poles allocates nothing.
    pub fn with_capacity(n: usize) -> Self {
        OrderedPoles {
            real: Vec::with_capacity(n),
            upper: Vec::with_capacity(n / 2),
            paired: Vec::with_capacity(n),
        }
    }

    pub fn len(&self) -> usize {
        self.real.len() + 2 * self.upper.len()
    }

    /// Pairs the complex poles exactly (as scipy does, no tolerance) and orders them, reusing
    /// this value's buffers (no allocation once they have held n poles).
    pub fn order(&mut self, poles: &[Complex64], n: usize) -> Result<(), PlaceError> {
        if poles.len() != n {
            return Err(PlaceError::Shape(format!(
                "{} poles requested for {n} states",
                poles.len()
            )));
        }
        if poles.iter().any(|p| !p.re.is_finite() || !p.im.is_finite()) {
            return Err(PlaceError::NonFinite("poles"));
        }
        self.real.clear();
        self.real
            .extend(poles.iter().filter(|p| p.im == 0.0).map(|p| p.re));
        // Equal keys under total_cmp are equal values, so an unstable sort (which never
        // allocates) gives the same order as a stable one.
        self.real.sort_unstable_by(f64::total_cmp);
        self.paired.clear();
        self.paired.extend(poles.iter().map(|p| p.im <= 0.0));
        self.upper.clear();
        for p in poles.iter().filter(|p| p.im < 0.0) {
            let at = (0..n)
                .find(|&i| !self.paired[i] && poles[i] == p.conj())
                .ok_or(PlaceError::UnpairedComplex(*p))?;
            self.paired[at] = true;
            self.upper.push(poles[at]);
        }
        if let Some(i) = (0..n).find(|&i| !self.paired[i]) {
            return Err(PlaceError::UnpairedComplex(poles[i]));
        }
        // By the Im < 0 member: real part, then imaginary part, i.e. the conjugate's real part
        // ascending and imaginary part descending.
        self.upper
            .sort_unstable_by(|x, y| x.re.total_cmp(&y.re).then(y.im.total_cmp(&x.im)));
        Ok(())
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
    check_finite(a.as_slice(), "A")?;
    check_finite(b.as_slice(), "B")
}

/// (A slice, not a matrix's iterator, whose stride logic costs more than the test.)
pub(crate) fn check_finite(values: &[f64], name: &'static str) -> Result<(), PlaceError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PlaceError::NonFinite(name))
    }
}

/// A pole may appear at most rank(B) times: each copy needs its own eigenvector in the
/// m-dimensional space S_j.
pub(crate) fn check_multiplicity(poles: &OrderedPoles, rank_b: usize) -> Result<(), PlaceError> {
    // A pair's members repeat together, so counting within each list suffices.
    let repeated_real = poles
        .real
        .iter()
        .find(|&&p| poles.real.iter().filter(|&&q| q == p).count() > rank_b);
    if let Some(&p) = repeated_real {
        return Err(PlaceError::RepeatedPole(Complex64::new(p, 0.0), rank_b));
    }
    let repeated_pair = poles
        .upper
        .iter()
        .find(|&&p| poles.upper.iter().filter(|&&q| q == p).count() > rank_b);
    match repeated_pair {
        Some(&p) => Err(PlaceError::RepeatedPole(p.conj(), rank_b)),
        None => Ok(()),
    }
}
