//! The adaptive PIF tracker of Yan, sections IV-VII, per `shared/model/controller-spec.md`.
