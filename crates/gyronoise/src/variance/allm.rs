//! The overlapping Allan variance, the modified Allan variance and the overlapping
//! Hadamard variance at many averaging factors at once (the `all` grid), O(N log^2 N)
//! for all of them instead of O(N) each, in memory bounded by a fraction of the series.
//!
//! NIST SP 1065 eq. 11 needs, at factor m, the sum
//! `S(m) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2` over the `N + 1` phase
//! points: a stencil sum with the stencil `(1, -2, 1)`, expanded into windows of the
//! prefix sums of `x^2` and lag sums `sum x_p x_{p+m}`, `sum x_p x_{p+2m}` over ranges of
//! `p` that depend on m. [`super::bands`] evaluates them band of factors by band of
//! factors from block transforms of the series; MVAR (SP 1065 eq. 14) is the stencil
//! `(-1, 3, -3, 1)` on the running sum of the phase, OHVAR (eq. 20) the same stencil on
//! the phase.
//!
//! Before expanding, a least-squares line is removed from the phase (a quadratic for the
//! third differences): the differences annihilate it, so `S(m)` is unchanged in exact
//! arithmetic, and a drift (a rate offset) would otherwise make every expanded term huge.
//! The detrended sequences are generated piece by piece ([`super::seq`]), never stored.
//!
//! **Cancellation.** Each `S(m)` is then a difference of terms of the order of
//! `sum x^2`. Every term carries a rounding bound (FFT outputs: a small multiple of
//! `eps log2(size)` times the norms of the correlated segments; direct sums: `n eps`
//! times the norms), and wherever the bound exceeds `MANY_MAX_REL` of `S(m)` the point
//! is recomputed by the direct O(N) sum ([`super::oavar`]). For white FM that is the
//! smallest factors (the short-tau variance is small against `sum x^2`); for phase
//! dominated by low frequencies (random walk FM) it is most of them, and the `all` grid
//! then costs O(N^2) as before (correct, not fast). Series with gaps keep the direct,
//! gap-tolerant path ([`super::oavar_gaps`]).
//!
//! The modified Allan variance sums at many factors ([`RnSums`], for the R(n) noise
//! identification on dense grids) use the same machinery.
//!
//! Every value depends on the series and the factor only (not on which other factors
//! are asked for, in which order, or on the number of threads): the results of a grid
//! taken in pieces are those of the grid taken at once.

pub(crate) use super::bands::BandSums;
use super::bands::Engine;
use super::hadamard::ohvar;
use super::modified::mvar;
use super::seq::{Detrended, Prefix, RunningSumPoly};
use rayon::prelude::*;

/// An expanded sum is used only when its rounding bound is at most this fraction of
/// the result; otherwise the point is summed directly.
pub const MANY_MAX_REL: f64 = 1e-10;

/// `v` less its least-squares polynomial of degree `deg` (0, 1 or 2), fitted on the
/// orthogonal basis `1, t, t^2 - mean(t^2)` with `t = k - (n - 1)/2` (the three are
/// mutually orthogonal on the symmetric grid), one coefficient after the other: the
/// array [`Detrended`] generates piece by piece (the tests' reference).
#[cfg(test)]
pub(crate) fn remove_poly(v: &[f64], deg: usize) -> Vec<f64> {
    let fit = super::seq::PolyFit::fit(v.len(), deg, || v.iter().copied());
    v.iter()
        .enumerate()
        .map(|(k, &a)| fit.apply(k, a))
        .collect()
}

/// Cost of `oavar_many` in units of one direct term, per `N log2(N)^2`.
const MANY_COST_PER_N_LOG2SQ: f64 = 4.0;

/// The all-at-once form of one estimator on a record without gaps: the stencil sums of
/// its detrended sequence, band by band ([`Engine`]), each factor's value taken from
/// them where the rounding bound allows and from the direct sum elsewhere.
pub(crate) struct Dense<'a> {
    x: &'a [f64],
    tau0: f64,
    form: Form<'a>,
}

