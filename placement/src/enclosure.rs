//! The achieved poles of an eigenvector design (M1, M2b) without an eigenvalue computation.
//!
//! With R = (A − B K) X − X Λ_r, X⁻¹ (A − B K) X = Λ_r + F, F = X⁻¹ R: similar to A − B K, so
//! it has the same eigenvalues, and R is rounding only when every x_j lies in its S_j (eq. 20–21).
//! T, the identity but for (1/√2)[[1, 1], [i, −i]] on each pair block, is unitary and
//! diagonalises Λ_r, so Λ + G, G = T⁻¹ F T, is similar to A − B K too: the eigenvalues lie in
//! Gershgorin's discs of centre λ_j + G_jj and radius Σ_{k≠j} |G_jk|, and discs apart from those
//! of every other pole hold one eigenvalue each (by continuity from F = 0). On the paper's system
//! the discs are about 10⁻¹² wide, against the 10⁻² of the controller's check; this replaces the
//! 9 × 9 Francis QR (a sixth of a warm design) by two products and a triangular solve.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::dense::lanes::{dot, product};
use crate::dense::SPECIALISED_STATES;
use crate::gain::GainWorkspace;
use crate::input::OrderedPoles;
use crate::Design;

/// An enclosure looser than this (relative to its pole) is not reported: the poles are then
/// computed. Ten times below the 10⁻² the controller's acceptance check allows.
pub(crate) const ENCLOSURE_LIMIT: f64 = 1e-3;

/// [`Enclosure::enclose`]'s arguments, passed on to its sized body.
type EncloseArgs<'a> = (
    &'a DMatrix<f64>,
    &'a DMatrix<f64>,
    &'a DMatrix<f64>,
    &'a GainWorkspace,
    &'a OrderedPoles,
    &'a mut Design,
);

/// Buffers of [`Enclosure::enclose`], reused from design to design.
pub(crate) struct Enclosure {
    /// R, then F = X⁻¹ R.
    f: DMatrix<f64>,
    /// G = T⁻¹ F T.
    g: DMatrix<Complex64>,
    /// λ_j in X's column order: the real poles, then for each pair a + ib (Im > 0), a − ib.
    requested: Vec<Complex64>,
    radii: Vec<f64>,
}

impl Enclosure {
    pub fn with_size(n: usize) -> Self {
        Enclosure {
            f: DMatrix::zeros(n, n),
            g: DMatrix::zeros(n, n),
            requested: Vec::with_capacity(n),
            radii: vec![0.0; n],
        }
    }

    /// The discs of the closed loop `closed` = A − B K around the requested poles, for the
    /// design's K, its eigenvectors X (whose LU `gain` holds) and its κ₂. Some(e), with the disc
    /// centres written to the design's `poles` (in X's column order), when every disc stands
    /// apart from those of other poles and every eigenvalue is certified within e·|λ_j| of its
    /// requested pole (absolute for a pole at 0), e ≤ [`ENCLOSURE_LIMIT`]; None otherwise.
    ///
    /// Rounding is bounded to first order in ε, norm-wise (so far above the discs themselves on
    /// the paper's system): forming A − B K, the product with X and X Λ_r put at most
    /// γ (2 (‖A‖ + ‖B‖ ‖K‖) ‖X‖ + ‖X‖ ‖Λ_r‖) (Frobenius, γ = (n + m + 2) ε) into R, which X⁻¹
    /// (‖X⁻¹‖₂ ≤ κ₂ · the largest column scale of κ₂'s normalisation) carries into F; the LU
    /// solve adds ‖X⁻¹‖ γ n ‖X‖ ‖F‖ (growth taken as ≤ n). A perturbation of F of Frobenius
    /// norm η moves a centre by ≤ η and widens a radius by ≤ √n η.
    pub fn enclose(
        &mut self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        closed: &DMatrix<f64>,
        gain: &GainWorkspace,
        ordered: &OrderedPoles,
        design: &mut Design,
    ) -> Option<f64> {
        // The controller's 9 × 9 with the size a constant, so that the loops over a column
        // unroll (the same code, compiled twice).
        const N: usize = SPECIALISED_STATES;
        let args = (a, b, closed, gain, ordered, design);
        match args.5.x.nrows() {
            N => self.enclose_sized(N, args),
            n => self.enclose_sized(n, args),
        }
    }

