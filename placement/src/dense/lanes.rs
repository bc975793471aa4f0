//! The short vector loops of the sweeps and the Jacobi kernels on two-lane SIMD values
//! (`wide::f64x2`: SSE2 on x86-64, plain arrays elsewhere). Their columns are 9 long, too short
//! for the compiler's own vectorisation, which packs across columns and spends its time
//! shuffling. Every lane does the scalar arithmetic (no fused multiply-add), so the results do
//! not depend on the instruction set.

use wide::f64x2;

fn pair(x: &[f64; 2]) -> f64x2 {
    f64x2::new(*x)
}

/// Σ aₖ bₖ with four partial sums (lanes 0, 1 and 2, 3 of two vectors), so that the additions of
/// a short product do not wait on each other: the sweep's dot products are its critical path.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let (a4, a_rest) = a.as_chunks::<4>();
    let (b4, b_rest) = b.as_chunks::<4>();
    let (mut low, mut high) = (f64x2::ZERO, f64x2::ZERO);
    for (x, y) in a4.iter().zip(b4) {
        low += f64x2::new([x[0], x[1]]) * f64x2::new([y[0], y[1]]);
        high += f64x2::new([x[2], x[3]]) * f64x2::new([y[2], y[3]]);
    }
    let tail: f64 = a_rest.iter().zip(b_rest).map(|(x, y)| x * y).sum();
    let ([l0, l1], [h0, h1]) = (low.to_array(), high.to_array());
    (l0 + h0) + (l1 + h1) + tail
}

/// [a · b, a · c], each summed as [`dot`] sums it (the same bits), in one pass over a.
#[inline(always)]
pub(crate) fn dot2(a: &[f64], b: &[f64], c: &[f64]) -> [f64; 2] {
    debug_assert!(a.len() == b.len() && a.len() == c.len());
    let (a4, a_rest) = a.as_chunks::<4>();
    let (b4, b_rest) = b.as_chunks::<4>();
    let (c4, c_rest) = c.as_chunks::<4>();
    let (mut bl, mut bh, mut cl, mut ch) = (f64x2::ZERO, f64x2::ZERO, f64x2::ZERO, f64x2::ZERO);
    for ((x, y), z) in a4.iter().zip(b4).zip(c4) {
        let (xl, xh) = (f64x2::new([x[0], x[1]]), f64x2::new([x[2], x[3]]));
        bl += xl * f64x2::new([y[0], y[1]]);
        bh += xh * f64x2::new([y[2], y[3]]);
        cl += xl * f64x2::new([z[0], z[1]]);
        ch += xh * f64x2::new([z[2], z[3]]);
    }
    let tail = |rest: &[f64]| -> f64 { a_rest.iter().zip(rest).map(|(x, y)| x * y).sum() };
    let sum = |low: f64x2, high: f64x2, rest: &[f64]| {
        let ([l0, l1], [h0, h1]) = (low.to_array(), high.to_array());
        (l0 + h0) + (l1 + h1) + tail(rest)
    };
    [sum(bl, bh, b_rest), sum(cl, ch, c_rest)]
}

/// v ← v + a·w, element by element.
#[inline(always)]
pub(crate) fn add_scaled(v: &mut [f64], a: &[f64], w: f64) {
    let (vp, v_rest) = v.as_chunks_mut::<2>();
    let (ap, a_rest) = a.as_chunks::<2>();
    let w2 = f64x2::splat(w);
    for (v, a) in vp.iter_mut().zip(ap) {
        *v = (pair(v) + pair(a) * w2).to_array();
    }
    for (v, &a) in v_rest.iter_mut().zip(a_rest) {
        *v += a * w;
    }
}

