//! Small dense kernels on column-major slices that allocate nothing, so that a design made in a
//! reused workspace costs no heap traffic (issue 7): eigenvalues of a real matrix and singular
//! values, LU, and the small Hermitian eigenproblems of the sweeps.

/// The size the hot kernels are compiled a second time for, as constants (so that their short
/// loops unroll): the controller's augmented system, 9 states and 2 inputs.
pub(crate) const SPECIALISED_STATES: usize = 9;
pub(crate) const SPECIALISED_INPUTS: usize = 2;

pub(crate) mod eigen;
pub(crate) mod hermitian;
pub(crate) mod lu;
pub(crate) mod singular;
