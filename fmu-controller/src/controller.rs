//! One adaptive PIF controller: the communication step of controller-spec §3 tying together
//! the command filter, the identifier, the (re)design and the PIF law.

use fmi2_export::logging::readable;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use ghv_plant::state::STATE_NAMES;
use ghv_plant::{atmosphere, limits};

use num_complex::Complex64;

use crate::command::{CommandFilter, OMEGA_RAD_S};
use crate::coordinates::{rescale, REGRESSOR_SCALE, STATE_SCALE};
use crate::defaults::InitialModel;
use crate::design::{
    design, Designer, GainDesign, Method, RankOneSettings, Request, Start, PAPER_POLES,
};
use crate::identify::{Identifier, IdentifierSettings};
use crate::pif::{InputLimits, PifGains, PifState};
use crate::steady_state::{index_matrix, SteadyState};
use crate::{ControllerError, InputMatrix, State, StateMatrix, Theta};

/// Throttle δ_T range (plant spec §9): the plant's own limits, so the two can never disagree.
pub const THROTTLE_RANGE: (f64, f64) = (limits::THROTTLE_MIN, limits::THROTTLE_MAX);
/// Elevon δ_e,r range, rad (±20°, plant spec §9).
pub const ELEVON_RANGE_RAD: (f64, f64) = (-limits::ELEVON_MAX_RAD, limits::ELEVON_MAX_RAD);
/// Largest |α| taken as a real measurement, rad (30°, as the plant's own validity test).
pub const MAX_ALPHA_RAD: f64 = limits::ALPHA_MEANINGFUL_RAD;

/// Everything the FMU exposes as a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub method: Method,
    /// Identification and redesign on; off = fixed gains from (A0, B0).
    pub adapt: bool,
    pub identifier: IdentifierSettings,
    /// Redesign at steps k ≥ 1 with k mod `redesign_every` = 0.
    pub redesign_every: u32,
    /// Skip a due redesign while the identified model has moved less than this since the
    /// design in use, relative: ‖θ_s − θ_s,design‖_F ≤ tol · ‖θ_s,design‖_F with θ_s = [Â B̂] in
    /// design coordinates (§4). 0 (the default) redesigns whenever one is due.
    pub redesign_tolerance: f64,
    pub rank_one: RankOneSettings,
    pub initial: InitialModel,
    /// The nine closed-loop poles of A_e − B_e K both methods place, 1/s (each complex pair with
    /// both members; section VII's by default).
    pub poles: [Complex64; 9],
    /// ω of the command filter P(s), eq. (33), rad/s (critically damped).
    pub command_omega_rad_s: f64,
}

impl Settings {
    /// The spec's defaults around a given trim and initial model.
    pub fn new(initial: InitialModel) -> Self {
        Settings {
            method: Method::Robust,
            adapt: true,
            identifier: IdentifierSettings::default(),
            redesign_every: 1,
            redesign_tolerance: 0.0,
            rank_one: RankOneSettings::default(),
            initial,
            poles: PAPER_POLES,
            command_omega_rad_s: OMEGA_RAD_S,
        }
    }
}

/// How a step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepReport {
    /// The full step of §3.
    Done,
    /// The measurement was not believable: the command was held, nothing learnt; the text
    /// names the offending values. Reported on the first step of each variable's excursion
    /// (a step on which a measured variable is outside the envelope that was not on the step
    /// before), naming the variables that have just left it.
    HeldCommand(String),
    /// The command is still held, for variables all outside the envelope the step before.
    StillHeld,
    /// The full step of §3, but its due redesign was rejected and the gain and G in use were
    /// kept; the text says why. Reported for the first rejection of a run only, and for a
    /// run that starts within [`QUIET_STEPS`] of the last report only once it outlasts them
    /// (see [`AdaptivePif::designs_rejected`] for the count), so that a model that stays
    /// undesignable, or flips between designable and not, does not flood the log.
    DesignRejected(String),
}

/// Steps after a reported rejected redesign in which a new run of rejections is counted but
/// not reported: 1 s at the paper's 10 ms.
pub const QUIET_STEPS: u64 = 100;

/// Which rejected redesigns are reported: the first of a run of rejections, so that a lasting
/// one does not flood the log, and a run that started within [`QUIET_STEPS`] of the last
/// report once the quiet time is over, so that no lasting rejection goes unsaid.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct RejectionReports {
    /// Whether the last due redesign was rejected.
    rejecting: bool,
    /// The step index of the last reported rejection.
    reported_at: Option<u64>,
    /// Whether the current run of rejections started unreported (within the quiet time).
    run_unreported: bool,
}

