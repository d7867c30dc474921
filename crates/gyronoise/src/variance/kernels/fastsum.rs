//! Lag-product sums by FFT, for the O(N log N) forms of Thêo1 (see [`crate::variance::theo1`]).
//!
//! * [`autocorr`]: `R(L) = sum_j x_j x_{j+L}` for every lag `0 <= L <= max_lag`
//!   (Wiener–Khinchin: the inverse transform of `|X(f)|^2` of the zero-padded series).
//! * [`convolve`]: the full linear convolution of two sequences.
//! * [`upper_half_conv`]: `H(s) = sum_{a < b, a + b = s} w_a v_b`, the part of the
//!   convolution on one side of its anti-diagonal, by divide and conquer (each split adds
//!   the full convolution of the left half of `w` with the right half of `v`), so
//!   O(n log^2 n).
//!
//! * [`Spectra`]: forward real transforms of one size, for sums evaluated in the
//!   frequency domain (Parseval) by the total family (see [`crate::variance::mtotvar`]), with the
//!   per-bin rounding model their guards use ([`Spectra::bin_err`]).
//! * [`window_sums`], [`window_sums_dd`]: all sums of `w` consecutive values, from
//!   double-double (compensated) prefix sums, accurate to a few ulps of each sum.
//!
//! Short inputs use the direct sums, which are faster there and exact up to rounding.

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::{Arc, Mutex, OnceLock};

/// The forward and inverse real FFTs of `size`, from one planner for the whole process:
/// a plan's twiddle factors (a sine and cosine each) are computed once per size rather
/// than at every call (a dense tau grid makes hundreds of transforms of a few sizes).
pub(crate) fn plans(size: usize) -> (Arc<dyn RealToComplex<f64>>, Arc<dyn ComplexToReal<f64>>) {
    static PLANNER: OnceLock<Mutex<RealFftPlanner<f64>>> = OnceLock::new();
    let mut p = PLANNER
        .get_or_init(|| Mutex::new(RealFftPlanner::new()))
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    (p.plan_fft_forward(size), p.plan_fft_inverse(size))
}

/// Below this length (of the shorter operand) the direct O(n m) sums are used.
const DIRECT_MAX: usize = 48;