enum Form<'a> {
    /// OAVAR: `(1, -2, 1)` on the phase less a line.
    Oavar(Engine<Detrended<'a>>),
    /// MVAR: `(-1, 3, -3, 1)` on the running sum of the phase less a line, less a
    /// quadratic; the bounds widened for the running sum's rounding (`d_run`) and the
    /// line's (`16 m eps max|x|` per window).
    Mvar {
        eng: Engine<RunningSumPoly<Detrended<'a>>>,
        d_run: f64,
        x_max: f64,
    },
    /// OHVAR: `(-1, 3, -3, 1)` on the phase less a quadratic; the bounds widened for the
    /// quadratic's removal (`32 eps max|x|` per third difference).
    Ohvar { eng: Engine<Detrended<'a>>, d: f64 },
}

impl<'a> Dense<'a> {
    /// The overlapping Allan variance (SP 1065 eq. 11).
    pub(crate) fn oavar(x: &'a [f64], tau0_s: f64) -> Self {
        Dense {
            x,
            tau0: tau0_s,
            form: Form::Oavar(Engine::new(Detrended::new(x, 1), &[1.0, -2.0, 1.0])),
        }
    }

    /// The modified Allan variance (SP 1065 §5.2.5 eq. 14): the window sums of second
    /// differences are third differences of the running sum.
    pub(crate) fn mvar(x: &'a [f64], tau0_s: f64) -> Self {
        let run = RunningSumPoly::new(Detrended::new(x, 1));
        let d_run = 16.0 * f64::EPSILON * run.c_max();
        let x_max = Detrended::new(x, 0).x_max();
        Dense {
            x,
            tau0: tau0_s,
            form: Form::Mvar {
                eng: Engine::new(run, &[-1.0, 3.0, -3.0, 1.0]),
                d_run,
                x_max,
            },
        }
    }

    /// The overlapping Hadamard variance (SP 1065 §5.2.9 eq. 20).
    pub(crate) fn ohvar(x: &'a [f64], tau0_s: f64) -> Self {
        let w = Detrended::new(x, 2);
        let d = 32.0 * f64::EPSILON * w.x_max();
        Dense {
            x,
            tau0: tau0_s,
            form: Form::Ohvar {
                eng: Engine::new(w, &[-1.0, 3.0, -3.0, 1.0]),
                d,
            },
        }
    }

    /// The band of the engine that holds factor `m`, `None` for a factor the estimator
    /// cannot take.
    pub(crate) fn band_of(&self, m: usize) -> Option<usize> {
        let (m_max, g) = match &self.form {
            Form::Oavar(e) => (e.m_max(), e.band_of(m)),
            Form::Mvar { eng, .. } => (eng.m_max(), eng.band_of(m)),
            Form::Ohvar { eng, .. } => (eng.m_max(), eng.band_of(m)),
        };
        (m >= 1 && m <= m_max).then_some(g)
    }

    /// The stencil sums of band `g`, with the bounds widened as the form needs.
    pub(crate) fn band(&self, g: usize) -> BandSums {
        let len = self.x.len();
        match &self.form {
            Form::Oavar(e) => e.band(g),
            Form::Mvar { eng, d_run, x_max } => {
                let mut band = eng.band(g);
                // The running sum's rounding, then the line's (see `Form::Mvar`).
                widen_bounds(&mut band, |m| (len - 3 * m + 1) as f64, |_| *d_run);
                let d = |m: usize| 16.0 * m as f64 * f64::EPSILON * x_max;
                widen_bounds(&mut band, |m| (len - 3 * m + 1) as f64, d);
                band
            }
            Form::Ohvar { eng, d } => {
                let mut band = eng.band(g);
                widen_bounds(&mut band, |m| (len - 3 * m) as f64, |_| *d);
                band
            }
        }
    }

    /// The values at the factors `ms`, all of them in the band `band` (or refused,
    /// `None`).
    pub(crate) fn values(&self, band: &BandSums, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
        let (x, tau0) = (self.x, self.tau0);
        let mut out: Vec<Option<(f64, usize)>> = Vec::with_capacity(ms.len());
        let mut direct = Vec::new();
        for (k, &m) in ms.iter().enumerate() {
            if self.band_of(m).is_none() {
                out.push(None);
                continue;
            }
            let i = m - band.m0;
            let (sm, bm) = (band.s[i], band.b[i]);
            if sm > 0.0 && bm <= MANY_MAX_REL * sm {
                out.push(Some(self.value(m, sm)));
            } else {
                out.push(None);
                direct.push(k);
            }
        }
        // The factors the bound sends back to the direct sums. OAVAR's take one
        // cache-blocked pass over the array for all of them (the bits of `oavar` at each,
        // `oavar_fused`): a few thousand of them at N = 1e7, each pass otherwise reading
        // the whole array from memory.
        let dm: Vec<usize> = direct.iter().map(|&k| ms[k]).collect();
        let values: Vec<Option<(f64, usize)>> = match &self.form {
            Form::Oavar(_) => super::allan::oavar_fused(x, tau0, &dm),
            Form::Mvar { .. } => dm.par_iter().map(|&m| mvar(x, tau0, m)).collect(),
            Form::Ohvar { .. } => dm.par_iter().map(|&m| ohvar(x, tau0, m)).collect(),
        };
        for (k, v) in direct.into_iter().zip(values) {
            out[k] = v;
        }
        out
    }

    /// The variance and number of terms from the stencil sum `sm` at factor `m`.
    fn value(&self, m: usize, sm: f64) -> (f64, usize) {
        let len = self.x.len();
        let tau = m as f64 * self.tau0;
        match &self.form {
            Form::Oavar(_) => {
                let terms = len - 1 - 2 * m + 1;
                (sm / (2.0 * tau * tau * terms as f64), terms)
            }
            Form::Mvar { .. } => {
                let terms = len - 3 * m + 1;
                let mf = m as f64;
                (sm / (2.0 * mf * mf * tau * tau * terms as f64), terms)
            }
            Form::Ohvar { .. } => {
                let terms = len - 3 * m;
                (sm / (6.0 * tau * tau * terms as f64), terms)
            }
        }
    }

    /// The values at `ms` (any order), band by band.
    #[cfg(test)]
    pub(crate) fn values_of(&self, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
        let mut order: Vec<usize> = (0..ms.len()).collect();
        order.sort_by_key(|&i| ms[i]);
        let mut out = vec![None; ms.len()];
        let mut k = 0;
        while k < order.len() {
            let Some(g) = self.band_of(ms[order[k]]) else {
                k += 1;
                continue;
            };
            let mut e = k;
            while e < order.len() && self.band_of(ms[order[e]]) == Some(g) {
                e += 1;
            }
            let group: Vec<usize> = order[k..e].iter().map(|&i| ms[i]).collect();
            let band = self.band(g);
            for (&i, v) in order[k..e].iter().zip(self.values(&band, &group)) {
                out[i] = v;
            }
            k = e;
        }
        out
    }
}

/// Overlapping Allan variance (SP 1065 eq. 11) at every factor of `ms` (sorted or not),
/// as [`oavar`] gives it but O(N log^2 N) for all of them (see the module
/// documentation): `S(m)` from the expanded lag sums where their rounding bound is
/// within `MANY_MAX_REL` of the result, else the direct sum. The results agree with
/// [`oavar`] to about 1e-10 relative; `None` where [`oavar`] gives `None`.
#[cfg(test)]
pub(crate) fn oavar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    Dense::oavar(x, tau0_s).values_of(ms)
}

