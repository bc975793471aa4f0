//! Eigenvalues of a real square matrix: power-of-two balancing, Householder reduction to upper
//! Hessenberg form, then the Francis implicit double-shift QR iteration with deflation (the
//! EISPACK `hqr` scheme), eigenvalues only.
//!
//! Backward stable: the computed eigenvalues are exact for a matrix within O(n·ε)·‖A‖ of the
//! (balanced) input, so each eigenvalue is as accurate as its condition number allows. Balancing
//! and the global scaling use powers of two, which are exact, so they change no rounding but
//! keep badly scaled inputs (entries from 1e-300 to 1e300) away from overflow and underflow.

use super::lanes::max_abs;
use super::SPECIALISED_STATES;
use crate::PlaceError;
use num_complex::Complex64;

/// Eigenvalues of the real n×n matrix held column-major in a[..n*n] (destroyed), written to out[..n].
///
/// Allocates nothing on success, so it can run inside the 10 ms redesign loop. Real
/// eigenvalues have Im exactly 0.0 and complex ones come as exact conjugate pairs, so callers
/// can pair and sort them without tolerances. Order: unspecified.
pub(crate) fn eigenvalues_in_place(
    a: &mut [f64],
    n: usize,
    out: &mut [Complex64],
) -> Result<(), PlaceError> {
    if a.len() < n * n || out.len() < n {
        return Err(PlaceError::Shape(format!(
            "eigenvalues of a {n}x{n} matrix need {} entries and {n} outputs, got {} and {}",
            n * n,
            a.len(),
            out.len()
        )));
    }
    let a = &mut a[..n * n];
    let out = &mut out[..n];
    if a.iter().any(|x| !x.is_finite()) {
        return Err(PlaceError::NonFinite("matrix"));
    }
    if n == 0 {
        return Ok(());
    }
    // The controller's closed loop is 9 × 9: with n a constant there the loops over rows and
    // columns unroll (the same code, compiled twice).
    if n == SPECIALISED_STATES {
        solve(a, SPECIALISED_STATES, out)
    } else {
        solve(a, n, out)
    }
}

/// Balancing, scaling, Hessenberg form and the QR iteration of [`eigenvalues_in_place`] on
/// checked input.
#[inline(always)]
fn solve(a: &mut [f64], n: usize, out: &mut [Complex64]) -> Result<(), PlaceError> {
    balance(a, n);
    let Some(exponent) = scale_to_unit(a) else {
        out.fill(Complex64::new(0.0, 0.0));
        return Ok(());
    };
    hessenberg(a, n, out);
    francis_qr(a, n, out)?;
    for z in out.iter_mut() {
        *z = Complex64::new(mul_pow2(z.re, -exponent), mul_pow2(z.im, -exponent));
        if !(z.re.is_finite() && z.im.is_finite()) {
            return Err(PlaceError::Numerical(
                "eigenvalue overflowed when scaled back".into(),
            ));
        }
    }
    Ok(())
}

/// x·2^e without intermediate overflow of the factor (2^e alone is not representable for
/// |e| > 1023, yet x·2^e may be).
pub(super) fn mul_pow2(mut x: f64, mut e: i32) -> f64 {
    const STEP: i32 = 1000;
    while e > STEP {
        x *= 2f64.powi(STEP);
        e -= STEP;
    }
    while e < -STEP {
        x *= 2f64.powi(-STEP);
        e += STEP;
    }
    x * 2f64.powi(e)
}

/// Scales the matrix by a power of two so its largest entry lies in [1, 2), which keeps every
/// square and product in the iteration finite (shared with the singular values, whose squared
/// column norms need the same). Returns the exponent applied, or None for the
/// zero matrix.
pub(super) fn scale_to_unit(a: &mut [f64]) -> Option<i32> {
    let max = max_abs(a);
    if max == 0.0 {
        return None;
    }
    let e = -(max.log2().floor() as i32);
    match e {
        // Already in [1, 2): a matrix of unit columns (κ₂'s) needs no pass.
        0 => {}
        e if e.abs() <= 1000 => {
            let f = 2f64.powi(e);
            a.iter_mut().for_each(|x| *x *= f);
        }
        e => a.iter_mut().for_each(|x| *x = mul_pow2(*x, e)),
    }
    Some(e)
}