    /// [`Self::enclose`] for X of n rows.
    #[inline(always)]
    fn enclose_sized(
        &mut self,
        n: usize,
        (a, b, closed, gain, ordered, design): EncloseArgs<'_>,
    ) -> Option<f64> {
        let Design {
            k, x, kappa, poles, ..
        } = design;
        let kappa = *kappa;
        let nb_real = ordered.real.len();
        self.requested.clear();
        self.requested
            .extend(ordered.real.iter().map(|&p| Complex64::new(p, 0.0)));
        for p in &ordered.upper {
            self.requested.extend([*p, p.conj()]);
        }
        // R = closed · X − X Λ_r.
        product(closed.as_slice(), x.as_slice(), n, self.f.as_mut_slice());
        let (f, xs) = (self.f.as_mut_slice(), x.as_slice());
        let (f_real, f_pairs) = f.split_at_mut(nb_real * n);
        let (x_real, x_pairs) = xs.split_at(nb_real * n);
        let columns = f_real.chunks_exact_mut(n).zip(x_real.chunks_exact(n));
        for ((f_j, x_j), &p) in columns.zip(&ordered.real) {
            f_j.iter_mut().zip(x_j).for_each(|(e, &v)| *e -= v * p);
        }
        let pairs = f_pairs
            .chunks_exact_mut(2 * n)
            .zip(x_pairs.chunks_exact(2 * n));
        for ((f_c, x_c), p) in pairs.zip(&ordered.upper) {
            let (f_re, f_im) = f_c.split_at_mut(n);
            let (x_re, x_im) = x_c.split_at(n);
            for (((e_re, e_im), &re), &im) in f_re.iter_mut().zip(f_im).zip(x_re).zip(x_im) {
                *e_re -= re * p.re - im * p.im;
                *e_im -= re * p.im + im * p.re;
            }
        }
        let lambda_norm = self
            .requested
            .iter()
            .map(|p| p.norm_sqr())
            .sum::<f64>()
            .sqrt();
        // Frobenius norms, on the slices (nalgebra's go entry by entry through its indexing).
        let norm = |m: &DMatrix<f64>| dot(m.as_slice(), m.as_slice()).sqrt();
        let x_norm = norm(x);
        let gamma = (n + b.ncols() + 2) as f64 * f64::EPSILON;
        let residual_rounding =
            gamma * (2.0 * (norm(a) + norm(b) * norm(k)) * x_norm + x_norm * lambda_norm);
        if !gain.solve_x(self.f.as_mut_slice()) {
            return None;
        }
        let largest_scale = (0..nb_real)
            .map(|j| 1.0 / x.column(j).norm())
            .chain((nb_real..n).step_by(2).map(|c| {
                std::f64::consts::SQRT_2
                    / (x.column(c).norm_squared() + x.column(c + 1).norm_squared()).sqrt()
            }))
            .fold(0.0, f64::max);
        let inverse_norm = kappa * largest_scale;
        let f_norm = norm(&self.f);
        let eta = inverse_norm * (residual_rounding + gamma * n as f64 * x_norm * f_norm)
            + 4.0 * f64::EPSILON * f_norm;
        self.transform(nb_real, n);
        let widening = ((n as f64).sqrt() + 1.0) * eta;
        // Moduli bounded by |Re| + |Im| from above and max(|Re|, |Im|) from below: no hypot,
        // and the discs only widen (by ≤ √2, against the rounding allowance that dominates).
        let above = |z: Complex64| z.re.abs() + z.im.abs();
        // Row sums off the diagonal, accumulated column by column (G is column-major), each
        // in the order of its columns.
        self.radii.fill(0.0);
        for (c, column) in self.g.as_slice().chunks_exact(n).enumerate() {
            for (j, (radius, &g)) in self.radii.iter_mut().zip(column).enumerate() {
                if j != c {
                    *radius += above(g);
                }
            }
        }
        for (j, (pole, radius)) in poles.iter_mut().zip(&mut self.radii).enumerate() {
            *pole = self.requested[j] + self.g[(j, j)];
            *radius += widening;
        }
        let mut worst: f64 = 0.0;
        for j in 0..n {
            let want = self.requested[j];
            // |λ| without hypot for a real pole.
            let modulus = if want.im == 0.0 {
                want.re.abs()
            } else {
                want.norm()
            };
            let scale = if modulus > 0.0 { modulus } else { 1.0 };
            let error = (above(poles[j] - want) + self.radii[j]) / scale;
            // NaN fails too.
            if error.partial_cmp(&ENCLOSURE_LIMIT) != Some(std::cmp::Ordering::Less) {
                return None;
            }
            worst = worst.max(error);
            let apart = (j + 1..n).all(|i| {
                let gap = poles[i] - poles[j];
                self.requested[i] == want
                    || gap.re.abs().max(gap.im.abs()) > self.radii[i] + self.radii[j]
            });
            if !apart {
                return None;
            }
        }
        Some(worst)
    }