/// Modified Allan variance (SP 1065 §5.2.5 eq. 14) at every factor of `ms`, as [`mvar`]
/// gives it but O(N log^2 N) for all of them ([`Dense::mvar`]), each factor checked
/// against its rounding bound and computed directly where the bound exceeds
/// `MANY_MAX_REL`. Agrees with [`mvar`] to about 1e-10 relative.
#[cfg(test)]
pub(crate) fn mvar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    Dense::mvar(x, tau0_s).values_of(ms)
}

/// Overlapping Hadamard variance (SP 1065 §5.2.9 eq. 20) at every factor of `ms`, as
/// [`ohvar`] gives it but O(N log^2 N) for all of them ([`Dense::ohvar`]). Agrees with
/// [`ohvar`] to about 1e-10 relative.
#[cfg(test)]
pub(crate) fn ohvar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    Dense::ohvar(x, tau0_s).values_of(ms)
}

/// The sums behind the R(n) ratio of [`crate::confidence::noise_id::rn_alpha`] at many
/// factors (`3 m <= N`), each with its rounding bound:
/// `S2(m) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2` (the Allan sum) and
/// `S3(m) = sum_{j=0}^{N-3m} (sum_{i=j}^{j+m-1} x_{i+2m} - 2 x_{i+m} + x_i)^2` (the
/// modified Allan sum, SP 1065 eq. 14, over `N - 3m + 1` windows as `rn_alpha` takes
/// them). The window sum of second differences is the third difference
/// `C_{j+3m} - 3 C_{j+2m} + 3 C_{j+m} - C_j` of the running sum `C_k = sum_{i<k} x_i`
/// of `x_0 .. x_{N-1}`, so `S3` is the stencil `(-1, 3, -3, 1)` on `C`. A line is
/// removed from `x` (it leaves every window unchanged) before `C` is formed
/// (compensated), and a quadratic from `C` (the third difference annihilates
/// quadratics); the running sum's own rounding (about 2 eps |C_k| each) moves every
/// third difference by at most 16 eps max|C|, which widens the bound. The last band of
/// each sum is kept, as a dense curve asks for its factors in order.
pub(crate) struct RnSums<'a> {
    n: usize,
    s2: Engine<Detrended<'a>>,
    s3: Engine<RunningSumPoly<Prefix<Detrended<'a>>>>,
    d_run: f64,
    last2: Option<(usize, BandSums)>,
    last3: Option<(usize, BandSums)>,
}