/// Diagonal similarity D⁻¹ A D with power-of-two D making each row and column of similar size
/// (LAPACK dgebal without the permutations). Badly scaled matrices otherwise lose the small
/// eigenvalues to the rounding of the large entries. Max-norms, because sums could overflow.
#[inline(always)]
fn balance(a: &mut [f64], n: usize) {
    const MAX_PASSES: usize = 64;
    for _ in 0..MAX_PASSES {
        let mut changed = false;
        for i in 0..n {
            changed |= balance_index(a, n, i);
        }
        if !changed {
            return;
        }
    }
}

/// One balancing step for index i; true when it rescaled.
#[inline(always)]
fn balance_index(a: &mut [f64], n: usize, i: usize) -> bool {
    let col = &a[i * n..(i + 1) * n];
    let c = col
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .fold(0.0f64, |m, (_, x)| m.max(x.abs()));
    let r = (0..n)
        .filter(|&j| j != i)
        .fold(0.0f64, |m, j| m.max(a[i + j * n].abs()));
    if c == 0.0 || r == 0.0 {
        return false;
    }
    // f² ≈ r / c equalises the scaled column (c·f) and row (r/f); computed via exponents so
    // r / c cannot overflow, and clamped so that 2^±e stays finite.
    let e = ((binary_exponent(r) - binary_exponent(c)) / 2).clamp(-1000, 1000);
    if e == 0 {
        return false;
    }
    let f = 2f64.powi(e);
    let g = 2f64.powi(-e);
    if c * f + r * g >= 0.95 * (c + r) {
        return false;
    }
    for (j, x) in a[i * n..(i + 1) * n].iter_mut().enumerate() {
        if j != i {
            *x *= f;
        }
    }
    for j in (0..n).filter(|&j| j != i) {
        a[i + j * n] *= g;
    }
    true
}

/// ⌊log₂ x⌋ for finite x > 0, read from the bits (log2 costs more than the rest of a
/// balancing step).
fn binary_exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: the leading bit of the mantissa sets the exponent.
        let mantissa = x.to_bits() & ((1u64 << 52) - 1);
        -1011 - mantissa.leading_zeros() as i32
    } else {
        biased - 1023
    }
}

/// Householder reduction to upper Hessenberg form, H = Qᵀ A Q. `scratch[..n]` (its Re parts)
/// holds A·v for the right-hand update, so nothing is allocated.
#[inline(always)]
fn hessenberg(a: &mut [f64], n: usize, scratch: &mut [Complex64]) {
    for k in 0..n.saturating_sub(2) {
        let (left, right) = a.split_at_mut((k + 1) * n);
        let x = &mut left[k * n + k + 1..];
        let tail = x[1..].iter().map(|t| t * t).sum::<f64>();
        if tail == 0.0 {
            continue; // already Hessenberg in this column: keep it exact
        }
        let norm = (x[0] * x[0] + tail).sqrt();
        let beta = -norm.copysign(x[0]);
        // v = x − β e₁ stored in place of x; P = I − τ v vᵀ with τ = 2 / vᵀv.
        x[0] -= beta;
        let tau = 1.0 / (norm * x[0].abs());
        let v = &*x;
        for col in right.chunks_exact_mut(n) {
            let c = &mut col[k + 1..];
            let s = tau * dot(c, v);
            c.iter_mut().zip(v).for_each(|(ci, vi)| *ci -= s * vi);
        }
        let w = &mut scratch[..n];
        w.iter_mut().for_each(|z| z.re = 0.0);
        for (col, vj) in right.chunks_exact(n).zip(v) {
            w.iter_mut().zip(col).for_each(|(wi, ci)| wi.re += ci * vj);
        }
        for (col, vj) in right.chunks_exact_mut(n).zip(v) {
            let s = tau * vj;
            col.iter_mut()
                .zip(w.iter())
                .for_each(|(ci, wi)| *ci -= s * wi.re);
        }
        let x = &mut left[k * n + k + 1..];
        x[0] = beta;
        x[1..].fill(0.0);
    }
}

