//! State-feedback pole assignment (Yan, eqs. 19-27).
