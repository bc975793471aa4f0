//! The FMU shared library.
