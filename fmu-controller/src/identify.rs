//! On-line identification of Θ = [A B] (eqs. 29–32, controller-spec §5): the filtered linear
//! parameterisation z = s/Λ(s) Δx = Θ φ̄, φ̄ = [Δx; Δu]/Λ(s), Λ(s) = s + λ (eq. 31), and the
//! normalised gradient law of eq. (32).

use nalgebra::{SMatrix, SVector, Vector2};
use serde::{Deserialize, Serialize};

use crate::coordinates::REGRESSOR_SCALE;
use crate::{ControllerError, State, Theta};

/// Design parameters of eqs. (31)–(32).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IdentifierSettings {
    /// α of eq. (32), 0 < α < 2.
    pub alpha: f64,
    /// c of eq. (32), c > 0.
    pub c: f64,
    /// λ of Λ(s) = s + λ (eq. 31), 1/s (the spec writes rad/s); the FMU's `lambda_id`.
    pub lambda_per_s: f64,
    /// Gradient in the design-scaled regressor S φ̄ (true) or the paper's raw SI φ̄ (false).
    pub scaled_regressor: bool,
}

impl Default for IdentifierSettings {
    /// The paper's α = 0.001, c = 1 (section VII) and the spec's λ = 5 rad/s.
    fn default() -> Self {
        IdentifierSettings {
            alpha: 0.001,
            c: 1.0,
            lambda_per_s: 5.0,
            scaled_regressor: true,
        }
    }
}

impl IdentifierSettings {
    fn check(&self) -> Result<(), ControllerError> {
        let ok = self.alpha > 0.0
            && self.alpha < 2.0
            && self.c > 0.0
            && self.c.is_finite()
            && self.lambda_per_s > 0.0
            && self.lambda_per_s.is_finite();
        if ok {
            Ok(())
        } else {
            Err(ControllerError::BadParameter(format!(
                "the identifier needs 0 < alpha_id < 2, c_id > 0 and lambda_id > 0 (got \
                 alpha_id = {:?}, c_id = {:?}, lambda_id = {:?} 1/s)",
                self.alpha, self.c, self.lambda_per_s
            )))
        }
    }
}

/// λh below which [`FilterCoefficients`] take their series (the spec's λ = 5 rad/s at 10 ms
/// is 0.05: the closed forms).
const SMALL_LAMBDA_H: f64 = 1e-2;

/// Coefficients of 1/Λ(s) sampled at h: a = e^(−λh); triangle hold for states (b0, b1) and
/// zero-order hold for inputs (bu).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct FilterCoefficients {
    step_s: f64,
    a: f64,
    b0: f64,
    b1: f64,
    bu: f64,
}

impl FilterCoefficients {
    fn new(lambda: f64, step_s: f64) -> Result<Self, ControllerError> {
        crate::check_step(step_s)?;
        let x = lambda * step_s;
        let a = (-x).exp();
        // 1 − a loses digits for small λh; exp_m1 keeps them.
        let one_minus_a = -(-x).exp_m1();
        let (b1, bu) = if x < SMALL_LAMBDA_H {
            // b1 = h (x − (1 − a))/x² by its series: the closed form cancels to 2ε/x and is
            // 0/0 once λh underflows (λ = 1e-323 rad/s), where bu's closed form is 0 instead
            // of h. The terms dropped are below 5e-17 (relative) at x = 1e-2.
            let b1 = 0.5
                - x * (1.0 / 6.0
                    - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x * (1.0 / 720.0 - x / 5040.0))));
            let bu = if x < f64::EPSILON {
                step_s * (1.0 - 0.5 * x)
            } else {
                one_minus_a / lambda
            };
            (step_s * b1, bu)
        } else {
            ((1.0 - one_minus_a / x) / lambda, one_minus_a / lambda)
        };
        Ok(FilterCoefficients {
            step_s,
            a,
            b0: bu - b1,
            b1,
            bu,
        })
    }
}

/// A sample Δx_{k−1} with the command Δu_{k−1} held from it until the next sample, `interval_s`
/// later.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Sample {
    dx: State,
    du: Vector2<f64>,
    interval_s: f64,
}