/// The smallest `2^a 3^b 5^c >= n` (sizes the FFT handles fastest).
pub(crate) fn fft_size(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut p = p35;
            while p < n {
                p *= 2;
            }
            best = best.min(p);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// `R(L) = sum_{j=0}^{len-1-L} x_j x_{j+L}` for `L = 0..=max_lag` (zero past the end).
pub(crate) fn autocorr(x: &[f64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = vec![0.0; max_lag + 1];
    let lags = max_lag.min(n.saturating_sub(1));
    if n == 0 {
        return out;
    }
    if n <= DIRECT_MAX || lags <= 8 {
        for (l, o) in out.iter_mut().enumerate().take(lags + 1) {
            *o = x[..n - l].iter().zip(&x[l..]).map(|(a, b)| a * b).sum();
        }
        return out;
    }
    let size = fft_size(n + lags);
    let (fwd, inv) = plans(size);
    let mut buf = fwd.make_input_vec();
    buf[..n].copy_from_slice(x);
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).expect("fft sizes match");
    for c in spec.iter_mut() {
        *c = Complex::new(c.norm_sqr(), 0.0);
    }
    inv.process(&mut spec, &mut buf).expect("fft sizes match");
    let scale = 1.0 / size as f64;
    for (o, &b) in out.iter_mut().zip(&buf).take(lags + 1) {
        *o = b * scale;
    }
    out
}

/// The linear convolution `c_s = sum_a a_a b_{s-a}`, `s = 0..len(a)+len(b)-1`.
pub(crate) fn convolve(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let n = a.len() + b.len() - 1;
    let mut out = vec![0.0; n];
    if a.len().min(b.len()) <= DIRECT_MAX {
        for (i, &ai) in a.iter().enumerate() {
            for (o, &bj) in out[i..].iter_mut().zip(b) {
                *o += ai * bj;
            }
        }
        return out;
    }
    let size = fft_size(n);
    let (fwd, inv) = plans(size);
    let mut ba = fwd.make_input_vec();
    ba[..a.len()].copy_from_slice(a);
    let mut sa = fwd.make_output_vec();
    fwd.process(&mut ba, &mut sa).expect("fft sizes match");
    let mut bb = fwd.make_input_vec();
    bb[..b.len()].copy_from_slice(b);
    let mut sb = fwd.make_output_vec();
    fwd.process(&mut bb, &mut sb).expect("fft sizes match");
    for (x, y) in sa.iter_mut().zip(&sb) {
        *x *= *y;
    }
    // The DC and Nyquist bins of a real signal's product spectrum are real.
    sa[0].im = 0.0;
    if let Some(last) = sa.last_mut() {
        if size.is_multiple_of(2) {
            last.im = 0.0;
        }
    }
    inv.process(&mut sa, &mut ba).expect("fft sizes match");
    let scale = 1.0 / size as f64;
    for (o, &v) in out.iter_mut().zip(&ba) {
        *o = v * scale;
    }
    out
}

/// `H(s) = sum_{a < b, a + b = s} w_a v_b` for `s = 0..len(w)+len(v)-1`
/// (`w`, `v` of one length `n`): O(n log^2 n).
pub(crate) fn upper_half_conv(w: &[f64], v: &[f64]) -> Vec<f64> {
    assert_eq!(w.len(), v.len());
    let n = w.len();
    let mut out = vec![0.0; (2 * n).saturating_sub(1)];
    half_rec(w, v, 0, n, &mut out);
    out
}

/// Adds the pairs `lo <= a < b < hi` to `out`.
fn half_rec(w: &[f64], v: &[f64], lo: usize, hi: usize, out: &mut [f64]) {
    if hi - lo <= DIRECT_MAX {
        for a in lo..hi {
            for b in a + 1..hi {
                out[a + b] += w[a] * v[b];
            }
        }
        return;
    }
    let mid = lo + (hi - lo) / 2;
    // a in [lo, mid), b in [mid, hi): every pair has a < b.
    let c = convolve(&w[lo..mid], &v[mid..hi]);
    for (o, &t) in out[lo + mid..].iter_mut().zip(&c) {
        *o += t;
    }
    half_rec(w, v, lo, mid, out);
    half_rec(w, v, mid, hi, out);
}

/// Forward real FFTs of one size `n` (zero-padded inputs): `X(f) = sum_k x_k e^{-2 pi i f k / n}`
/// for the bins `f = 0..=n/2`.
pub(crate) struct Spectra {
    size: usize,
    fwd: Arc<dyn RealToComplex<f64>>,
}

/// The per-bin rounding model of [`Spectra::bin_err`]: `KAPPA eps log2(n) ||x||_2`.
const BIN_ERR_KAPPA: f64 = 4.0;

impl Spectra {
    /// Transforms of the smallest fast size ([`fft_size`]) that is at least `min_len`.
    pub(crate) fn new(min_len: usize) -> Self {
        let size = fft_size(min_len.max(2));
        let fwd = plans(size).0;
        Spectra { size, fwd }
    }

    /// The spectrum of `x` zero-padded to `n` (`x.len() <= n`), bins `0..=n/2`.
    pub(crate) fn of(&self, x: &[f64]) -> Vec<Complex<f64>> {
        let mut buf = self.fwd.make_input_vec();
        buf[..x.len()].copy_from_slice(x);
        let mut spec = self.fwd.make_output_vec();
        self.fwd
            .process(&mut buf, &mut spec)
            .expect("fft sizes match");
        spec
    }

    /// The (real) spectrum of the even circular sequence `w_{|L|}`, `|L| < w.len()`
    /// (`2 w.len() - 1 <= n`): `W(f) = w_0 + 2 sum_{L>=1} w_L cos(2 pi f L / n)`.
    pub(crate) fn of_even(&self, w: &[f64]) -> Vec<Complex<f64>> {
        let mut buf = self.fwd.make_input_vec();
        if let Some((&w0, rest)) = w.split_first() {
            buf[0] = w0;
            for (l, &v) in rest.iter().enumerate() {
                buf[l + 1] = v;
                buf[self.size - 1 - l] = v;
            }
        }
        let mut spec = self.fwd.make_output_vec();
        self.fwd
            .process(&mut buf, &mut spec)
            .expect("fft sizes match");
        spec
    }

    /// The rounding model the guards use: every bin of [`Spectra::of`] is taken to be
    /// within `4 eps log2(n) ||x||_2` of the exact transform of the (rounded) input. The
    /// rounding of the `log2 n` butterfly stages adds up, in each bin, to about
    /// `eps sqrt(log2 n) ||x||_2` for any input (it is spread over the bins like white
    /// noise, Higham, *Accuracy and Stability of Numerical Algorithms*, §24.1, bounds its
    /// 2-norm by about `6.7 eps log2(n) sqrt(n) ||x||_2`); the factor `4 sqrt(log2 n)`
    /// above that is the margin. `norm2` is `||x||_2`.
    pub(crate) fn bin_err(&self, norm2: f64) -> f64 {
        BIN_ERR_KAPPA * f64::EPSILON * (self.size as f64).log2().max(1.0) * norm2
    }

    /// `(1/n) sum_{f=0}^{n-1} g(f)` for a Hermitian `g` (`g(n - f) = conj g(f)`, as for any
    /// product of spectra of real sequences and their conjugates) given by its real part
    /// on the bins `0..=n/2`, and a bound on its rounding error. `terms(f)` returns
    /// `(Re g(f), e_abs(f), e_ind(f))`: two bounds on the error of `g(f)`, `e_abs` for
    /// errors that may have the same sign in every bin (those of the data's own spectrum,
    /// and of products), `e_ind` for errors that are a fixed pattern independent of the
    /// other factors (the rounding of the transform of a weight sequence, which does not
    /// depend on the data). The bound is `(1/n) (sum_f e_abs(f) + 8 (sum_f e_ind(f)^2)^(1/2))`:
    /// the second sum is of independent zero-mean terms of bounded size, which exceeds
    /// 8 standard deviations with probability below `2 e^-32` (Hoeffding). Compensated
    /// (Neumaier) summation of `g`.
    pub(crate) fn hermitian_sum(
        &self,
        mut terms: impl FnMut(usize) -> (f64, f64, f64),
    ) -> (f64, f64) {
        let n = self.size;
        let mut sum = Neumaier::default();
        let (mut abs, mut ind2) = (0.0, 0.0);
        for f in 0..=n / 2 {
            let mult = if f == 0 || 2 * f == n { 1.0 } else { 2.0 };
            let (g, ea, ei) = terms(f);
            sum.add(mult * g);
            abs += mult * ea;
            ind2 += (mult * ei) * (mult * ei);
        }
        let scale = 1.0 / n as f64;
        (
            sum.value() * scale,
            (abs + HOEFFDING_SIGMAS * ind2.sqrt()) * scale,
        )
    }
}

/// See [`Spectra::hermitian_sum`].
const HOEFFDING_SIGMAS: f64 = 8.0;

/// The Euclidean norm of `x`.
pub(crate) fn norm2(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Compensated (Neumaier) summation: the crate's one implementation.
pub(crate) use crate::sum::Neumaier;

/// A double-double number `hi + lo` (`|lo| <= ulp(hi) / 2`).
pub(crate) type Dd = (f64, f64);

/// `a + b` exactly, as `(s, e)` with `s = fl(a + b)` (Knuth's TwoSum).
pub(crate) fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a + b` in double-double (error about `eps^2 (|a| + |b|)`).
fn dd_add(a: Dd, b: Dd) -> Dd {
    let (s, e) = two_sum(a.0, b.0);
    let e = e + (a.1 + b.1);
    let hi = s + e;
    (hi, e - (hi - s))
}

/// `a - b` in double-double.
pub(crate) fn dd_sub(a: Dd, b: Dd) -> Dd {
    dd_add(a, (-b.0, -b.1))
}

/// The sums of every `w` consecutive values of `x` (`x.len() - w + 1` of them, none if
/// `w` is 0 or longer than `x`), as differences of double-double prefix sums: each is
/// within a few `eps^2 sum |x|` of the exact sum of its values.
pub(crate) fn window_sums_dd(x: &[Dd], w: usize) -> Vec<Dd> {
    if w == 0 || w > x.len() {
        return Vec::new();
    }
    let mut pre = Vec::with_capacity(x.len() + 1);
    let mut acc: Dd = (0.0, 0.0);
    pre.push(acc);
    for &v in x {
        acc = dd_add(acc, v);
        pre.push(acc);
    }
    (0..=x.len() - w)
        .map(|k| dd_sub(pre[k + w], pre[k]))
        .collect()
}

/// [`window_sums_dd`] of plain values.
pub(crate) fn window_sums(x: &[f64], w: usize) -> Vec<Dd> {
    let xd: Vec<Dd> = x.iter().map(|&v| (v, 0.0)).collect();
    window_sums_dd(&xd, w)
}

/// Reused FFT plans and buffers for many cross-correlations of varying sizes (the
/// divide and conquer over a wedge of lag products, `super::bands`, calls it at every
/// level).
pub(crate) struct Correlator {
    buf_a: Vec<f64>,
    buf_b: Vec<f64>,
    spec_a: Vec<realfft::num_complex::Complex<f64>>,
    spec_b: Vec<realfft::num_complex::Complex<f64>>,
    scratch: Vec<realfft::num_complex::Complex<f64>>,
    /// Plans shared with some other correlators and dropped with the last of them,
    /// instead of the process' ([`plans`]).
    planner: Option<Arc<Mutex<RealFftPlanner<f64>>>>,
}

impl Correlator {
    pub(crate) fn new() -> Self {
        Correlator {
            buf_a: Vec::new(),
            buf_b: Vec::new(),
            spec_a: Vec::new(),
            spec_b: Vec::new(),
            scratch: Vec::new(),
            planner: None,
        }
    }

    /// A correlator whose plans come from `planner`: for correlations of many sizes
    /// that scale with the series (the process' plans are kept for its whole life, their
    /// twiddle factors summing to a fraction of the series per size).
    pub(crate) fn with_plans(planner: Arc<Mutex<RealFftPlanner<f64>>>) -> Self {
        Correlator {
            planner: Some(planner),
            ..Self::new()
        }
    }

    /// Room for correlations with a `b` of up to `len` values, reserved now (by the
    /// thread that will free it).
    pub(crate) fn reserve(&mut self, len: usize) {
        let size = fft_size(len.max(1));
        let half = size / 2 + 1;
        self.buf_a.reserve(size);
        self.buf_b.reserve(size);
        self.spec_a.reserve(half);
        self.spec_b.reserve(half);
    }

    /// `out[j] = sum_q a_q b_{q+j}` for `j < out.len()` (`b.len() >= a.len() + out.len() - 1`),
    /// by FFT of size `size` (>= `b.len()`: the circular correlation wraps only into lags
    /// that are not returned). Returns the size used.
    pub(crate) fn correlate(&mut self, a: &[f64], b: &[f64], out: &mut [f64]) -> usize {
        debug_assert!(b.len() + 1 >= a.len() + out.len());
        let size = fft_size(b.len());
        let (fwd, inv) = match &self.planner {
            Some(p) => {
                let mut p = p.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                (p.plan_fft_forward(size), p.plan_fft_inverse(size))
            }
            None => plans(size),
        };
        let half = size / 2 + 1;
        let zero = realfft::num_complex::Complex::new(0.0, 0.0);
        self.buf_a.clear();
        self.buf_a.extend_from_slice(a);
        self.buf_a.resize(size, 0.0);
        self.buf_b.clear();
        self.buf_b.extend_from_slice(b);
        self.buf_b.resize(size, 0.0);
        self.spec_a.resize(half, zero);
        self.spec_b.resize(half, zero);
        let need = fwd.get_scratch_len().max(inv.get_scratch_len());
        if self.scratch.len() < need {
            self.scratch.resize(need, zero);
        }
        fwd.process_with_scratch(&mut self.buf_a, &mut self.spec_a, &mut self.scratch)
            .expect("fft sizes match");
        fwd.process_with_scratch(&mut self.buf_b, &mut self.spec_b, &mut self.scratch)
            .expect("fft sizes match");
        for (sa, sb) in self.spec_a.iter_mut().zip(&self.spec_b) {
            *sa = sa.conj() * sb;
        }
        // The DC and Nyquist bins of a real signal's spectrum are real.
        self.spec_a[0].im = 0.0;
        if size.is_multiple_of(2) {
            self.spec_a[half - 1].im = 0.0;
        }
        inv.process_with_scratch(&mut self.spec_a, &mut self.buf_a, &mut self.scratch)
            .expect("fft sizes match");
        let scale = 1.0 / size as f64;
        for (o, &v) in out.iter_mut().zip(&self.buf_a) {
            *o = v * scale;
        }
        size
    }
}

/// Relative rounding bound of one FFT correlation output, per `log2(size)`, in units of
/// `eps ||a||_2 ||b||_2` (the normwise bound of an FFT product, Higham, "Accuracy and
/// Stability of Numerical Algorithms", §24.1: each transform is accurate to a small
/// multiple of `eps log2(size)` in 2-norm; three transforms and the pointwise product).
/// The tests (`variance::allm`) measure the actual errors below 1/10 of the resulting
/// bounds (about 1/40 on white, flicker and random-walk series).
pub(crate) const FFT_ERR_PER_LOG2: f64 = 6.0;

/// `sum_{i < n} a_i b_i` in four lanes (vectorised, fixed order).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let chunks = n / 4;
    for k in 0..chunks {
        for (l, s) in acc.iter_mut().enumerate() {
            let i = 4 * k + l;
            *s += a[i] * b[i];
        }
    }
    let mut tail = 0.0;
    for i in 4 * chunks..n {
        tail += a[i] * b[i];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Prefix sums of squares `q[k] = sum_{j<k} w_j^2` (Neumaier-compensated, so each is
/// accurate to about 2 eps of itself).
pub(crate) fn prefix_squares(w: &[f64]) -> Vec<f64> {
    let mut q = Vec::with_capacity(w.len() + 1);
    q.push(0.0);
    let mut acc = Neumaier::default();
    for &v in w {
        acc.add(v * v);
        q.push(acc.value());
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::white;

    fn close(a: f64, b: f64, scale: f64) {
        assert!(
            (a - b).abs() <= crate::prec::FFT_CORRELATION_SCALE_REL * scale,
            "{a} vs {b}"
        );
    }

    #[test]
    fn matches_direct_sums() {
        for &n in &[1usize, 5, 49, 50, 97, 300] {
            let x = white(n, n as u64);
            let y = white(n, 7 + n as u64);
            let scale: f64 = x.iter().map(|v| v * v).sum::<f64>() + 1.0;
            let r = autocorr(&x, n + 3);
            for l in 0..=n + 3 {
                let d: f64 = (0..n.saturating_sub(l)).map(|j| x[j] * x[j + l]).sum();
                close(r[l], d, scale);
            }
            let c = convolve(&x, &y[..n / 2 + 1]);
            for (s, &cs) in c.iter().enumerate() {
                let d: f64 = (0..n)
                    .filter(|&a| s >= a && s - a <= n / 2)
                    .map(|a| x[a] * y[s - a])
                    .sum();
                close(cs, d, scale);
            }
            let h = upper_half_conv(&x, &y);
            for (s, &hs) in h.iter().enumerate() {
                let d: f64 = (0..n)
                    .filter(|&a| s >= a && s - a < n && a < s - a)
                    .map(|a| x[a] * y[s - a])
                    .sum();
                close(hs, d, scale);
            }
        }
        assert_eq!(fft_size(97), 100);
        assert_eq!(fft_size(1025), 1080);
    }
}
