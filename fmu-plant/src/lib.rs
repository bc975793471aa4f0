//! The elastic hypersonic vehicle of Yan, eqs. (1)-(4), calibrated per `shared/model/plant-spec.md`.