/// The identifier: the estimate Θ̂ and the 1/Λ(s) filter states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identifier {
    settings: IdentifierSettings,
    theta: Theta,
    /// x̄ = Δx/Λ(s).
    x_bar: State,
    /// ū = Δu/Λ(s).
    u_bar: Vector2<f64>,
    /// The previous sample, absent before the first.
    previous: Option<Sample>,
    coefficients: Option<FilterCoefficients>,
}

impl Identifier {
    /// Start from Θ̂ = `theta0` (the initial model [A0 B0]) with the filters at rest.
    pub fn new(settings: IdentifierSettings, theta0: Theta) -> Result<Self, ControllerError> {
        settings.check()?;
        if theta0.iter().any(|v| !v.is_finite()) {
            return Err(ControllerError::BadParameter(
                "initial model [A0 B0] has a non-finite entry".into(),
            ));
        }
        Ok(Identifier {
            settings,
            theta: theta0,
            x_bar: State::zeros(),
            u_bar: Vector2::zeros(),
            previous: None,
            coefficients: None,
        })
    }

    /// The current estimate Θ̂ = [Â B̂].
    pub fn theta(&self) -> &Theta {
        &self.theta
    }

    /// Θ̂ itself, for tests that need a model no measurement would teach.
    #[cfg(test)]
    pub(crate) fn theta_mut(&mut self) -> &mut Theta {
        &mut self.theta
    }

    /// Take the sample of step k: Δx_k and the command Δu_k applied during step k, which lasts
    /// `step_s`. From the second sample on (k ≥ 1) this advances the filters over
    /// [t_{k−1}, t_k] and applies eq. (32) once.
    pub fn observe(
        &mut self,
        dx: &State,
        du: &Vector2<f64>,
        step_s: f64,
    ) -> Result<(), ControllerError> {
        crate::check_step(step_s)?;
        // One NaN would stay in x̄ and Θ̂ for good.
        if dx.iter().chain(du.iter()).any(|v| !v.is_finite()) {
            return Err(ControllerError::BadParameter(format!(
                "sample Δx = {:?}, Δu = {:?} is not finite",
                dx.as_slice(),
                du.as_slice()
            )));
        }
        if let Some(prev) = self.previous {
            let f = self.coefficients_for(prev.interval_s)?;
            self.x_bar = self.x_bar * f.a + prev.dx * f.b0 + dx * f.b1;
            self.u_bar = self.u_bar * f.a + prev.du * f.bu;
            self.gradient_step(dx);
        }
        self.previous = Some(Sample {
            dx: *dx,
            du: *du,
            interval_s: step_s,
        });
        Ok(())
    }

    /// A step of `step_s` without a usable sample, the previous command still held: the next
    /// sample's triangle hold spans the gap from the last good one. A step that is not
    /// positive and finite, or a gap that would overflow, is refused and changes nothing.
    pub fn skip(&mut self, step_s: f64) -> Result<(), ControllerError> {
        crate::check_step(step_s)?;
        if let Some(prev) = &mut self.previous {
            let gap = prev.interval_s + step_s;
            if !gap.is_finite() {
                return Err(ControllerError::Diverged(format!(
                    "the gap since the last sample, {} s + {step_s:e} s, overflows",
                    prev.interval_s
                )));
            }
            prev.interval_s = gap;
        }
        Ok(())
    }

    fn coefficients_for(&mut self, step_s: f64) -> Result<FilterCoefficients, ControllerError> {
        match self.coefficients {
            Some(f) if f.step_s == step_s => Ok(f),
            _ => {
                let f = FilterCoefficients::new(self.settings.lambda_per_s, step_s)?;
                self.coefficients = Some(f);
                Ok(f)
            }
        }
    }