#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Francis double-shift QR on the Hessenberg matrix `h`, deflating 1×1 and 2×2 blocks from the
/// bottom of the active window [lo, hi] as subdiagonals become negligible.
#[inline(always)]
fn francis_qr(h: &mut [f64], n: usize, out: &mut [Complex64]) -> Result<(), PlaceError> {
    let max_iterations = 100 * n;
    let norm = h.iter().map(|x| x.abs()).sum::<f64>();
    let mut total = 0usize;
    let mut its = 0usize;
    let mut hi = n; // one past the last row of the active window
    while hi > 0 {
        let last = hi - 1;
        let lo = deflation_point(h, n, last, norm, stagnation_floor(its, norm));
        if lo == last {
            out[last] = Complex64::new(h[last + last * n], 0.0);
            hi -= 1;
            its = 0;
            continue;
        }
        if lo + 1 == last {
            let (z1, z2) = block_eigenvalues(
                h[lo + lo * n],
                h[lo + last * n],
                h[last + lo * n],
                h[last + last * n],
            );
            out[lo] = z1;
            out[last] = z2;
            hi -= 2;
            its = 0;
            continue;
        }
        if total >= max_iterations {
            return Err(PlaceError::Numerical(format!(
                "QR iteration did not converge in {max_iterations} iterations ({hi} eigenvalues left)"
            )));
        }
        total += 1;
        its += 1;
        let (tr, det) = shifts(h, n, lo, last, its);
        double_shift_sweep(h, n, lo, last, tr, det);
    }
    Ok(())
}

/// The least scale a subdiagonal is compared with (ε times it), after `its` iterations
/// without a deflation: 0 at first (the relative test alone), then N = Σ|h_ij| after 10, and
/// ten times more after every 10 further ones, up to 1000 N. The relative test never fires on
/// a multiple eigenvalue much smaller than ‖H‖, as a closed loop with a pole repeated up to
/// rank(B) times has: its block is λI to within the rounding of the iterations so far, the
/// subdiagonals stay at that level and no shift reduces them. Deflating there perturbs the
/// matrix by at most 1000 ε N (a backward error of the order of the iterations' own rounding,
/// which is what such an eigenvalue is good to); a block still not deflated after that is an
/// error, as before.
fn stagnation_floor(its: usize, norm: f64) -> f64 {
    // At the cadence of the exceptional shifts: each looser test comes after a shift that
    // tried to break the stagnation first.
    if its < EXCEPTIONAL_SHIFT_EVERY {
        return 0.0;
    }
    let decades = (its / EXCEPTIONAL_SHIFT_EVERY - 1).min(3) as i32;
    norm * 10f64.powi(decades)
}

/// Start of the active window ending at `last`: the lowest row below which no subdiagonal is
/// negligible (EISPACK's relative test against the neighbouring diagonal entries, or against
/// `floor` where that is larger: [`stagnation_floor`]). Negligible subdiagonals are set to
/// zero so the blocks decouple exactly.
#[inline(always)]
fn deflation_point(h: &mut [f64], n: usize, last: usize, norm: f64, floor: f64) -> usize {
    for k in (1..=last).rev() {
        let sub = h[k + (k - 1) * n].abs();
        let mut s = h[(k - 1) + (k - 1) * n].abs() + h[k + k * n].abs();
        if s == 0.0 {
            s = norm;
        }
        let s = s.max(floor);
        if sub <= f64::EPSILON * s || sub < f64::MIN_POSITIVE {
            h[k + (k - 1) * n] = 0.0;
            return k;
        }
    }
    0
}

/// Iterations without a deflation between two exceptional shifts.
const EXCEPTIONAL_SHIFT_EVERY: usize = 10;