impl RejectionReports {
    /// Records the redesign due at step `k`, rejected or not, and says whether it is to be
    /// reported (only a rejected one ever is).
    fn record(&mut self, k: u64, rejected: bool) -> bool {
        let mut report = false;
        if !rejected {
            self.run_unreported = false;
        } else if !self.rejecting || self.run_unreported {
            let quiet = self
                .reported_at
                .is_some_and(|at| k.saturating_sub(at) < QUIET_STEPS);
            self.run_unreported = quiet;
            if !quiet {
                self.reported_at = Some(k);
                report = true;
            }
        }
        self.rejecting = rejected;
        report
    }
}

/// The controller's whole state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AdaptivePif {
    settings: Settings,
    limits: InputLimits,
    filter: CommandFilter,
    identifier: Identifier,
    in_use: GainDesign,
    /// θ = [Â B̂] the design in use was made from.
    designed_from: Theta,
    #[serde(skip)]
    designer: Designer,
    gains: PifGains,
    law: PifState,
    /// k, the index of the next step.
    step_index: u64,
    designs: u32,
    rejected: u32,
    rejections: RejectionReports,
    /// The measured variables the command is held for, bit i for x[i] of [V, γ, h, α_r, q]
    /// outside the envelope on the last step (0: not held).
    holding: u8,
    /// Due redesigns skipped because the model had not moved (`redesign_tolerance`).
    skipped: u32,
    saturated: bool,
}

impl AdaptivePif {
    /// A controller at rest (Δu_0 = 0, e_I = 0, filters at rest) with the cold design from
    /// (A0, B0); an error if that design fails.
    pub fn new(settings: Settings) -> Result<Self, ControllerError> {
        if settings.redesign_every == 0 {
            return Err(ControllerError::BadParameter(
                "redesign_every must be ≥ 1".into(),
            ));
        }
        let tol = settings.redesign_tolerance;
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(ControllerError::BadParameter(format!(
                "redesign_tolerance must be finite and ≥ 0, got {tol}"
            )));
        }
        // The placement itself refuses an unpaired complex pole (and, for M1 and M2b, one
        // repeated more often than there are inputs); a tracker's loop must be stable.
        let stable = |p: &&Complex64| p.re < 0.0 && p.re.is_finite() && p.im.is_finite();
        if let Some(p) = settings.poles.iter().find(|p| !stable(p)) {
            return Err(ControllerError::BadParameter(format!(
                "closed-loop pole {} {:+}i is not a finite stable pole (its real part must be < 0)",
                p.re, p.im
            )));
        }
        let m = &settings.initial;
        if m.x0.iter().chain(m.u0.iter()).any(|v| !v.is_finite()) {
            return Err(ControllerError::BadParameter(
                "trim point has a non-finite entry".into(),
            ));
        }
        let limits = InputLimits {
            lower: Vector2::new(THROTTLE_RANGE.0, ELEVON_RANGE_RAD.0) - m.u0,
            upper: Vector2::new(THROTTLE_RANGE.1, ELEVON_RANGE_RAD.1) - m.u0,
        };
        if limits.lower.iter().any(|l| *l > 0.0) || limits.upper.iter().any(|u| *u < 0.0) {
            return Err(ControllerError::BadParameter(format!(
                "trim commands {:?} lie outside the actuator limits",
                m.u0.as_slice()
            )));
        }
        let theta0 = m.theta();
        let identifier = Identifier::new(settings.identifier, theta0)?;
        let steady = SteadyState::new(&m.a0, &m.b0)?;
        let in_use = design(
            settings.method,
            &m.a0,
            &m.b0,
            &settings.poles,
            &settings.rank_one,
            Start::Cold,
        )?;
        Ok(AdaptivePif {
            settings,
            limits,
            filter: CommandFilter::new(settings.command_omega_rad_s)?,
            identifier,
            gains: PifGains::new(&in_use.k, &steady),
            in_use,
            designed_from: theta0,
            designer: Designer::default(),
            law: PifState::default(),
            step_index: 0,
            designs: 1,
            rejected: 0,
            rejections: RejectionReports::default(),
            holding: 0,
            skipped: 0,
            saturated: false,
        })
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The design whose gain is in use.
    pub fn design(&self) -> &GainDesign {
        &self.in_use
    }

