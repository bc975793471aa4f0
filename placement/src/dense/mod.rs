//! Small dense kernels on column-major slices that allocate nothing, so that a design made in a
//! reused workspace costs no heap traffic (issue 7): eigenvalues of a real matrix and singular
//! values, LU, and the small Hermitian eigenproblems of the sweeps.

pub(crate) mod eigen;
pub(crate) mod hermitian;
pub(crate) mod lu;
pub(crate) mod singular;