/// Sum and product of the two shifts. Normally the eigenvalues of the trailing 2×2 block
/// (Wilkinson); every [`EXCEPTIONAL_SHIFT_EVERY`] iterations without deflation an ad hoc shift
/// breaks the cycles that the standard shifts fall into (e.g. on permutation matrices),
/// alternating between two of them.
#[inline(always)]
fn shifts(h: &[f64], n: usize, lo: usize, last: usize, its: usize) -> (f64, f64) {
    let at = |i: usize, j: usize| h[i + j * n];
    if its.is_multiple_of(EXCEPTIONAL_SHIFT_EVERY) {
        let (s, d) = if its % (2 * EXCEPTIONAL_SHIFT_EVERY) == EXCEPTIONAL_SHIFT_EVERY {
            (at(lo + 1, lo).abs() + at(lo + 2, lo + 1).abs(), at(lo, lo))
        } else {
            (
                at(last, last - 1).abs() + at(last - 1, last - 2).abs(),
                at(last, last),
            )
        };
        let h11 = 0.75 * s + d;
        return (2.0 * h11, h11 * h11 + 0.4375 * s * s);
    }
    let (a, b, c, d) = (
        at(last - 1, last - 1),
        at(last - 1, last),
        at(last, last - 1),
        at(last, last),
    );
    (a + d, a * d - b * c)
}

/// One implicit double-shift step on rows/columns lo..=last: a 3×3 reflector built from the
/// first column of (H − s₁)(H − s₂), then the bulge chased down by further reflectors. Only
/// the active window is updated, as eigenvalues alone are wanted.
#[inline(always)]
fn double_shift_sweep(h: &mut [f64], n: usize, lo: usize, last: usize, tr: f64, det: f64) {
    let at = |h: &[f64], i: usize, j: usize| h[i + j * n];
    let (h11, h12, h21, h22, h32) = (
        at(h, lo, lo),
        at(h, lo, lo + 1),
        at(h, lo + 1, lo),
        at(h, lo + 1, lo + 1),
        at(h, lo + 2, lo + 1),
    );
    let mut x = [
        h11 * (h11 - tr) + det + h12 * h21,
        h21 * (h11 + h22 - tr),
        h21 * h32,
    ];
    for k in lo..last {
        let rows = if k + 2 <= last { 3 } else { 2 };
        if k > lo {
            x = [
                at(h, k, k - 1),
                at(h, k + 1, k - 1),
                if rows == 3 { at(h, k + 2, k - 1) } else { 0.0 },
            ];
        }
        let Some((tau, v, beta)) = reflector(x) else {
            continue;
        };
        if k > lo {
            h[k + (k - 1) * n] = beta;
            h[k + 1 + (k - 1) * n] = 0.0;
            if rows == 3 {
                h[k + 2 + (k - 1) * n] = 0.0;
            }
        }
        apply_left(h, n, k, last, rows, tau, v);
        apply_right(h, n, k, lo, (k + 3).min(last), rows, tau, v);
    }
}

/// Householder reflector P = I − τ v vᵀ, v = [1, v₁, v₂], with P x = β e₁; None when x is
/// already a multiple of e₁. After the unit scaling the entries are O(n²), so squaring needs no
/// rescaling unless they are tiny enough to underflow. A single division (1/(β·d), shared by τ
/// and v) keeps the latency of the chase short: the reflector is on its critical path.
fn reflector(x: [f64; 3]) -> Option<(f64, [f64; 2], f64)> {
    if x[1] == 0.0 && x[2] == 0.0 {
        return None;
    }
    let scale = x[0].abs().max(x[1].abs()).max(x[2].abs());
    let (unit, [x0, x1, x2]) = if scale > 1e-100 {
        (1.0, x)
    } else {
        (scale, x.map(|t| t / scale))
    };
    let norm = (x0 * x0 + x1 * x1 + x2 * x2).sqrt();
    let beta = -norm.copysign(x0);
    let d = x0 - beta;
    // τ = (β − x₀)/β = −d/β and v = x_tail/d, both from r = 1/(β d).
    let r = 1.0 / (beta * d);
    let tau = -d * d * r;
    Some((tau, [x1 * beta * r, x2 * beta * r], beta * unit))
}

/// H ← P H on rows k..k+rows, columns k..=last.
#[inline(always)]
fn apply_left(h: &mut [f64], n: usize, k: usize, last: usize, rows: usize, tau: f64, v: [f64; 2]) {
    for col in h[k * n..(last + 1) * n].chunks_exact_mut(n) {
        if rows == 3 {
            let c = &mut col[k..k + 3];
            let s = tau * (c[0] + v[0] * c[1] + v[1] * c[2]);
            c[0] -= s;
            c[1] -= s * v[0];
            c[2] -= s * v[1];
        } else {
            let c = &mut col[k..k + 2];
            let s = tau * (c[0] + v[0] * c[1]);
            c[0] -= s;
            c[1] -= s * v[0];
        }
    }
}

