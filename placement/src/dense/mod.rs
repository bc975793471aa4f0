//! Small dense kernels on column-major slices that allocate nothing, so that a design made in a
//! reused workspace costs no heap traffic (the on-line redesign): eigenvalues of a real matrix
//! and singular values, LU, and the small Hermitian eigenproblems of the sweeps.

/// The size the hot kernels are compiled a second time for, as constants (so that their short
/// loops unroll): the controller's augmented system, 9 states and 2 inputs.
pub(crate) const SPECIALISED_STATES: usize = 9;
pub(crate) const SPECIALISED_INPUTS: usize = 2;

/// dst ← src, of the same shape, as one slice copy: nalgebra's `copy_from` goes entry by entry
/// through its indexing, which costs more than the copy on the designs' 9 × 9 matrices.
#[inline]
pub(crate) fn copy_matrix<T: Copy>(dst: &mut nalgebra::DMatrix<T>, src: &nalgebra::DMatrix<T>) {
    debug_assert_eq!(dst.shape(), src.shape());
    dst.as_mut_slice().copy_from_slice(src.as_slice());
}

/// The matrix a kept result was computed from, compared bit for bit (a reflector's sign
/// follows the sign of a zero, so equal values are not enough): a cache of one entry.
pub(crate) struct Source {
    matrix: nalgebra::DMatrix<f64>,
    held: bool,
}

impl Source {
    pub fn with_size(rows: usize, cols: usize) -> Self {
        Source {
            matrix: nalgebra::DMatrix::zeros(rows, cols),
            held: false,
        }
    }

    /// Whether the kept result was computed from `m`.
    pub fn is(&self, m: &nalgebra::DMatrix<f64>) -> bool {
        self.held
            && self.matrix.shape() == m.shape()
            && self
                .matrix
                .as_slice()
                .iter()
                .zip(m.as_slice())
                .all(|(s, v)| s.to_bits() == v.to_bits())
    }

    /// The kept result is now `m`'s (of the size given at creation).
    pub fn set(&mut self, m: &nalgebra::DMatrix<f64>) {
        copy_matrix(&mut self.matrix, m);
        self.held = true;
    }

    /// No result is kept.
    pub fn forget(&mut self) {
        self.held = false;
    }
}

pub(crate) mod eigen;
pub(crate) mod hermitian;
pub(crate) mod lanes;
pub(crate) mod lu;
pub(crate) mod singular;