/// x ← s·w, with the change s·w − x written to `delta`, element by element (an update's new
/// columns and the Δ that the inverse tracking reads, in one pass; s = 1 copies w exactly).
#[inline(always)]
pub(crate) fn replace_scaled(x: &mut [f64], w: &[f64], s: f64, delta: &mut [f64]) {
    let (xp, x_rest) = x.as_chunks_mut::<2>();
    let (wp, w_rest) = w.as_chunks::<2>();
    let (dp, d_rest) = delta.as_chunks_mut::<2>();
    let s2 = f64x2::splat(s);
    for ((x, w), d) in xp.iter_mut().zip(wp).zip(dp.iter_mut()) {
        let new = pair(w) * s2;
        *d = (new - pair(x)).to_array();
        *x = new.to_array();
    }
    for ((x, &w), d) in x_rest.iter_mut().zip(w_rest).zip(d_rest) {
        let new = w * s;
        *d = new - *x;
        *x = new;
    }
}

/// out ← A B for column-major A (rows × k) and B (k × cols), `out` rows × cols: column by
/// column as sums of scaled columns of A (a general gemm's packing costs more than a 9 × 9
/// product itself).
#[inline(always)]
pub(crate) fn product(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    let k = a.len() / rows;
    for (col, b_col) in out.chunks_exact_mut(rows).zip(b.chunks_exact(k)) {
        col.fill(0.0);
        for (a_col, &w) in a.chunks_exact(rows).zip(b_col) {
            add_scaled(col, a_col, w);
        }
    }
}

/// out ← Aᵀ B for column-major A (rows × p) and B (rows × q), `out` p × q: every entry one
/// [`dot`] of two columns.
#[inline(always)]
pub(crate) fn transposed_product(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    let p = a.len() / rows;
    for (out_col, b_col) in out.chunks_exact_mut(p).zip(b.chunks_exact(rows)) {
        for (o, a_col) in out_col.iter_mut().zip(a.chunks_exact(rows)) {
            *o = dot(a_col, b_col);
        }
    }
}

/// v ← v − (a·wa + b·wb), element by element.
#[inline(always)]
pub(crate) fn subtract_two_scaled(v: &mut [f64], a: &[f64], b: &[f64], wa: f64, wb: f64) {
    let (vp, v_rest) = v.as_chunks_mut::<2>();
    let (ap, a_rest) = a.as_chunks::<2>();
    let (bp, b_rest) = b.as_chunks::<2>();
    let (wa2, wb2) = (f64x2::splat(wa), f64x2::splat(wb));
    for ((v, a), b) in vp.iter_mut().zip(ap).zip(bp) {
        *v = (pair(v) - (pair(a) * wa2 + pair(b) * wb2)).to_array();
    }
    for ((v, &a), &b) in v_rest.iter_mut().zip(a_rest).zip(b_rest) {
        *v -= a * wa + b * wb;
    }
}

/// [x, y] ← [c x − s y, s x + c y], element by element.
#[inline(always)]
pub(crate) fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    // c x + (−s) y is c x − s y to the bit.
    mix(x, y, [[c, -s], [s, c]]);
}

/// [x, y] ← [m₀₀ x + m₀₁ y, m₁₀ x + m₁₁ y], element by element.
#[inline(always)]
pub(crate) fn mix(x: &mut [f64], y: &mut [f64], m: [[f64; 2]; 2]) {
    let (xp, x_rest) = x.as_chunks_mut::<2>();
    let (yp, y_rest) = y.as_chunks_mut::<2>();
    let [[a, b], [c, d]] = m;
    let (a2, b2, c2, d2) = (
        f64x2::splat(a),
        f64x2::splat(b),
        f64x2::splat(c),
        f64x2::splat(d),
    );
    for (x, y) in xp.iter_mut().zip(yp.iter_mut()) {
        let (xv, yv) = (pair(x), pair(y));
        *x = (a2 * xv + b2 * yv).to_array();
        *y = (c2 * xv + d2 * yv).to_array();
    }
    for (x, y) in x_rest.iter_mut().zip(y_rest.iter_mut()) {
        let (xp, yq) = (*x, *y);
        *x = a * xp + b * yq;
        *y = c * xp + d * yq;
    }
}

