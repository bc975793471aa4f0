//! Layout of the state and input vectors (plant spec §1).

use crate::beam::MODES;

/// Length of x = [V, γ, h, α_r, q, η1, η2, η3, η̇1, η̇2, η̇3].
pub const N_STATE: usize = 5 + 2 * MODES;
/// Length of u = [δ_T, δ_e,r].
pub const N_INPUT: usize = 2;
/// Length of the rigid part [V, γ, h, α_r, q].
pub const N_RIGID: usize = 5;

/// V, speed (m/s).
pub const V: usize = 0;
/// γ, flight-path angle (rad).
pub const GAMMA: usize = 1;
/// h, altitude (m).
pub const H: usize = 2;
/// α_r, rigid angle of attack (rad).
pub const ALPHA: usize = 3;
/// q, pitch rate (rad/s).
pub const Q: usize = 4;
/// η_i, modal amplitudes (m) = bending displacement at the hinge.
pub const ETA: [usize; MODES] = [5, 6, 7];
/// η̇_i (m/s).
pub const ETA_DOT: [usize; MODES] = [8, 9, 10];

/// δ_T, throttle (–).
pub const THROTTLE: usize = 0;
/// δ_e,r, rigid elevon deflection (rad, trailing edge down positive).
pub const ELEVON: usize = 1;

/// Human names of the state components, for messages.
pub const STATE_NAMES: [&str; N_STATE] = [
    "V", "gamma", "h", "alpha", "q", "eta1", "eta2", "eta3", "eta1_dot", "eta2_dot", "eta3_dot",
];