    /// Designs accepted so far, the initial one included.
    pub fn designs(&self) -> u32 {
        self.designs
    }

    /// Designs rejected (not designable, failed placement or failed check).
    pub fn designs_rejected(&self) -> u32 {
        self.rejected
    }

    /// Due redesigns skipped because the identified model had moved less than
    /// `redesign_tolerance`.
    pub fn designs_skipped(&self) -> u32 {
        self.skipped
    }

    /// The identifier, for tests that need a model no measurement would teach.
    #[cfg(test)]
    pub(crate) fn identifier_mut(&mut self) -> &mut Identifier {
        &mut self.identifier
    }

    /// Whether the actuator clip acted in the last step.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The identified Θ̂ = [Â B̂].
    pub fn theta(&self) -> &Theta {
        self.identifier.theta()
    }

    /// How far Θ̂ has moved from the initial model Θ0 = [A0 B0]: ‖Θ̂ − Θ0‖_F / ‖Θ0‖_F in
    /// design coordinates, the measure `redesign_tolerance` applies to the design in use.
    pub fn theta_drift(&self) -> f64 {
        let (moved, size) = movement(self.theta(), &self.settings.initial.theta());
        moved / size
    }

    /// Why a restored controller is not one a run can reach, if it is not: X and V of the
    /// design in use, where the next warm design starts, are the only matrices whose size
    /// their types leave open (9 × 9, the augmented system of eq. (15)).
    pub fn check_restored(&self) -> Result<(), String> {
        if self
            .rejections
            .reported_at
            .is_some_and(|at| at >= self.step_index)
        {
            return Err("a rejection reported at a step not yet taken".to_owned());
        }
        for (name, m) in [("X", &self.in_use.x), ("V", &self.in_use.v)] {
            if m.shape() != (9, 9) || m.iter().any(|e| !e.is_finite()) {
                return Err(format!(
                    "the design in use has a {}×{} {name} (9×9 and finite expected)",
                    m.nrows(),
                    m.ncols()
                ));
            }
        }
        Ok(())
    }

    /// u0 + Δu_k: the absolute command [δ_T, δ_e (rad)] for the current step.
    pub fn command(&self) -> Vector2<f64> {
        // Δu is clipped as a deviation; adding u0 back can round one ulp past a limit, which
        // a plant that checks its declared range refuses, so the sum is clamped once more.
        (self.settings.initial.u0 + self.law.du)
            .sup(&Vector2::new(THROTTLE_RANGE.0, ELEVON_RANGE_RAD.0))
            .inf(&Vector2::new(THROTTLE_RANGE.1, ELEVON_RANGE_RAD.1))
    }

    /// z0 + Δz*_k: the absolute filtered command [V* (m/s), h* (m)] at the current time.
    pub fn filtered_command(&self) -> Vector2<f64> {
        index_matrix() * self.settings.initial.x0 + self.filter.output()
    }

    /// One communication step of `step_s` seconds from t_k (controller-spec §3): `x` is the
    /// measured [V, γ, h, α_r, q] at t_k, `z_ref` the raw command [V_ref, h_ref] (absolute).
    /// Afterwards [`Self::command`] and [`Self::filtered_command`] belong to t_{k+1}.
    ///
    /// A bad step size or command is refused before anything changes; a step that fails
    /// later (the law or the filter leaving the floating-point range) may have taught the
    /// identifier and redesigned: retry from a clone taken before it.
    pub fn step(
        &mut self,
        x: &State,
        z_ref: &Vector2<f64>,
        step_s: f64,
    ) -> Result<StepReport, ControllerError> {
        crate::check_step(step_s)?;
        if z_ref.iter().any(|r| !r.is_finite()) {
            return Err(ControllerError::BadParameter(format!(
                "command [V_ref, h_ref] = {:?} is not finite",
                z_ref.as_slice()
            )));
        }
        let z0 = index_matrix() * self.settings.initial.x0;
        let dz_star = self.filter.output();
        let outside = outside_envelope(x);
        if outside != 0 {
            self.identifier.skip(step_s)?;
            self.filter.advance(&(z_ref - z0), step_s)?;
            // The command is held, not clipped.
            self.saturated = false;
            self.step_index += 1;
            let left = outside & !self.holding;
            self.holding = outside;
            return Ok(match left {
                0 => StepReport::StillHeld,
                _ => StepReport::HeldCommand(outside_sentences(x, left)),
            });
        }
        self.holding = 0;
        let dx = x - self.settings.initial.x0;
        let mut report = StepReport::Done;
        if self.settings.adapt {
            self.identifier.observe(&dx, &self.law.du, step_s)?;
            let k = self.step_index;
            if k >= 1 && k.is_multiple_of(u64::from(self.settings.redesign_every)) {
                let theta = *self.identifier.theta();
                if self.model_unmoved(&theta) {
                    self.skipped += 1;
                } else {
                    let outcome = self.redesign(
                        &theta.fixed_view::<5, 5>(0, 0).into_owned(),
                        &theta.fixed_view::<5, 2>(0, 5).into_owned(),
                    );
                    let said = self.rejections.record(k, outcome.is_err());
                    if let (true, Err(e)) = (said, &outcome) {
                        report = StepReport::DesignRejected(format!(
                            "redesign at step {k} rejected, gain and G kept: {e} ({} rejected \
                             so far)",
                            self.rejected
                        ));
                    }
                }
            }
        }
        self.saturated = self
            .law
            .advance(&self.gains, &dx, &dz_star, &self.limits, step_s)?;
        self.filter.advance(&(z_ref - z0), step_s)?;
        self.step_index += 1;
        Ok(report)
    }