impl<'a> RnSums<'a> {
    pub(crate) fn new(x: &'a [f64]) -> Self {
        let n = x.len().saturating_sub(1);
        let z = Detrended::new(x, 1);
        let run = RunningSumPoly::new(Prefix { inner: z, n });
        RnSums {
            n,
            d_run: 16.0 * f64::EPSILON * run.c_max(),
            s2: Engine::new(z, &[1.0, -2.0, 1.0]),
            s3: Engine::new(run, &[-1.0, 3.0, -3.0, 1.0]),
            last2: None,
            last3: None,
        }
    }

    /// Whether the band of `m` is at hand already.
    pub(crate) fn has(&self, m: usize) -> bool {
        let (g2, g3) = (self.s2.band_of(m), self.s3.band_of(m));
        self.last2.as_ref().is_some_and(|(g, _)| *g == g2)
            && self.last3.as_ref().is_some_and(|(g, _)| *g == g3)
    }

    /// `[S2, bound, S3, bound]` at `m` (`1 <= m`, `3 m <= N`).
    pub(crate) fn at(&mut self, m: usize) -> [f64; 4] {
        debug_assert!(m >= 1 && 3 * m <= self.n);
        let g2 = self.s2.band_of(m);
        if self.last2.as_ref().is_none_or(|(g, _)| *g != g2) {
            self.last2 = Some((g2, self.s2.band(g2)));
        }
        let g3 = self.s3.band_of(m);
        if self.last3.as_ref().is_none_or(|(g, _)| *g != g3) {
            let mut band = self.s3.band(g3);
            let len3 = self.n + 1;
            let d = self.d_run;
            widen_bounds(&mut band, |m| (len3 - 3 * m) as f64, |_| d);
            self.last3 = Some((g3, band));
        }
        let (b2, b3) = (
            &self.last2.as_ref().expect("just set").1,
            &self.last3.as_ref().expect("just set").1,
        );
        let (i2, i3) = (m - b2.m0, m - b3.m0);
        [b2.s[i2], b2.b[i2], b3.s[i3], b3.b[i3]]
    }
}

/// Bounds on sums of `terms(m)` squares, widened for an error of at most `d(m)` in each
/// squared value: `|(v + e)^2 - v^2| <= 2 |e| |v| + e^2`, and `sum |v| <=
/// sqrt(terms s)`.
fn widen_bounds(band: &mut BandSums, terms: impl Fn(usize) -> f64, d: impl Fn(usize) -> f64) {
    let m0 = band.m0;
    for (i, (b, &s)) in band.b.iter_mut().zip(&band.s).enumerate() {
        let (t, d) = (terms(m0 + i), d(m0 + i));
        *b += 2.0 * d * (t * s.abs()).sqrt() + t * d * d;
    }
}

/// Whether the all-at-once sums (`oavar_many`, `mvar_many`, `ohvar_many`) are expected
/// to beat the direct per-tau sums, given the direct sums' total number of terms on `n`
/// samples (the cost model of `oavar_many_is_faster`).
pub fn many_is_faster(n: usize, direct_terms: f64) -> bool {
    if n < 1024 {
        return false;
    }
    let nf = n as f64;
    let l2 = nf.log2();
    direct_terms > MANY_COST_PER_N_LOG2SQ * nf * l2 * l2 + 300.0 * nf
}

#[cfg(test)]
/// Direct sums of the stencil, each term in double-double (TwoSum and fused
/// multiply-add products), so the reference is accurate to a few ulps even where the
/// stencil cancels: for checking the expanded sums and their bounds (here and in
/// [`super::bands`]).
pub(super) fn direct_stencil(w: &[f64], c: &[f64], m: usize) -> f64 {
    let k = c.len() - 1;
    let (mut hi, mut lo) = (0.0f64, 0.0f64);
    for i in 0..w.len() - k * m {
        let (mut dh, mut dl) = (0.0f64, 0.0f64);
        for (j, &cj) in c.iter().enumerate() {
            let p = cj * w[i + j * m];
            let pe = cj.mul_add(w[i + j * m], -p);
            let (s, e) = super::kernels::fastsum::two_sum(dh, p);
            dh = s;
            dl += e + pe;
        }
        let (d, de) = super::kernels::fastsum::two_sum(dh, dl);
        let sq = d * d;
        let sqe = d.mul_add(d, -sq) + 2.0 * d * de;
        let (s, e) = super::kernels::fastsum::two_sum(hi, sq);
        hi = s;
        lo += e + sqe;
    }
    hi + lo
}