    /// Eq. (32) with the regressor in the coordinates φ̄_s = S φ̄ (S = I for the raw SI form):
    /// a gradient step on Θ_s = Θ S⁻¹ mapped back, Θ ← Θ + α ε (S φ̄_s)ᵀ / (c + φ̄_sᵀ φ̄_s).
    fn gradient_step(&mut self, dx: &State) {
        let phi_bar =
            SVector::<f64, 7>::from_iterator(self.x_bar.iter().chain(self.u_bar.iter()).copied());
        // z = s x̄ = Δx − λ x̄: the filtered derivative without differentiating.
        let z = dx - self.x_bar * self.settings.lambda_per_s;
        let eps = z - self.theta * phi_bar;
        let scale = if self.settings.scaled_regressor {
            SVector::<f64, 7>::from(REGRESSOR_SCALE)
        } else {
            SVector::<f64, 7>::repeat(1.0)
        };
        let phi_s = phi_bar.component_mul(&scale);
        let direction = phi_s.component_mul(&scale);
        let gain = self.settings.alpha / (self.settings.c + phi_s.norm_squared());
        let update: SMatrix<f64, 5, 7> = eps * direction.transpose() * gain;
        self.theta += update;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coordinates::{rescale, INPUT_SCALE, STATE_SCALE};
    use nalgebra::SMatrix;

    /// Each bound of the gradient law is open (controller spec §5): α = 0 never learns,
    /// α = 2 oscillates without converging, c = 0 divides a zero regressor by zero, λ = 0
    /// leaves the filter 1/Λ(s) without a pole; each is refused, as is a step of no length.
    #[test]
    fn the_bounds_of_the_law_are_refused_and_so_is_a_step_of_no_length() {
        let settings = IdentifierSettings::default();
        let theta0 = Theta::zeros();
        for (name, bad) in [
            (
                "alpha 0",
                IdentifierSettings {
                    alpha: 0.0,
                    ..settings
                },
            ),
            (
                "alpha 2",
                IdentifierSettings {
                    alpha: 2.0,
                    ..settings
                },
            ),
            ("c 0", IdentifierSettings { c: 0.0, ..settings }),
            (
                "lambda 0",
                IdentifierSettings {
                    lambda_per_s: 0.0,
                    ..settings
                },
            ),
        ] {
            let r = Identifier::new(bad, theta0);
            assert!(matches!(r, Err(ControllerError::BadParameter(_))), "{name}");
        }
        let mut id = Identifier::new(settings, theta0).unwrap();
        let (dx, du) = (State::zeros(), Vector2::zeros());
        assert_eq!(
            id.observe(&dx, &du, 0.0),
            Err(ControllerError::BadStep(0.0))
        );
        id.observe(&dx, &du, 0.01).unwrap();
        assert_eq!(
            id.observe(&dx, &du, 0.0),
            Err(ControllerError::BadStep(0.0))
        );
    }

    /// A stable 5-state, 2-input test plant (not the vehicle) in design units: two lightly
    /// damped oscillators (1 and 2.5 rad/s) and a real mode, coupled, so that a broadband input
    /// excites all five state directions.
    fn test_plant() -> (SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
        #[rustfmt::skip]
        let a = SMatrix::<f64, 5, 5>::from_row_slice(&[
             0.0,  1.0,  0.0,  0.0,  0.0,
            -1.0, -0.4,  0.2,  0.0,  0.0,
             0.0,  0.0,  0.0,  1.0,  0.0,
             0.0,  0.3, -6.25, -1.0, 0.0,
             0.5,  0.0,  0.0,  0.0, -1.5,
        ]);
        #[rustfmt::skip]
        let b = SMatrix::<f64, 5, 2>::from_row_slice(&[
            0.0,  0.0,
            1.0,  0.2,
            0.0,  0.0,
            -0.3, 1.0,
            0.5,  0.5,
        ]);
        (a, b)
    }

    /// Exact ZOH discretisation of (A, B) at h: one exponential of [[A, B], [0, 0]] h.
    fn zoh(
        a: &SMatrix<f64, 5, 5>,
        b: &SMatrix<f64, 5, 2>,
        h: f64,
    ) -> (SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        m.fixed_view_mut::<5, 5>(0, 0).copy_from(a);
        m.fixed_view_mut::<5, 2>(0, 5).copy_from(b);
        let e = (m * h).exp();
        (
            e.fixed_view::<5, 5>(0, 0).into_owned(),
            e.fixed_view::<5, 2>(0, 5).into_owned(),
        )
    }

    /// Persistently exciting inputs (design units): a pseudo-random binary sequence per
    /// channel, ±10 held for 0.2 s, large enough that φ̄ᵀφ̄ ≫ c, so that the normalised law runs
    /// at its full rate α.
    struct Excitation {
        seed: u64,
        value: Vector2<f64>,
    }

    impl Excitation {
        fn next(&mut self, k: usize) -> Vector2<f64> {
            if k.is_multiple_of(20) {
                for i in 0..2 {
                    // xorshift64: deterministic, no dependency.
                    self.seed ^= self.seed << 13;
                    self.seed ^= self.seed >> 7;
                    self.seed ^= self.seed << 17;
                    self.value[i] = if self.seed & 1 == 0 { 10.0 } else { -10.0 };
                }
            }
            self.value
        }
    }

    /// Identify the test plant, given in design units and converted to SI by the design
    /// scaling when `scaled` (so that the scaled-regressor law sees the design-unit problem);
    /// returns the final over the initial parameter error, measured in design units.
    fn identification_error_ratio(alpha: f64, scaled: bool, t_end_s: f64) -> f64 {
        let (a_d, b_d) = test_plant();
        let (sx, su): ([f64; 5], [f64; 2]) = if scaled {
            (STATE_SCALE, INPUT_SCALE)
        } else {
            ([1.0; 5], [1.0; 2])
        };
        let inv = |s: &[f64]| -> Vec<f64> { s.iter().map(|v| 1.0 / v).collect() };
        let (sx_inv, su_inv) = (inv(&sx), inv(&su));
        let sx_inv: [f64; 5] = sx_inv.try_into().unwrap();
        let su_inv: [f64; 2] = su_inv.try_into().unwrap();
        // SI model: ẋ_si = Sx⁻¹ A_d Sx x_si + Sx⁻¹ B_d Su u_si.
        let a = rescale(&a_d, &sx_inv, &sx_inv);
        let b = rescale(&b_d, &sx_inv, &su_inv);
        let h = 0.01;
        let (ad, bd) = zoh(&a, &b, h);
        let mut truth = Theta::zeros();
        truth.fixed_view_mut::<5, 5>(0, 0).copy_from(&a);
        truth.fixed_view_mut::<5, 2>(0, 5).copy_from(&b);
        // Start 30 % off in every entry, plus an error where A is structurally zero.
        let mut theta0 = truth * 0.7;
        theta0[(2, 0)] += 0.5 * sx_inv[2] * sx[0];
        let settings = IdentifierSettings {
            alpha,
            scaled_regressor: scaled,
            ..IdentifierSettings::default()
        };
        let mut id = Identifier::new(settings, theta0).unwrap();
        let mut theta_scale = [1.0; 7];
        theta_scale[..5].copy_from_slice(&sx);
        theta_scale[5..].copy_from_slice(&su);
        let design_units = |t: &Theta| rescale(t, &sx, &theta_scale);
        let e0 = design_units(&(id.theta() - truth)).norm();
        let mut x = State::zeros();
        let mut excitation = Excitation {
            seed: 0x9E37_79B9_7F4A_7C15,
            value: Vector2::zeros(),
        };
        let steps = (t_end_s / h).round() as usize;
        for k in 0..=steps {
            let u = excitation.next(k).component_mul(&Vector2::from(su_inv));
            id.observe(&x, &u, h).unwrap();
            x = ad * x + bd * u;
        }
        design_units(&(id.theta() - truth)).norm() / e0
    }

    /// With α = 1 (the paper's c = 1, λ = 5) the parameter error falls at least tenfold
    /// within 150 s of simulated time at 10 ms steps.
    #[test]
    fn parameter_error_falls_tenfold_within_150_s() {
        let ratio = identification_error_ratio(1.0, false, 150.0);
        assert!(ratio < 0.1, "error ratio after 150 s: {ratio}");
    }

    /// The scaled-regressor law on an SI plant is the raw law on the same plant in design
    /// units: it converges at the same rate.
    #[test]
    fn scaled_regressor_is_the_raw_law_in_design_units() {
        let raw = identification_error_ratio(1.0, false, 150.0);
        let scaled = identification_error_ratio(1.0, true, 150.0);
        assert!(scaled < 0.1, "error ratio after 150 s: {scaled}");
        assert!(
            (scaled - raw).abs() < 1e-6 * raw,
            "scaled {scaled} vs raw {raw}"
        );
    }

    /// The paper's α = 0.001 learns, but slowly. Each step multiplies the parameter error by
    /// I − α r_k φ̄_k φ̄_kᵀ (r_k = 1/(c + ‖φ̄_k‖²)), so a step is exactly α times the α = 1 step;
    /// and for α this small the product over steps is exp(−α Σ_k r_k φ̄_k φ̄_kᵀ) to first order,
    /// the sum growing in proportion to t under the stationary excitation: the error is a
    /// function of α·t. So 120 s at α = 0.001 leave the error of 60 s at α = 0.002, to the few
    /// per cent that the second-order term and the different data windows make (5 % allowed).
    #[test]
    fn paper_gain_learns_slowly() {
        let (a, b) = test_plant();
        let mut theta0 = Theta::zeros();
        theta0.fixed_view_mut::<5, 5>(0, 0).copy_from(&(a * 0.7));
        theta0.fixed_view_mut::<5, 2>(0, 5).copy_from(&b);
        let first_step = |alpha| {
            let settings = IdentifierSettings {
                alpha,
                scaled_regressor: false,
                ..IdentifierSettings::default()
            };
            let mut id = Identifier::new(settings, theta0).unwrap();
            let x = State::from_fn(|i, _| 0.1 * (i + 1) as f64);
            id.observe(&State::zeros(), &Vector2::new(1.0, -1.0), 0.01)
                .unwrap();
            id.observe(&x, &Vector2::new(1.0, -1.0), 0.01).unwrap();
            id.theta() - theta0
        };
        let (paper_step, unit_step) = (first_step(0.001), first_step(1.0));
        assert!(unit_step.norm() > 0.0);
        // Up to the rounding of Θ0 + step: ε‖Θ0‖ on a paper step of ~1e-5.
        assert!(
            (paper_step * 1000.0 - unit_step).norm() <= 1e-9 * unit_step.norm(),
            "{:e} of {:e}",
            (paper_step * 1000.0 - unit_step).norm(),
            unit_step.norm()
        );

        let paper = identification_error_ratio(0.001, false, 120.0);
        assert!(paper < 1.0, "error ratio after 120 s: {paper}");
        let twice_as_fast = identification_error_ratio(0.002, false, 60.0);
        assert!(
            (paper / twice_as_fast - 1.0).abs() < 0.05,
            "α = 0.001 for 120 s: {paper}; α = 0.002 for 60 s: {twice_as_fast}"
        );
    }

    #[test]
    fn no_update_on_the_first_sample_or_without_excitation() {
        let (a, b) = test_plant();
        let mut theta0 = Theta::zeros();
        theta0.fixed_view_mut::<5, 5>(0, 0).copy_from(&a);
        theta0.fixed_view_mut::<5, 2>(0, 5).copy_from(&b);
        let mut id = Identifier::new(IdentifierSettings::default(), theta0).unwrap();
        for _ in 0..100 {
            id.observe(&State::zeros(), &Vector2::zeros(), 0.01)
                .unwrap();
        }
        assert_eq!(id.theta(), &theta0);
    }

    /// A skipped sample of a signal linear in time changes nothing: the triangle hold over the
    /// gap interpolates it exactly.
    #[test]
    fn skipped_samples_are_bridged_by_the_hold() {
        let theta0 = Theta::from_fn(|i, j| 0.1 * (i as f64 - j as f64));
        let ramp = |k: usize| State::from_fn(|i, _| 0.01 * (i + 1) as f64 * k as f64);
        let du = Vector2::new(0.5, -0.25);
        let mut every = Identifier::new(IdentifierSettings::default(), theta0).unwrap();
        let mut gapped = every.clone();
        for k in 0..3 {
            every.observe(&ramp(k), &du, 0.01).unwrap();
            gapped.observe(&ramp(k), &du, 0.01).unwrap();
        }
        every.observe(&ramp(3), &du, 0.01).unwrap();
        gapped.skip(0.01).unwrap();
        every.observe(&ramp(4), &du, 0.01).unwrap();
        gapped.observe(&ramp(4), &du, 0.01).unwrap();
        assert!((every.x_bar - gapped.x_bar).norm() < 1e-15);
        assert!((every.u_bar - gapped.u_bar).norm() < 1e-15);
        assert_ne!(gapped.theta(), &theta0);
    }

    /// Below the series' threshold the coefficients are the integrals' values to a few ε
    /// (references from their series in exact rational arithmetic, at λh = 2⁻⁷, 2⁻¹⁰, 2⁻²⁰
    /// with h = 2⁻⁷ s), and at a λh that underflows they are the trapezoid's (b0 = b1 = h/2,
    /// bu = h) instead of 0/0.
    #[test]
    fn filter_coefficients_hold_down_to_an_underflowing_lambda_h() {
        let h = 0.0078125;
        // (λh, b1/h, bu/h).
        let references = [
            (0.0078125, 0.49870045582970235, 0.9961039026888304),
            (0.0009765625, 0.49983727931200345, 0.9995118776569218),
            (9.5367431640625e-7, 0.4999998410543185, 0.9999995231629933),
        ];
        for (x, b1, bu) in references {
            let f = FilterCoefficients::new(x / h, h).unwrap();
            let near = |got: f64, want: f64| (got - want).abs() <= 4.0 * f64::EPSILON * want;
            assert!(
                near(f.b1, b1 * h),
                "x = {x}: b1 {:e} against {:e}",
                f.b1,
                b1 * h
            );
            assert!(
                near(f.bu, bu * h),
                "x = {x}: bu {:e} against {:e}",
                f.bu,
                bu * h
            );
            assert_eq!(f.b0, f.bu - f.b1);
        }
        let h = 0.01;
        let tiny = FilterCoefficients::new(1e-323, h).unwrap();
        assert_eq!(
            (tiny.a, tiny.b0, tiny.b1, tiny.bu),
            (1.0, h / 2.0, h / 2.0, h)
        );
        let settings = IdentifierSettings {
            lambda_per_s: 1e-323,
            ..IdentifierSettings::default()
        };
        let mut id = Identifier::new(settings, Theta::zeros()).unwrap();
        for k in 0..3 {
            let dx = State::from_element(0.1 * k as f64);
            id.observe(&dx, &Vector2::new(0.01, 0.0), h).unwrap();
        }
        assert!(id.theta().iter().all(|v| v.is_finite()));
        assert_ne!(id.theta(), &Theta::zeros());
    }

    /// A bad sample or skipped step is refused and leaves the identifier as it was, able to
    /// go on: a NaN would have stayed in x̄ and Θ̂, a bad gap in every later step.
    #[test]
    fn bad_samples_and_gaps_are_refused_and_change_nothing() {
        let theta0 = Theta::from_fn(|i, j| 0.1 * (i as f64 - j as f64));
        let mut id = Identifier::new(IdentifierSettings::default(), theta0).unwrap();
        id.observe(&State::from_element(0.1), &Vector2::new(0.5, 0.0), 0.01)
            .unwrap();
        let before = id.clone();
        let mut nan = State::from_element(0.2);
        nan[3] = f64::NAN;
        assert!(id.observe(&nan, &Vector2::zeros(), 0.01).is_err());
        assert!(id
            .observe(&State::zeros(), &Vector2::new(f64::INFINITY, 0.0), 0.01)
            .is_err());
        for gap in [-0.01, 0.0, f64::NAN, f64::INFINITY] {
            assert!(id.skip(gap).is_err(), "{gap}");
        }
        assert_eq!(id, before);
        let mut gapped = id.clone();
        gapped.skip(1e308).unwrap();
        let once = gapped.clone();
        assert!(gapped.skip(1e308).is_err());
        assert_eq!(gapped, once);
        // The refusals left `id` able to go on: the same as an identifier that never saw them.
        let mut clean = before.clone();
        let sample = (State::from_element(0.3), Vector2::new(0.5, 0.0));
        id.observe(&sample.0, &sample.1, 0.01).unwrap();
        clean.observe(&sample.0, &sample.1, 0.01).unwrap();
        assert_eq!(id, clean);
        assert_ne!(id.theta(), before.theta());
    }

    #[test]
    fn bad_settings_and_steps_are_errors() {
        let bad = IdentifierSettings {
            alpha: 2.5,
            ..IdentifierSettings::default()
        };
        assert!(Identifier::new(bad, Theta::zeros()).is_err());
        let mut nan = Theta::zeros();
        nan[(0, 0)] = f64::NAN;
        assert!(Identifier::new(IdentifierSettings::default(), nan).is_err());
        let mut id = Identifier::new(IdentifierSettings::default(), Theta::zeros()).unwrap();
        id.observe(&State::zeros(), &Vector2::zeros(), 0.01)
            .unwrap();
        assert!(id
            .observe(&State::zeros(), &Vector2::zeros(), -0.01)
            .is_err());
    }
}