    /// G = T⁻¹ F T: for a pair in columns (c, c + 1), rows c, c + 1 become (F_c − i F_{c+1})/√2
    /// and (F_c + i F_{c+1})/√2, columns c, c + 1 become (F_c + i F_{c+1})/√2 and
    /// (F_c − i F_{c+1})/√2.
    #[inline(always)]
    fn transform(&mut self, nb_real: usize, n: usize) {
        self.g
            .zip_apply(&self.f, |g, f| *g = Complex64::new(f, 0.0));
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let i = Complex64::i();
        let g = self.g.as_mut_slice();
        for c in (nb_real..n).step_by(2) {
            for column in g.chunks_exact_mut(n) {
                let (p, q) = (column[c], column[c + 1]);
                column[c] = (p - i * q) * s;
                column[c + 1] = (p + i * q) * s;
            }
            let (first, second) = g[c * n..(c + 2) * n].split_at_mut(n);
            for (x, y) in first.iter_mut().zip(second) {
                let (p, q) = (*x, *y);
                *x = (p + i * q) * s;
                *y = (p - i * q) * s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robust::{closed_loop, Placer};
    use crate::spectrum::{eigenvalues, max_pole_error};
    use crate::RobustOptions;

    /// Moves one entry of a placed gain: the moved eigenvalues stay inside the enclosure while
    /// the move is small, and a move the discs cannot hold gives no enclosure at all.
    #[test]
    fn a_gain_moved_off_its_design_is_enclosed_soundly_or_not_at_all() {
        let n = 5;
        let a = DMatrix::from_fn(n, n, |r, c| ((r * r * 3 + c * 7 + r * c + 1) as f64).sin());
        let b = DMatrix::from_fn(n, 2, |r, c| ((r * r + c * 5 + r * c + 2) as f64).cos());
        let c = |re, im| Complex64::new(re, im);
        let poles = [
            c(-1.0, 0.0),
            c(-2.0, 0.0),
            c(-3.0, 0.0),
            c(-1.0, 1.0),
            c(-1.0, -1.0),
        ];
        let mut placer = Placer::default();
        let mut d = Design::empty();
        placer
            .robust(&a, &b, &poles, &RobustOptions::default(), None, &mut d)
            .expect("design");
        assert!(d.pole_bound.is_some());
        let w = placer.buffers(n, 2);
        let mut enclosure = Enclosure::with_size(n);
        let mut closed = DMatrix::zeros(n, n);
        for (relative_move, held) in [(0.0, true), (1e-6, true), (1e-2, false)] {
            let mut moved_design = d.clone();
            moved_design.k[(0, 0)] += relative_move * d.k.norm();
            closed_loop(&a, &b, &moved_design.k, &mut closed);
            let bound = enclosure.enclose(&a, &b, &closed, &w.gain, &w.ordered, &mut moved_design);
            let moved = max_pole_error(&eigenvalues(&closed).expect("eigenvalues"), &poles);
            assert_eq!(
                bound.is_some(),
                held,
                "move {relative_move}: {bound:?}, error {moved}"
            );
            if let Some(bound) = bound {
                assert!(
                    moved <= bound,
                    "move {relative_move}: {moved} beyond {bound}"
                );
            }
        }
    }
}