#[cfg(test)]
mod tests {
    use super::super::allan::oavar;
    use super::*;
    use crate::testutil::{cumsum, flicker, phase_from_rate, white};

    /// MVAR and OHVAR at every factor at once agree with the direct sums, on white,
    /// random-walk and drifting phase.
    #[test]
    fn mvar_and_ohvar_many_match_direct() {
        for (seed, n) in [(1u64, 1500usize), (2, 2501)] {
            let r = white(n, seed);
            let mut drift = phase_from_rate(&r, 1.0);
            for (i, v) in drift.iter_mut().enumerate() {
                *v += 1e3 + 0.3 * i as f64;
            }
            for x in [
                phase_from_rate(&r, 1.0),
                phase_from_rate(&cumsum(&r), 1.0),
                drift,
            ] {
                let ms: Vec<usize> = (1..=n / 2).collect();
                type Many = fn(&[f64], f64, &[usize]) -> Vec<Option<(f64, usize)>>;
                type One = fn(&[f64], f64, usize) -> Option<(f64, usize)>;
                let pairs: [(&str, Many, One); 2] =
                    [("mvar", mvar_many, mvar), ("ohvar", ohvar_many, ohvar)];
                for (name, many, one) in pairs {
                    for (m, got) in ms.iter().zip(many(&x, 0.5, &ms)) {
                        match (got, one(&x, 0.5, *m)) {
                            (Some((g, gt)), Some((w, wt))) => {
                                assert_eq!(gt, wt);
                                assert!(
                                    ((g - w) / w).abs() < crate::prec::FAST_VS_NAIVE_REL,
                                    "{name} m={m}: {g} vs {w}"
                                );
                            }
                            (g, w) => assert_eq!(g.is_none(), w.is_none(), "{name} m={m}"),
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn remove_poly_removes_polynomials() {
        let n = 101;
        let v: Vec<f64> = (0..n)
            .map(|k| 3.0 - 0.5 * k as f64 + 0.01 * (k * k) as f64)
            .collect();
        assert!(remove_poly(&v, 2).iter().all(|a| a.abs() < 1e-9));
        let l: Vec<f64> = (0..n).map(|k| 1e6 + 7.0 * k as f64).collect();
        assert!(remove_poly(&l, 1).iter().all(|a| a.abs() < 1e-6));
    }

    /// The series of the accuracy tests: white FM, white PM, random walk FM, flicker FM.
    fn kinds(n: usize, seed: u64) -> Vec<(&'static str, Vec<f64>)> {
        let w = white(n, seed);
        let mut wpm = vec![0.0];
        wpm.extend_from_slice(&w);
        vec![
            ("white FM", phase_from_rate(&w, 0.5)),
            ("white PM", wpm),
            ("random walk FM", phase_from_rate(&cumsum(&w), 0.5)),
            ("flicker FM", phase_from_rate(&flicker(n, seed + 50), 0.5)),
        ]
    }

    #[test]
    fn oavar_many_matches_direct() {
        for (seed, n) in [(11u64, 3000usize), (12, 4097), (13, 2501)] {
            for (name, x) in kinds(n, seed) {
                let ms: Vec<usize> = (1..=n / 2).collect();
                let many = oavar_many(&x, 0.5, &ms);
                for (&m, got) in ms.iter().zip(&many) {
                    let (v, t) = got.unwrap();
                    let (vd, td) = oavar(&x, 0.5, m).unwrap();
                    assert_eq!(t, td);
                    let rel = ((v - vd) / vd).abs();
                    assert!(
                        rel <= crate::prec::LONG_SUM_REL,
                        "{name} n={n} m={m}: {v} vs {vd} ({rel:e})"
                    );
                }
                assert!(oavar_many(&x, 0.5, &[0, n / 2 + 1])
                    .iter()
                    .all(Option::is_none));
            }
        }
    }

    /// The expanded Allan sums and their bounds at every factor, band by band.
    fn allan_sums(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let e = Engine::new(Detrended::new(x, 1), &[1.0, -2.0, 1.0]);
        let (mut s, mut b) = (Vec::new(), Vec::new());
        for g in 0..=e.band_of(e.m_max()) {
            let band = e.band(g);
            s.extend(band.s);
            b.extend(band.b);
        }
        assert_eq!(s.len(), e.m_max());
        (s, b)
    }

    /// How many factors of the full grid the expanded sums serve (the rest fall back).
    fn served(x: &[f64], n: usize) -> usize {
        let (s, b) = allan_sums(x);
        assert_eq!(s.len(), n / 2);
        s.iter()
            .zip(&b)
            .filter(|(s, b)| **s > 0.0 && **b <= MANY_MAX_REL * **s)
            .count()
    }

    #[test]
    fn guard_falls_back_for_random_walk_fm() {
        let n = 20_000;
        let k = kinds(n, 21);
        let fallbacks = |x: &[f64]| n / 2 - served(x, n);
        // White FM: only the smallest factors (61 here) are summed directly. Random walk
        // FM (phase dominated by low frequencies): the expansion cancels up to m ~ 340.
        let (wfm, rw) = (fallbacks(&k[0].1), fallbacks(&k[2].1));
        assert!(wfm < 200, "white FM falls back at {wfm} factors");
        assert!(rw > 3 * wfm, "random walk FM falls back at {rw} factors");
        let (s, b) = allan_sums(&k[2].1);
        assert!(
            (0..300).all(|i| b[i] > MANY_MAX_REL * s[i]),
            "m <= 300 must fall back"
        );
        // The results there are the direct sums.
        let x = &k[2].1;
        let ms = [1usize, 10, 100, 1000, 5000, 9999, 10_000];
        for (&m, got) in ms.iter().zip(oavar_many(x, 0.5, &ms)) {
            let (vd, _) = oavar(x, 0.5, m).unwrap();
            assert!(((got.unwrap().0 - vd) / vd).abs() <= crate::prec::LONG_SUM_REL);
            if m <= 100 {
                assert_eq!(got.unwrap().0.to_bits(), vd.to_bits());
            }
        }
    }

    /// The rounding bound is not only valid but not absurdly loose: the measured errors
    /// stay below 1/10 of it (about 1/40 on these series).
    #[test]
    fn bound_is_realistic() {
        for (seed, n) in [(1u64, 3000usize), (2, 8191)] {
            for (name, x) in kinds(n, seed) {
                let z = remove_poly(&x, 1);
                let (v, b) = allan_sums(&x);
                let mut worst = 0.0f64;
                for m in (1..=n / 2).step_by(7) {
                    let d = direct_stencil(&z, &[1.0, -2.0, 1.0], m);
                    worst = worst.max((v[m - 1] - d).abs() / b[m - 1]);
                }
                assert!(worst < 0.1, "{name} n={n}: max error/bound {worst:.3e}");
            }
        }
    }

    #[test]
    fn thread_count_does_not_change_results() {
        let x = phase_from_rate(&white(6000, 31), 1.0);
        let ms: Vec<usize> = (1..=3000).collect();
        let par = oavar_many(&x, 1.0, &ms);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| oavar_many(&x, 1.0, &ms));
        for (a, b) in par.iter().zip(&one) {
            assert_eq!(a.unwrap().0.to_bits(), b.unwrap().0.to_bits());
        }
    }

    #[test]
    fn mvar_sums_match_direct() {
        for (name, x) in kinds(3001, 41) {
            let n = x.len() - 1;
            let (lo, hi) = (n / 30, n / 3);
            let mut sums = RnSums::new(&x);
            for m in lo..=hi {
                let [s2, b2, s3, b3] = sums.at(m);
                let d2 = direct_stencil(&x, &[1.0, -2.0, 1.0], m);
                let second = |i: usize| x[i + 2 * m] - 2.0 * x[i + m] + x[i];
                let d3: f64 = (0..=n - 3 * m)
                    .map(|j| (j..j + m).map(second).sum::<f64>().powi(2))
                    .sum();
                assert!(
                    (s2 - d2).abs() <= b2 + 1e-12 * d2,
                    "{name} m={m} S2 {s2} vs {d2} (bound {b2})"
                );
                assert!(
                    (s3 - d3).abs() <= b3 + 1e-11 * d3,
                    "{name} m={m} S3 {s3} vs {d3} (bound {b3})"
                );
            }
        }
    }
}