    /// Whether θ is within `redesign_tolerance` of the θ the design in use came from.
    fn model_unmoved(&self, theta: &Theta) -> bool {
        let tol = self.settings.redesign_tolerance;
        if tol == 0.0 {
            return false;
        }
        let (moved, size) = movement(theta, &self.designed_from);
        moved <= tol * size
    }

    /// Redesign from (Â, B̂); on any failure keep the gain and G in use, count a rejection and
    /// return why.
    pub(crate) fn redesign(
        &mut self,
        a: &StateMatrix,
        b: &InputMatrix,
    ) -> Result<(), ControllerError> {
        let attempt = SteadyState::new(a, b).and_then(|g| {
            let request = Request {
                method: self.settings.method,
                poles: &self.settings.poles,
                rank_one: &self.settings.rank_one,
            };
            self.designer
                .redesign(&request, a, b, &mut self.in_use)
                .map(|()| g)
        });
        match attempt {
            Ok(g) => {
                self.gains = PifGains::new(&self.in_use.k, &g);
                self.designed_from.fixed_view_mut::<5, 5>(0, 0).copy_from(a);
                self.designed_from.fixed_view_mut::<5, 2>(0, 5).copy_from(b);
                self.designs += 1;
                Ok(())
            }
            Err(e) => {
                self.rejected += 1;
                Err(e)
            }
        }
    }
}

/// (‖θ − from‖_F, ‖from‖_F) in design coordinates, where A's and B's entries are of one order,
/// so no entry dominates (in SI, A0_32 = V ≈ 3000 m/s outweighs the rest).
/// The difference is taken in SI before scaling, so that a move smaller than the entries'
/// rounding in design units still counts.
fn movement(theta: &Theta, from: &Theta) -> (f64, f64) {
    let scaled = |t: &Theta| rescale(t, &STATE_SCALE, &REGRESSOR_SCALE);
    (scaled(&(theta - from)).norm(), scaled(from).norm())
}

/// Largest speed taken as a measurement: Earth's escape speed, m/s. No atmospheric flight is
/// faster, so a larger reading is a sensor fault, which the identifier must not learn from.
pub const MAX_SPEED_MPS: f64 = 11_186.0;
/// Largest |q| taken as a measurement: one revolution per second, rad/s (beyond it the vehicle
/// tumbles, and no linear model of it means anything).
pub const MAX_PITCH_RATE_RAD_S: f64 = std::f64::consts::TAU;

/// Highest altitude taken as a measurement: the top of the plant's atmosphere model, as a
/// geometric altitude, m.
pub const MAX_ALTITUDE_M: f64 = atmosphere::TOP_ALTITUDE_M;