/// max |x_k| (0 for an empty x; NaN entries are passed over, as by `f64::max`).
#[inline(always)]
pub(crate) fn max_abs(x: &[f64]) -> f64 {
    let (xp, rest) = x.as_chunks::<2>();
    let mut big = f64x2::ZERO;
    for x in xp {
        big = big.max(pair(x).abs());
    }
    let [b0, b1] = big.to_array();
    rest.iter().fold(b0.max(b1), |m, e| m.max(e.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize, seed: usize) -> Vec<f64> {
        (0..n)
            .map(|k| ((k * 7 + seed * 3) as f64 * 0.37).sin())
            .collect()
    }

    /// x ← s·w and Δ as scalar loops give them, with and without a remainder lane; s = 1
    /// copies w bit for bit.
    #[test]
    fn replace_scaled_writes_the_column_and_its_change() {
        for n in [0, 1, 2, 5, 9] {
            let (old, w) = (data(n, 4), data(n, 5));
            for s in [1.0, -0.7] {
                let (mut x, mut delta) = (old.clone(), vec![f64::NAN; n]);
                replace_scaled(&mut x, &w, s, &mut delta);
                for k in 0..n {
                    assert_eq!(x[k].to_bits(), (w[k] * s).to_bits(), "n = {n}");
                    assert_eq!(delta[k].to_bits(), (w[k] * s - old[k]).to_bits(), "n = {n}");
                }
            }
        }
    }

    /// Against plain scalar loops, for lengths with and without a remainder lane.
    #[test]
    fn lanes_do_the_scalar_arithmetic() {
        for n in [0, 1, 2, 3, 4, 5, 8, 9, 13] {
            let (a, b, v) = (data(n, 1), data(n, 2), data(n, 3));
            let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!(
                (dot(&a, &b) - plain).abs() <= 1e-15 * (1.0 + plain.abs()),
                "n = {n}"
            );
            let [ab, av] = dot2(&a, &b, &v);
            assert_eq!(ab.to_bits(), dot(&a, &b).to_bits());
            assert_eq!(av.to_bits(), dot(&a, &v).to_bits());

            let mut u = v.clone();
            add_scaled(&mut u, &a, -0.9);
            for k in 0..n {
                assert_eq!(u[k], v[k] + a[k] * -0.9);
            }

            let mut w = v.clone();
            subtract_two_scaled(&mut w, &a, &b, 0.3, -1.7);
            for k in 0..n {
                assert_eq!(w[k], v[k] - (a[k] * 0.3 + b[k] * -1.7));
            }

            let (mut x, mut y) = (a.clone(), b.clone());
            let (c, s) = (0.6, 0.8);
            rotate(&mut x, &mut y, c, s);
            for k in 0..n {
                assert_eq!(x[k], c * a[k] - s * b[k]);
                assert_eq!(y[k], s * a[k] + c * b[k]);
            }

            // Aᵀ B with A = [a v] and B = [b], as dots of the columns.
            let stacked: Vec<f64> = a.iter().chain(&v).copied().collect();
            let mut atb = [f64::NAN; 2];
            if n > 0 {
                transposed_product(&stacked, &b, n, &mut atb);
                assert_eq!(
                    atb.map(f64::to_bits),
                    [dot(&a, &b), dot(&v, &b)].map(f64::to_bits)
                );
            }

            let (mut x, mut y) = (a.clone(), b.clone());
            let m = [[0.3, -1.1], [2.5, 0.7]];
            mix(&mut x, &mut y, m);
            for k in 0..n {
                assert_eq!(x[k], m[0][0] * a[k] + m[0][1] * b[k]);
                assert_eq!(y[k], m[1][0] * a[k] + m[1][1] * b[k]);
            }

            let plain = a.iter().fold(0.0_f64, |big, e| big.max(e.abs()));
            assert_eq!(max_abs(&a), plain, "n = {n}");
            let mut holed = a.clone();
            if let Some(first) = holed.first_mut() {
                *first = f64::NAN;
                let rest = a[1..].iter().fold(0.0_f64, |big, e| big.max(e.abs()));
                assert_eq!(max_abs(&holed), rest, "NaN passed over, n = {n}");
            }
        }
    }
}
