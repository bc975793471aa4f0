//! Eigenvalues of a real square matrix (placeholder over nalgebra until the allocation-free
//! kernel lands).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::PlaceError;

/// Eigenvalues of the n×n column-major `a` (destroyed) into `out[..n]`.
pub(crate) fn eigenvalues_in_place(
    a: &mut [f64],
    n: usize,
    out: &mut [Complex64],
) -> Result<(), PlaceError> {
    let m = DMatrix::from_column_slice(n, n, &a[..n * n]);
    let ev = crate::spectrum::eigenvalues(&m)?;
    out[..n].copy_from_slice(&ev);
    Ok(())
}