/// The open flight envelope (lower, upper) of [V, γ, h, α_r, q], SI: a measurement outside it
/// is a sensor fault, not a flying vehicle, and a trim point outside it no flight condition.
pub const FLIGHT_ENVELOPE: [(f64, f64); 5] = [
    (0.0, MAX_SPEED_MPS),
    (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
    (0.0, MAX_ALTITUDE_M),
    (-MAX_ALPHA_RAD, MAX_ALPHA_RAD),
    (-MAX_PITCH_RATE_RAD_S, MAX_PITCH_RATE_RAD_S),
];

/// The values of a measured [V, γ, h, α_r, q] that cannot be a flying vehicle's: bit i set for
/// x[i] outside [`FLIGHT_ENVELOPE`] (0: a believable measurement).
fn outside_envelope(x: &State) -> u8 {
    FLIGHT_ENVELOPE
        .iter()
        .zip(x.iter())
        .enumerate()
        .filter(|(_, ((lo, hi), v))| !(*lo < **v && **v < *hi))
        .fold(0, |set, (i, _)| set | 1 << i)
}

/// Why a measurement cannot be a flying vehicle's: a sentence for each value of x in the bit
/// set `which` ([`outside_envelope`]), joined by "; ".
fn outside_sentences(x: &State, which: u8) -> String {
    const UNITS: [&str; 5] = ["m/s", "rad", "m", "rad", "rad/s"];
    (0..FLIGHT_ENVELOPE.len())
        .filter(|i| which >> i & 1 == 1)
        .map(|i| {
            let (name, unit, (lo, hi)) = (STATE_NAMES[i], UNITS[i], FLIGHT_ENVELOPE[i]);
            let [v, lo, hi] = [x[i], lo, hi].map(readable);
            format!(
                "measured {name} = {v} {unit} is outside the flight envelope ({lo}, {hi}) {unit}"
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::command::unit_step_response;
    use crate::defaults::initial_model;

    fn controller(adapt: bool) -> AdaptivePif {
        let settings = Settings {
            adapt,
            ..Settings::new(initial_model().unwrap())
        };
        AdaptivePif::new(settings).unwrap()
    }

    fn trim_index(c: &AdaptivePif) -> Vector2<f64> {
        index_matrix() * c.settings().initial.x0
    }

    #[test]
    fn a_restored_controller_needs_a_warm_start_of_the_augmented_size() {
        let mut c = controller(true);
        assert_eq!(c.check_restored(), Ok(()));
        let good = c.in_use.clone();
        c.in_use.x = nalgebra::DMatrix::zeros(3, 27);
        assert!(c.check_restored().unwrap_err().contains("3×27 X"));
        c.in_use = good;
        c.in_use.v[(4, 4)] = f64::NAN;
        assert!(c.check_restored().unwrap_err().contains("9×9 V"));
    }

    #[test]
    fn trim_measurements_and_trim_references_give_the_trim_commands() {
        let mut c = controller(true);
        let x0 = c.settings().initial.x0;
        let u0 = c.settings().initial.u0;
        let z0 = trim_index(&c);
        assert_eq!(c.command(), u0);
        for _ in 0..200 {
            assert_eq!(c.step(&x0, &z0, 0.01).unwrap(), StepReport::Done);
            assert!((c.command() - u0).norm() <= 1e-15 * u0.norm());
            assert!(!c.saturated());
        }
        assert_eq!(
            c.designs(),
            200,
            "initial design plus one per step from k = 1"
        );
        assert_eq!(c.designs_rejected(), 0);
    }

    #[test]
    fn a_step_in_v_ref_moves_v_star_along_the_analytic_response_of_p() {
        let mut c = controller(false);
        let x0 = c.settings().initial.x0;
        let z0 = trim_index(&c);
        let dv = 300.0;
        let h = 0.01;
        for k in 1..=2000 {
            c.step(&x0, &(z0 + Vector2::new(dv, 0.0)), h).unwrap();
            let expected = dv * unit_step_response(k as f64 * h);
            let star = c.filtered_command() - z0;
            assert!(
                (star[0] - expected).abs() < 1e-9 * dv,
                "k = {k}: {} vs {expected}",
                star[0]
            );
            assert_eq!(star[1], 0.0);
        }
    }

    /// Measurements that move (a slow oscillation about trim) and a command step.
    fn excite(c: &mut AdaptivePif, steps: usize) {
        let x0 = c.settings().initial.x0;
        let z0 = trim_index(c);
        for k in 0..steps {
            let t = k as f64 * 0.01;
            let wobble = State::new(2.0, 1e-4, 20.0, 2e-4, 1e-3) * (0.7 * t).sin();
            c.step(&(x0 + wobble), &(z0 + Vector2::new(300.0, 3660.0)), 0.01)
                .unwrap();
        }
    }

    #[test]
    fn with_adaptation_off_the_gains_never_change() {
        let mut c = controller(false);
        let (k, theta) = (c.design().k, *c.theta());
        excite(&mut c, 500);
        assert_eq!(c.design().k, k);
        assert_eq!(c.theta(), &theta);
        assert_eq!((c.designs(), c.designs_rejected()), (1, 0));
        // The same run with adaptation on does learn and redesign.
        let mut adaptive = controller(true);
        excite(&mut adaptive, 500);
        assert_ne!(adaptive.theta(), &theta);
        assert_ne!(adaptive.design().k, k);
        assert_eq!(adaptive.designs(), 500);
    }

    fn with_tolerance(tol: f64) -> AdaptivePif {
        AdaptivePif::new(Settings {
            redesign_tolerance: tol,
            ..Settings::new(initial_model().unwrap())
        })
        .unwrap()
    }

    /// A due redesign is skipped exactly while the identified model stays within the tolerance
    /// of the one the gain in use came from; every due step is either designed or skipped.
    #[test]
    fn redesigns_are_skipped_while_the_model_has_not_moved() {
        let steps = 300;
        let mut never = with_tolerance(1e9);
        let k = never.design().k;
        excite(&mut never, steps);
        assert_eq!(
            (never.designs(), never.designs_skipped()),
            (1, steps as u32 - 1)
        );
        assert_eq!(never.design().k, k);

        let mut always = with_tolerance(0.0);
        excite(&mut always, steps);
        assert_eq!(
            (always.designs(), always.designs_skipped()),
            (steps as u32, 0)
        );

        // Between the two: the model drifts, so some steps redesign and the rest skip.
        let mut some = with_tolerance(1e-4);
        excite(&mut some, steps);
        let (d, s, r) = (
            some.designs(),
            some.designs_skipped(),
            some.designs_rejected(),
        );
        assert!(d > 1 && s > 0, "designs {d}, skipped {s}");
        assert_eq!(d - 1 + s + r, steps as u32 - 1);
        // The design in use is within the tolerance of the current model or was just made.
        let theta = *some.theta();
        let (moved, size) = movement(&theta, &some.designed_from);
        let moved = moved / size;
        assert!(
            moved <= 1e-4 || some.designed_from == theta,
            "moved {moved:e}"
        );
    }

    #[test]
    fn a_negative_or_nan_tolerance_is_refused() {
        for tol in [-1e-3, f64::NAN, f64::INFINITY] {
            let settings = Settings {
                redesign_tolerance: tol,
                ..Settings::new(initial_model().unwrap())
            };
            assert!(AdaptivePif::new(settings).is_err(), "{tol}");
        }
    }

    #[test]
    fn redesign_every_n_steps() {
        let mut c = AdaptivePif::new(Settings {
            redesign_every: 7,
            ..Settings::new(initial_model().unwrap())
        })
        .unwrap();
        excite(&mut c, 100);
        // Steps k = 7, 14, …, 98 redesign.
        assert_eq!(c.designs(), 1 + 99 / 7);
    }

    #[test]
    fn bad_design_inputs_keep_the_gain_and_count_a_rejection() {
        let mut c = controller(true);
        let (a0, b0) = (c.settings().initial.a0, c.settings().initial.b0);
        let before = c.clone();
        let mut nan_a = a0;
        nan_a[(3, 3)] = f64::NAN;
        let mut elevon_only = b0;
        elevon_only.column_mut(0).fill(0.0);
        let bad: [(StateMatrix, InputMatrix); 3] =
            [(nan_a, b0), (a0, InputMatrix::zeros()), (a0, elevon_only)];
        for (i, (a, b)) in bad.iter().enumerate() {
            assert!(c.redesign(a, b).is_err());
            assert_eq!(c.designs_rejected(), i as u32 + 1);
            assert_eq!(c.design(), before.design());
            assert_eq!(c.gains, before.gains);
        }
        assert_eq!(
            c.redesign(&a0, &b0),
            Ok(()),
            "a good model is accepted again"
        );
    }

    /// Θ̂ with a zero throttle column: V is then uncontrollable, so no design can be made.
    pub(crate) fn lose_the_throttle(c: &mut AdaptivePif) {
        c.identifier_mut().theta_mut().column_mut(5).fill(0.0);
    }

    #[test]
    fn a_rejected_redesign_is_reported_once_a_run_and_keeps_the_gain() {
        let mut c = controller(true);
        let (x0, z0) = (c.settings().initial.x0, trim_index(&c));
        let step = |c: &mut AdaptivePif| c.step(&x0, &z0, 0.01).unwrap();
        // Step k = 0 never redesigns; at the trim Θ̂ stays where it is put.
        assert_eq!(step(&mut c), StepReport::Done);
        lose_the_throttle(&mut c);
        let (design, gains) = (c.design().clone(), c.gains);
        match step(&mut c) {
            StepReport::DesignRejected(why) => {
                assert!(why.contains("step 1 rejected, gain and G kept"), "{why}")
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(step(&mut c), StepReport::Done, "reported once a run");
        assert_eq!((c.designs_rejected(), c.designs()), (2, 1));
        assert_eq!((c.design(), c.gains), (&design, gains));
        // A designable model ends the run. A run that starts soon after the report is counted
        // only, so that a model flipping between designable and not logs no line a step.
        let undesignable = *c.identifier_mut().theta_mut();
        let throttle = c.settings().initial.b0.column(0).into_owned();
        let designable = |c: &mut AdaptivePif| {
            c.identifier_mut().theta_mut().set_column(5, &throttle);
        };
        designable(&mut c);
        assert_eq!(step(&mut c), StepReport::Done);
        assert_eq!(c.designs(), 2);
        *c.identifier_mut().theta_mut() = undesignable;
        assert_eq!(
            step(&mut c),
            StepReport::Done,
            "reported within QUIET_STEPS"
        );
        assert_eq!(c.designs_rejected(), 3);
        // That run lasts: it is reported once QUIET_STEPS have passed since the report at
        // step 1, and once only.
        while c.step_index < 1 + QUIET_STEPS {
            assert_eq!(step(&mut c), StepReport::Done);
        }
        let rejected = c.designs_rejected() + 1;
        match step(&mut c) {
            StepReport::DesignRejected(why) => {
                assert!(
                    why.contains(&format!("step {} rejected", 1 + QUIET_STEPS)),
                    "{why}"
                );
                assert!(
                    why.ends_with(&format!("({rejected} rejected so far)")),
                    "{why}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(step(&mut c), StepReport::Done, "reported once a run");
        // A run that starts QUIET_STEPS after the last report is reported at once.
        designable(&mut c);
        while c.step_index < 2 + 2 * QUIET_STEPS {
            assert_eq!(step(&mut c), StepReport::Done);
        }
        *c.identifier_mut().theta_mut() = undesignable;
        assert!(matches!(step(&mut c), StepReport::DesignRejected(_)));
        assert_eq!(c.check_restored(), Ok(()));
        c.rejections.reported_at = Some(c.step_index);
        assert!(c.check_restored().is_err(), "a report from the future");
    }

    #[test]
    fn a_saturated_command_never_leaves_the_actuator_limits() {
        let mut c = controller(false);
        // At the clip, u0 + (limit − u0) need not round back to the limit itself.
        for du in [c.limits.upper, c.limits.lower] {
            c.law.du = du;
            let u = c.command();
            assert!((THROTTLE_RANGE.0..=THROTTLE_RANGE.1).contains(&u[0]), "{u}");
            assert!(
                (ELEVON_RANGE_RAD.0..=ELEVON_RANGE_RAD.1).contains(&u[1]),
                "{u}"
            );
        }
    }

    #[test]
    fn commands_beyond_the_float_range_end_in_an_error_never_in_a_non_finite_command() {
        let mut c = controller(false);
        let x0 = c.settings().initial.x0;
        let z = Vector2::new(f64::MAX, -f64::MAX);
        // e_I gains about |Δz*| h a step: the float range is left within a few hundred steps
        // once the filter has risen.
        let failed = (0..40_000).find_map(|_| c.step(&x0, &z, 0.01).err());
        assert!(
            matches!(failed, Some(ControllerError::Diverged(_))),
            "{failed:?}"
        );
        assert!(c.command().iter().all(|u| u.is_finite()), "{}", c.command());
        assert!(c.filtered_command().iter().all(|z| z.is_finite()));
    }

    #[test]
    fn a_huge_measurement_is_a_sensor_fault_not_plant_dynamics() {
        let mut c = controller(true);
        let x0 = c.settings().initial.x0;
        let z0 = trim_index(&c);
        excite(&mut c, 50);
        let held = c.command();
        let theta = *c.theta();
        for (index, huge) in [(0, 1e300), (1, 2.0), (2, 1e9), (4, -1e3)] {
            let mut x = x0;
            x[index] = huge;
            let report = c.step(&x, &z0, 0.01).unwrap();
            assert!(matches!(report, StepReport::HeldCommand(_)), "{report:?}");
            assert_eq!(c.command(), held);
        }
        // The identifier never saw the faults: it picks up from the last good sample.
        assert_eq!(*c.theta(), theta);
    }

    #[test]
    fn a_held_command_is_reported_once_an_excursion() {
        let mut c = controller(true);
        let (x0, z0) = (c.settings().initial.x0, trim_index(&c));
        let mut no_h = x0;
        no_h[2] = -5.0;
        let mut no_v = x0;
        no_v[0] = -5.0;
        let mut no_h_alpha = no_h;
        no_h_alpha[3] = 0.6;
        let mut no_v_alpha = no_v;
        no_v_alpha[3] = 0.6;
        let steps = [
            no_h, no_h, no_h, no_v, x0, no_h, no_h_alpha, no_h_alpha, no_v_alpha,
        ];
        let reports: Vec<StepReport> = steps
            .iter()
            .map(|x| c.step(x, &z0, 0.01).unwrap())
            .collect();
        let why = |r: &StepReport| match r {
            StepReport::HeldCommand(why) => why.clone(),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            why(&reports[0]),
            "measured h = -5 m is outside the flight envelope (0, 86000) m"
        );
        assert_eq!(
            reports[1..3],
            [StepReport::StillHeld, StepReport::StillHeld]
        );
        assert!(
            why(&reports[3]).starts_with("measured V = -5 m/s"),
            "another variable"
        );
        assert_eq!(reports[4], StepReport::Done);
        assert!(
            why(&reports[5]).starts_with("measured h"),
            "a new excursion"
        );
        // A second variable leaving the envelope while the first is still outside is told
        // when it leaves, and alone.
        assert!(
            why(&reports[6]).starts_with("measured alpha = 0.6 rad"),
            "{:?}",
            reports[6]
        );
        assert_eq!(reports[7], StepReport::StillHeld);
        assert!(why(&reports[8]).starts_with("measured V = -5 m/s"));
        assert!(
            !why(&reports[8]).contains("alpha"),
            "alpha was outside before"
        );
        // Two leaving at once are both named.
        c.step(&x0, &z0, 0.01).unwrap();
        let both = c.step(&no_v_alpha, &z0, 0.01).unwrap();
        assert!(
            why(&both).starts_with("measured V = -5 m/s")
                && why(&both).contains("; measured alpha = 0.6 rad"),
            "{both:?}"
        );
    }

    #[test]
    fn implausible_measurements_hold_the_command() {
        let mut c = controller(true);
        let x0 = c.settings().initial.x0;
        let z0 = trim_index(&c);
        excite(&mut c, 50);
        let held = c.command();
        for (i, bad) in [-1.0, 0.0].into_iter().enumerate() {
            for index in [0, 2] {
                let mut x = x0;
                x[index] = bad;
                let report = c.step(&x, &z0, 0.01).unwrap();
                assert!(
                    matches!(report, StepReport::HeldCommand(ref why) if why.contains(["V", "h"][index / 2])),
                    "{i}: {report:?}"
                );
                assert_eq!(c.command(), held);
            }
        }
        let mut x = x0;
        x[3] = 0.6;
        // A step that saturates first, so that the held step has a flag to clear.
        c.step(&x0, &(z0 + Vector2::new(0.0, 1e6)), 0.01).unwrap();
        assert!(c.saturated());
        let held = c.command();
        assert!(
            matches!(c.step(&x, &z0, 0.01).unwrap(), StepReport::HeldCommand(ref why) if why.contains("alpha"))
        );
        assert!(!c.saturated(), "a held command is not clipped");
        assert_eq!(c.command(), held);
        assert!(c.step(&x0, &z0, -0.01).is_err());
        assert!(c.step(&x0, &Vector2::new(f64::NAN, 0.0), 0.01).is_err());
        assert_eq!(c.command(), held);
    }

    #[test]
    fn settings_out_of_range_are_errors() {
        let good = Settings::new(initial_model().unwrap());
        let mut bad = good;
        bad.redesign_every = 0;
        assert!(AdaptivePif::new(bad).is_err());
        let mut bad = good;
        bad.initial.u0[0] = 1.5;
        assert!(AdaptivePif::new(bad).is_err());
        let mut bad = good;
        bad.initial.b0.fill(0.0);
        assert!(AdaptivePif::new(bad).is_err());
    }
}
