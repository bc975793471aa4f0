//! Singular values of a real matrix, allocation-free (to be written).
