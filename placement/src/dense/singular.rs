//! Singular values of a real matrix (placeholder over nalgebra until the allocation-free
//! kernel lands).

use nalgebra::DMatrix;

use crate::PlaceError;

/// Singular values of the rows×cols column-major `a` (destroyed), descending, into `out`.
pub(crate) fn singular_values_in_place(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    out: &mut [f64],
) -> Result<(), PlaceError> {
    let m = DMatrix::from_column_slice(rows, cols, &a[..rows * cols]);
    let sv = crate::spectrum::singular_values(m)?;
    let mut v: Vec<f64> = sv.iter().copied().collect();
    v.sort_by(|x, y| y.total_cmp(x));
    out[..cols].copy_from_slice(&v);
    Ok(())
}