/// H ← H P on rows lo..=bottom, columns k..k+cols.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn apply_right(
    h: &mut [f64],
    n: usize,
    k: usize,
    lo: usize,
    bottom: usize,
    cols: usize,
    tau: f64,
    v: [f64; 2],
) {
    let (c0, rest) = h[k * n..].split_at_mut(n);
    let (c1, rest) = rest.split_at_mut(n);
    let rows = lo..bottom + 1;
    let (c0, c1) = (&mut c0[rows.clone()], &mut c1[rows.clone()]);
    if cols == 3 {
        let c2 = &mut rest[rows];
        for ((a0, a1), a2) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
            let s = tau * (*a0 + v[0] * *a1 + v[1] * *a2);
            *a0 -= s;
            *a1 -= s * v[0];
            *a2 -= s * v[1];
        }
    } else {
        for (a0, a1) in c0.iter_mut().zip(c1.iter_mut()) {
            let s = tau * (*a0 + v[0] * *a1);
            *a0 -= s;
            *a1 -= s * v[0];
        }
    }
}

/// Eigenvalues of [[a, b], [c, d]]: a real pair with Im exactly 0, or an exact conjugate pair.
/// The larger real root is formed without cancellation and the other from the product.
fn block_eigenvalues(a: f64, b: f64, c: f64, d: f64) -> (Complex64, Complex64) {
    let p = 0.5 * (a - d);
    let q = p * p + b * c;
    if q >= 0.0 {
        let z = p + q.sqrt().copysign(p);
        if z == 0.0 {
            let m = d + p;
            return (Complex64::new(m, 0.0), Complex64::new(m, 0.0));
        }
        (
            Complex64::new(d + z, 0.0),
            Complex64::new(d - b * c / z, 0.0),
        )
    } else {
        let re = d + p;
        let im = (-q).sqrt();
        (Complex64::new(re, im), Complex64::new(re, -im))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Schur};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn eig(m: &DMatrix<f64>) -> Result<Vec<Complex64>, PlaceError> {
        let n = m.nrows();
        let mut a = m.as_slice().to_vec();
        let mut out = vec![Complex64::new(f64::NAN, f64::NAN); n];
        eigenvalues_in_place(&mut a, n, &mut out).map(|()| out)
    }

    /// Largest distance between the two multisets under greedy nearest pairing.
    fn multiset_distance(got: &[Complex64], want: &[Complex64]) -> f64 {
        assert_eq!(got.len(), want.len());
        let mut used = vec![false; want.len()];
        let mut worst = 0.0f64;
        for g in got {
            let (j, d) = want
                .iter()
                .enumerate()
                .filter(|&(j, _)| !used[j])
                .map(|(j, w)| (j, (g - w).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .expect("same length");
            used[j] = true;
            worst = worst.max(d);
        }
        worst
    }

    /// Each eigenvalue matched to the nearest wanted one, error relative to the wanted one.
    fn max_relative_error(got: &[Complex64], want: &[Complex64]) -> f64 {
        assert_eq!(got.len(), want.len());
        let mut used = vec![false; want.len()];
        let mut worst = 0.0f64;
        for g in got {
            let (j, d) = want
                .iter()
                .enumerate()
                .filter(|&(j, _)| !used[j])
                .map(|(j, w)| (j, (g - w).norm() / w.norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .expect("same length");
            used[j] = true;
            worst = worst.max(d);
        }
        worst
    }

    fn assert_pairing_exact(z: &[Complex64]) {
        for w in z.iter().filter(|w| w.im != 0.0) {
            let partners = z
                .iter()
                .filter(|v| v.re.to_bits() == w.re.to_bits() && v.im.to_bits() == (-w.im).to_bits())
                .count();
            let twins = z
                .iter()
                .filter(|v| v.re.to_bits() == w.re.to_bits() && v.im.to_bits() == w.im.to_bits())
                .count();
            assert_eq!(partners, twins, "{w} lacks an exact conjugate in {z:?}");
        }
    }

    fn mixed_scale_matrix(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| {
            rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-3..=3))
        })
    }

    fn random_orthogonal(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
            .qr()
            .q()
    }

    /// Block-diagonal Λ from real eigenvalues and pairs a ± ib (as [[a, b], [−b, a]]), and the
    /// spectrum it carries.
    fn block_diagonal(reals: &[f64], pairs: &[(f64, f64)]) -> (DMatrix<f64>, Vec<Complex64>) {
        let n = reals.len() + 2 * pairs.len();
        let mut d = DMatrix::zeros(n, n);
        let mut spectrum = Vec::new();
        for (i, &r) in reals.iter().enumerate() {
            d[(i, i)] = r;
            spectrum.push(Complex64::new(r, 0.0));
        }
        for (p, &(re, im)) in pairs.iter().enumerate() {
            let i = reals.len() + 2 * p;
            d[(i, i)] = re;
            d[(i + 1, i + 1)] = re;
            d[(i, i + 1)] = im;
            d[(i + 1, i)] = -im;
            spectrum.push(Complex64::new(re, im));
            spectrum.push(Complex64::new(re, -im));
        }
        (d, spectrum)
    }

    fn random_spectrum(rng: &mut ChaCha8Rng, n: usize) -> (DMatrix<f64>, Vec<Complex64>) {
        let pairs_count = rng.random_range(0..=n / 2);
        let magnitude = |rng: &mut ChaCha8Rng| {
            let m = 10f64.powf(rng.random_range(-1.0..1.0));
            if rng.random_bool(0.5) {
                m
            } else {
                -m
            }
        };
        let reals: Vec<f64> = (0..n - 2 * pairs_count).map(|_| magnitude(rng)).collect();
        let pairs: Vec<(f64, f64)> = (0..pairs_count)
            .map(|_| (magnitude(rng), magnitude(rng).abs()))
            .collect();
        block_diagonal(&reals, &pairs)
    }

    #[test]
    fn random_mixed_scale_matrices_match_nalgebra_schur() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_e16e);
        let mut worst = 0.0f64;
        for trial in 0..240 {
            let n = 1 + trial % 12;
            let m = mixed_scale_matrix(&mut rng, n);
            let want = Schur::try_new(m.clone(), f64::EPSILON, 1000)
                .expect("nalgebra Schur")
                .complex_eigenvalues();
            let got = eig(&m).expect("eigenvalues");
            let rel = multiset_distance(&got, want.as_slice()) / m.norm();
            assert!(
                rel <= 1e-10,
                "trial {trial} n = {n}: {rel:e}\n{got:?}\n{want}"
            );
            assert_pairing_exact(&got);
            worst = worst.max(rel);
        }
        assert!(
            worst > 0.0,
            "suspiciously exact: the comparison may be vacuous"
        );
    }

    #[test]
    fn orthogonal_similarity_of_known_spectrum() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for n in 1..=12 {
            for _ in 0..5 {
                let (d, spectrum) = random_spectrum(&mut rng, n);
                let q = random_orthogonal(&mut rng, n);
                let m = &q * d * q.transpose();
                let got = eig(&m).expect("eigenvalues");
                let rel = max_relative_error(&got, &spectrum);
                assert!(rel <= 1e-10, "n = {n}: {rel:e}\n{got:?}\n{spectrum:?}");
                assert_pairing_exact(&got);
            }
        }
    }

    #[test]
    fn nonnormal_similarity_of_known_spectrum() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        for n in 2..=12 {
            for _ in 0..5 {
                let (d, spectrum) = random_spectrum(&mut rng, n);
                // T = I + 0.4 R / ‖R‖_F keeps κ₂(T) ≤ 1.4 / 0.6 while far from orthogonal.
                let r = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
                let t: DMatrix<f64> = DMatrix::identity(n, n) + &r * (0.4 / r.norm());
                let m = &t * d * t.clone().try_inverse().expect("well-conditioned T");
                let got = eig(&m).expect("eigenvalues");
                let rel = max_relative_error(&got, &spectrum);
                assert!(rel <= 1e-10, "n = {n}: {rel:e}\n{got:?}\n{spectrum:?}");
            }
        }
    }

    #[test]
    fn real_eigenvalues_have_exactly_zero_imaginary_part() {
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let reals = [-3.0, -1.5, -0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 9.5];
        let (d, _) = block_diagonal(&reals, &[]);
        let q = random_orthogonal(&mut rng, reals.len());
        let got = eig(&(&q * d * q.transpose())).expect("eigenvalues");
        assert!(got.iter().all(|z| z.im.to_bits() == 0), "{got:?}");
    }

    #[test]
    fn complex_pairs_are_exact_conjugates() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let (d, spectrum) = block_diagonal(
            &[-2.0],
            &[(-1.0, 3.0), (0.5, 0.25), (-4.0, 1.0), (2.0, 7.0)],
        );
        let q = random_orthogonal(&mut rng, spectrum.len());
        let got = eig(&(&q * d * q.transpose())).expect("eigenvalues");
        assert_eq!(got.iter().filter(|z| z.im != 0.0).count(), 8, "{got:?}");
        assert_pairing_exact(&got);
        assert!(max_relative_error(&got, &spectrum) <= 1e-10);
    }

    #[test]
    fn companion_matrix_roots() {
        // p(z) = (z + 1)(z − 2)(z + 3)(z² − z + 2.5): roots −1, 2, −3, 0.5 ± 1.5i.
        let roots = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(2.0, 0.0),
            Complex64::new(-3.0, 0.0),
            Complex64::new(0.5, 1.5),
            Complex64::new(0.5, -1.5),
        ];
        // Monic coefficients from the roots, highest degree first.
        let mut coeffs = vec![Complex64::new(1.0, 0.0)];
        for r in &roots {
            let mut next = coeffs.clone();
            next.push(Complex64::new(0.0, 0.0));
            for (i, c) in coeffs.iter().enumerate() {
                next[i + 1] -= r * c;
            }
            coeffs = next;
        }
        let n = roots.len();
        let mut m = DMatrix::zeros(n, n);
        for j in 0..n {
            m[(0, j)] = -coeffs[j + 1].re;
        }
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        let got = eig(&m).expect("eigenvalues");
        let rel = max_relative_error(&got, &roots);
        assert!(rel <= 1e-10, "{rel:e} {got:?}");
    }

    #[test]
    fn triangular_matrix_gives_its_diagonal_exactly() {
        let mut rng = ChaCha8Rng::seed_from_u64(37);
        let n = 9;
        let m = DMatrix::from_fn(n, n, |i, j| {
            if i <= j {
                rng.random_range(-5.0..5.0)
            } else {
                0.0
            }
        });
        let mut got: Vec<f64> = eig(&m)
            .expect("eigenvalues")
            .iter()
            .map(|z| {
                assert_eq!(z.im.to_bits(), 0);
                z.re
            })
            .collect();
        let mut want: Vec<f64> = m.diagonal().iter().copied().collect();
        got.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        assert_eq!(got, want);
    }

    #[test]
    fn zero_matrix_has_zero_eigenvalues() {
        let got = eig(&DMatrix::zeros(6, 6)).expect("eigenvalues");
        assert_eq!(got, vec![Complex64::new(0.0, 0.0); 6]);
    }

    #[test]
    fn cyclic_permutation_needs_exceptional_shifts() {
        // Orthogonal and Hessenberg: the standard shifts are both 0 and the iteration would
        // stand still without the exceptional shifts.
        let n = 6;
        let m = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        let want: Vec<Complex64> = (0..n)
            .map(|k| Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / n as f64))
            .collect();
        let got = eig(&m).expect("eigenvalues");
        assert!(multiset_distance(&got, &want) <= 1e-12, "{got:?}");
    }

    #[test]
    fn graded_similarity_spanning_1e300_is_balanced_away() {
        // D A D⁻¹ with D from 1e-150 to 1e150: entries range over 1e-300 .. 1e300 but the
        // spectrum is A's.
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        let n = 9;
        let (d, spectrum) =
            block_diagonal(&[-1.0, 0.5, 2.0, -3.0, 6.0], &[(-0.5, 1.0), (1.5, 0.5)]);
        let q = random_orthogonal(&mut rng, n);
        let a = &q * d * q.transpose();
        let scale = |i: usize| 10f64.powf(-150.0 + 300.0 * i as f64 / (n - 1) as f64);
        let m = DMatrix::from_fn(n, n, |i, j| scale(i) * a[(i, j)] / scale(j));
        assert!(m.iter().any(|x| x.abs() > 1e250) && m.iter().any(|x| x.abs() < 1e-250));
        let got = eig(&m).expect("eigenvalues");
        assert!(
            got.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
            "{got:?}"
        );
        let rel = max_relative_error(&got, &spectrum);
        assert!(rel <= 1e-8, "{rel:e} {got:?}");
    }

    #[test]
    fn scattered_1e300_and_1e_minus_300_entries_give_finite_eigenvalues() {
        let mut rng = ChaCha8Rng::seed_from_u64(43);
        let n = 9;
        let m = DMatrix::from_fn(n, n, |_, _| {
            let e = [-300, 0, 300][rng.random_range(0..3)];
            rng.random_range(-1.0..1.0) * 10f64.powi(e)
        });
        let got = eig(&m).expect("eigenvalues");
        assert!(
            got.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
            "{got:?}"
        );
        // The trace survives any similarity, up to rounding of the largest entries.
        let trace: f64 = got.iter().map(|z| z.re).sum();
        assert!(
            (trace - m.trace()).abs() <= 1e-10 * m.norm(),
            "{trace:e} vs {:e}",
            m.trace()
        );
        assert_pairing_exact(&got);
    }

    #[test]
    fn non_finite_input_is_rejected() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = DMatrix::<f64>::identity(4, 4);
            m[(2, 1)] = bad;
            assert_eq!(eig(&m), Err(PlaceError::NonFinite("matrix")));
        }
    }

    #[test]
    fn short_slices_are_shape_errors() {
        let mut a = [0.0; 8];
        let mut out = [Complex64::new(0.0, 0.0); 3];
        assert!(matches!(
            eigenvalues_in_place(&mut a, 3, &mut out),
            Err(PlaceError::Shape(_))
        ));
        let mut a = [0.0; 9];
        let mut out = [Complex64::new(0.0, 0.0); 2];
        assert!(matches!(
            eigenvalues_in_place(&mut a, 3, &mut out),
            Err(PlaceError::Shape(_))
        ));
    }

    /// A semisimple eigenvalue repeated up to four times and small against ‖A‖, as a closed
    /// loop with a pole repeated rank(B) times has: its block stays λI to within ε‖H‖ and
    /// needs the stagnation test to deflate (the relative test alone ran out of iterations).
    #[test]
    fn small_repeated_semisimple_eigenvalue_deflates() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for trial in 0..200 {
            let n = rng.random_range(4..=12);
            let repeats = rng.random_range(2..=4.min(n - 2));
            let small = rng.random_range(0.1..0.5);
            let mut reals = vec![small; repeats];
            while reals.len() < n - 2 {
                reals.push(rng.random_range(-5.0..-1.0));
            }
            let (d, spectrum) = block_diagonal(&reals, &[(-4.2, 2.2)]);
            let t = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let Some(t_inv) = t.clone().try_inverse() else {
                continue;
            };
            let m = &t * d * &t_inv;
            let got = eig(&m).unwrap_or_else(|e| panic!("trial {trial} (n = {n}): {e}"));
            // A semisimple eigenvalue moves by up to κ(T) ε ‖A‖ under rounding.
            let bound = 1e3 * t.norm() * t_inv.norm() * f64::EPSILON * m.norm() / small;
            let rel = max_relative_error(&got, &spectrum);
            assert!(rel <= bound.max(1e-10), "trial {trial} (n = {n}): {rel:e}");
        }
    }

    #[test]
    fn empty_and_scalar_matrices() {
        assert_eq!(eigenvalues_in_place(&mut [], 0, &mut []), Ok(()));
        let mut out = [Complex64::new(9.0, 9.0)];
        eigenvalues_in_place(&mut [-2.5], 1, &mut out).expect("1x1");
        assert_eq!(out[0], Complex64::new(-2.5, 0.0));
    }
}
