//! Eigenvalues of a real square matrix, allocation-free (to be written).
