//! The hand-written numerics of the confidence intervals, each beside the reference its
//! tests check it against, so that [`super`] and [`super::greenhall`] read as SP 1065 and
//! the paper:
//!
//! - [`Chi2`]: the chi-squared distribution function (the regularized lower incomplete
//!   gamma function, Cephes `igam`/`igamc`) and density with `ln Gamma(a)` stored; the
//!   same bits as statrs' (tested);
//! - [`chi2_quantile`], [`chi2_quantile_log`]: its quantiles, against statrs'
//!   `inverse_cdf` and, where statrs stops early, against mpmath;
//! - [`binom`]: binomial coefficients from a table, against the product formula;
//! - [`basic_sum_flicker_pm`]: Greenhall & Riley's eq. 10 for unmodified flicker PM in a
//!   form with a seventh of the logarithms (and an AVX2 build with the portable build's
//!   bits), against the sum in 50-digit arithmetic, with [`ln_in_place`], a
//!   vectorizable logarithm, against `f64::ln`.
//!
//! Each exists because a measurement asked for it: a dense tau grid asks for 1e5
//! chi-squared quantiles and a few million flicker-PM logarithms.

/// Chi-squared with `edf` degrees of freedom as the gamma distribution of shape
/// `a = edf / 2` and rate 1/2, with `ln Gamma(a)` computed once: statrs' `ChiSquared`
/// recomputes it in every `cdf` and `pdf` call (its `pdf` below shape 160 also takes
/// `Gamma(a)` and two powers), and a quantile needs several of each.
pub(super) struct Chi2 {
    edf: f64,
    a: f64,
    ln_gamma_a: f64,
}

impl Chi2 {
    pub(super) fn new(edf: f64) -> Self {
        let a = edf / 2.0;
        Chi2 {
            edf,
            a,
            ln_gamma_a: statrs::function::gamma::ln_gamma(a),
        }
    }

    /// The distribution function, `P(a, x/2)`: the lower regularized incomplete gamma
    /// function of Cephes `igam`/`igamc` (S. L. Moshier) as statrs 0.19 evaluates it in
    /// `checked_gamma_lr` (power series for `x <= max(1, a)`, else the continued
    /// fraction), the same operations in the same order with the stored `ln Gamma(a)`,
    /// so the same bits (tested).
    fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        if x.is_infinite() {
            return 1.0;
        }
        let (a, x) = (self.a, x * 0.5);
        const EPS: f64 = 0.000000000000001;
        const BIG: f64 = 4503599627370496.0;
        const BIG_INV: f64 = f64::EPSILON; // 2^-52
        let ax = a * x.ln() - x - self.ln_gamma_a;
        if ax < -709.782_712_893_384 {
            return if a < x { 1.0 } else { 0.0 };
        }
        if x <= 1.0 || x <= a {
            let (mut r2, mut c2, mut ans2) = (a, 1.0, 1.0);
            loop {
                r2 += 1.0;
                c2 *= x / r2;
                ans2 += c2;
                if c2 / ans2 <= EPS {
                    break;
                }
            }
            return ax.exp() * ans2 / a;
        }
        let mut y = 1.0 - a;
        let mut z = x + y + 1.0;
        let mut c = 0u32;
        let (mut p3, mut q3, mut p2) = (1.0, x, x + 1.0);
        let mut q2 = z * x;
        let mut ans = p2 / q2;
        loop {
            y += 1.0;
            z += 2.0;
            c += 1;
            let yc = y * f64::from(c);
            let p = p2 * z - p3 * yc;
            let q = q2 * z - q3 * yc;
            p3 = p2;
            p2 = p;
            q3 = q2;
            q2 = q;
            if p.abs() > BIG {
                p3 *= BIG_INV;
                p2 *= BIG_INV;
                q3 *= BIG_INV;
                q2 *= BIG_INV;
            }
            if q != 0.0 {
                let next = p / q;
                let error = ((ans - next) / next).abs();
                ans = next;
                if error <= EPS {
                    break;
                }
            }
        }
        1.0 - ax.exp() * ans
    }

    /// The density, `exp(a ln(1/2) + (a − 1) ln x − x/2 − ln Gamma(a))`.
    fn pdf(&self, x: f64) -> f64 {
        if x < 0.0 || x.is_infinite() {
            return 0.0;
        }
        if self.a == 1.0 {
            return 0.5 * (-0.5 * x).exp();
        }
        (self.a * 0.5f64.ln() + (self.a - 1.0) * x.ln() - 0.5 * x - self.ln_gamma_a).exp()
    }
}

/// The `p` quantile of chi-squared with `chi.edf` degrees of freedom, `z` the standard
/// normal quantile of `p`: a safeguarded Halley iteration (statrs' `Gamma::inverse_cdf`
/// is the same with Newton steps), bracketed around and started from the
/// Wilson–Hilferty approximation `edf (1 - 2/(9 edf) + z sqrt(2/(9 edf)))^3` instead
/// of from the bracket `[1, 2]` doubled outwards, and stopped once the step is below 4
/// eps relative or the method's own error estimate for the next iterate is below eps/4
/// (statrs also stops on an absolute step of 1e-9, which can end a few steps early).
/// The results equal statrs' to 1e-12 relative (1e-11 at edf >= 1e6, where the
/// incomplete gamma function itself limits both to about 1e-12 from the exact
/// quantile; [`crate::prec::VS_STATRS_REL`]), or are closer to the root where statrs
/// stops early (the tests check both); where Wilson–Hilferty gives no positive start (edf well below 1 and small
/// `p`) the quantile is solved in logarithms ([`chi2_quantile_log`]). One to three evaluations of the incomplete gamma
/// function instead of about 25 at edf ~ 1e4 (a dense tau grid asks for 1e5
/// quantiles).
pub(super) fn chi2_quantile(chi: &Chi2, p: f64, z: f64) -> f64 {
    let edf = chi.edf;
    let h = 2.0 / (9.0 * edf);
    let g = edf * (1.0 - h + z * h.sqrt()).powi(3);
    if !(p > 0.0 && p < 1.0) {
        return if p >= 1.0 { f64::INFINITY } else { 0.0 };
    }
    if !(g.is_finite() && g > 0.0) {
        return chi2_quantile_log(chi, p);
    }
    // The bracket [low, high] (cdf(low) < p <= cdf(high)) is narrowed by every
    // evaluation; a step that would leave it bisects (or doubles while there is no
    // upper end yet).
    let (mut low, mut high) = (0.0f64, f64::INFINITY);
    // Halley's step for F(x) = p: with t = (F - p)/f and L = (log f)' = (a - 1)/x - 1/2,
    // x - t / (1 - t L / 2); Newton's x - t where Halley's denominator is not near 1.
    // Relative error after a step of relative size `rel`: Newton about `K rel^2`,
    // `K = |x L| / 2 = |a - 1 - x/2| / 2`; Halley about `C rel^3`,
    // `C = |x^2 (f''/(6 f) - (f'/(2 f))^2)| <= (x L)^2 / 12 + |a - 1| / 6`. Each is
    // doubled, plus one, for safety, and the iteration stops once the next iterate's
    // predicted error is below eps/4 (or the step below 4 eps).
    let a = chi.a;
    let mut x = g;
    for _ in 0..100 {
        let value = chi.cdf(x);
        if value >= p {
            high = x;
        } else {
            low = x;
        }
        let t = (value - p) / chi.pdf(x);
        let xl = (a - 1.0) - x / 2.0;
        let denom = 1.0 - t * xl / (2.0 * x);
        let halley = (0.5..=2.0).contains(&denom);
        let mut next = if halley { x - t / denom } else { x - t };
        let stepped = next.is_finite() && next > low && next < high;
        if !stepped {
            next = if high.is_finite() {
                (high + low) / 2.0
            } else {
                2.0 * x
            };
        }
        let rel = (x - next).abs() / x.abs().max(next.abs());
        let predicted = if halley {
            (2.0 * (xl * xl / 12.0 + (a - 1.0).abs() / 6.0) + 1.0) * rel * rel * rel
        } else {
            (xl.abs() + 1.0) * rel * rel
        };
        let done = rel <= 4.0 * f64::EPSILON || (stepped && predicted <= f64::EPSILON / 4.0);
        x = next;
        if done {
            break;
        }
    }
    x
}

/// [`chi2_quantile`] where Wilson–Hilferty gives no start (edf well below 1, small
/// `p`): the quantile is then tiny (1e-16 at edf = 0.1, p = 0.16; 1e-160 at edf = 0.01),
/// below where statrs' iteration stops (an absolute step of 1e-9), so it is solved in
/// `u = ln x`: safeguarded Newton steps on `ln F(e^u) = ln p` (`d ln F / du = x f / F`,
/// linear where `F ~ x^a`), bisection where a step leaves the bracket, to a step of
/// 1e-15 in `u` (relative in x). A quantile below the smallest normal double is returned
/// as 0, so the upper confidence bound it gives is infinite rather than a wrong finite
/// number. Tested against mpmath.
fn chi2_quantile_log(chi: &Chi2, p: f64) -> f64 {
    use crate::prec::QUANTILE_STEP_REL;
    // x f(x) = (x/2)^a exp(-x/2) / Gamma(a), in logarithms (finite at tiny x).
    let x_pdf = |x: f64| (chi.a * (0.5 * x).ln() - 0.5 * x - chi.ln_gamma_a).exp();
    let (mut lo, mut hi) = (f64::MIN_POSITIVE.ln(), chi.edf.max(1.0).ln() + 1.0);
    if chi.cdf(lo.exp()) >= p {
        return 0.0;
    }
    while chi.cdf(hi.exp()) < p {
        hi = 2.0 * hi.abs() + 1.0;
        if !hi.exp().is_finite() {
            return f64::INFINITY;
        }
    }
    let ln_p = p.ln();
    let mut u = 0.5 * (lo + hi);
    for _ in 0..400 {
        let x = u.exp();
        let f = chi.cdf(x);
        if f >= p {
            hi = u;
        } else {
            lo = u;
        }
        let mut next = if f > 0.0 {
            u - (f.ln() - ln_p) * f / x_pdf(x)
        } else {
            f64::NAN
        };
        if !(next.is_finite() && next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        let done = (next - u).abs() <= QUANTILE_STEP_REL * u.abs().max(1.0)
            || hi - lo <= QUANTILE_STEP_REL * u.abs().max(1.0);
        u = next;
        if done {
            break;
        }
    }
    u.exp()
}

/// Binomial coefficient as f64 (small arguments). From a table for `n <= 6` (every
/// `2d` here; the edf of a dense tau grid evaluates it millions of times), otherwise
/// the product formula; both are exact (small whole numbers).
pub(super) fn binom(n: u32, k: u32) -> f64 {
    const PASCAL: [[f64; 7]; 7] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0, 0.0],
        [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0],
    ];
    match PASCAL.get(n as usize).and_then(|row| row.get(k as usize)) {
        Some(&c) if k <= n => c,
        _ => (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1)),
    }
}

/// The largest `J` [`basic_sum_flicker_pm`] takes (its arrays are on the stack): the
/// paper's `J_max`, the only `J` [`super::greenhall`] calls it with (checked there at
/// compile time).
pub(super) const MAX_J: usize = 100;

/// `BasicSum(J, J, S, F = S, alpha = 1, d)` (eq. 10 with M = J and F = S, the form case 3
/// of [`edf_greenhall`](super::edf_greenhall) uses for r < d + 1), equal to `greenhall::basic_sum` in exact arithmetic
/// but with about a seventh of its logarithms, and less cancellation.
///
/// With `F = S`, `t = j/S + k` is `u/S` for `u = j + k S`, and eq. 8 with
/// `s_w(t) = t^2 ln|t|` gives `s_x(u/S) = g(u) + 2 ln S`, where
/// `g(u) = 2 u^2 ln|u| − (u−1)^2 ln|u−1| − (u+1)^2 ln|u+1|` (minus the second difference
/// of `u^2 ln|u|`); the `2 ln S` cancels in eq. 9 (the coefficients sum to zero). For
/// `|u| >= 16`, the Taylor series of the second difference gives
/// `g(u) = −2 ln|u| − 3 + sum_{n>=2} u^{2−2n} / (n (n−1)(2n−1))` (6 terms are exact to
/// rounding there), so the pair `k, −k` (equal coefficients) needs one logarithm,
/// `ln|(j + kS)(j − kS)|`.
pub(super) fn basic_sum_flicker_pm(j_max: f64, s: f64, d: u32) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { basic_sum_flicker_pm_avx2(j_max, s, d) };
        }
    }
    basic_sum_flicker_pm_body(j_max, s, d)
}

/// [`basic_sum_flicker_pm`] compiled for AVX2: its branch-free loops (and
/// [`ln_in_place`]) then run four values to a register. No fused multiply-adds (Rust
/// never contracts `a * b + c` on its own), so the same bits as the portable build.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn basic_sum_flicker_pm_avx2(j_max: f64, s: f64, d: u32) -> f64 {
    basic_sum_flicker_pm_body(j_max, s, d)
}

/// The body of [`basic_sum_flicker_pm`].
#[inline(always)]
fn basic_sum_flicker_pm_body(j_max: f64, s: f64, d: u32) -> f64 {
    /// `sum_{n>=2} w^(n-1) / (n (n-1) (2n-1))` for `w = 1/u^2 <= 1/256`, to rounding:
    /// the terms after n = 7 are below 1e-19. Branch-free (every term, at every w).
    fn series(w: f64) -> f64 {
        const A: [f64; 6] = [
            1.0 / 6.0,
            1.0 / 30.0,
            1.0 / 84.0,
            1.0 / 180.0,
            1.0 / 330.0,
            1.0 / 546.0,
        ];
        w * (A[0] + w * (A[1] + w * (A[2] + w * (A[3] + w * (A[4] + w * A[5])))))
    }
    const FAR: f64 = 16.0;
    // g(u) for |u| >= FAR from ln|u| (the series form), and for |u| < FAR from
    // [ln|u - 1|, ln|u|, ln|u + 1|] (the second difference itself; a zero argument's
    // logarithm is given as 0, its term being 0^2 ln 0 = 0).
    let far_g = |u: f64, ln_u: f64| -2.0 * ln_u - 3.0 + series(1.0 / (u * u));
    let near_g = |u: f64, l: [f64; 3]| {
        let (um1, up1) = (u - 1.0, u + 1.0);
        2.0 * (u * u * l[1]) - um1 * um1 * l[0] - up1 * up1 * l[2]
    };
    let g = |u: f64| {
        let ln = |v: f64| if v == 0.0 { 0.0 } else { v.abs().ln() };
        if u.abs() >= FAR {
            far_g(u, u.abs().ln())
        } else {
            near_g(u, [ln(u - 1.0), ln(u), ln(u + 1.0)])
        }
    };
    // g at the whole numbers j (k = 0), the same for every S: computed once.
    static G_INT: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let g_int = G_INT.get_or_init(|| (0..=MAX_J).map(|j| g(j as f64)).collect());
    // s_z(j/S) for j = 0 .. J - 1, one k at a time: the far form at every j in
    // branch-free loops (which vectorize; the logarithms in one batch, `ln_in_place`),
    // then the few near j (|j ± kS| < 16) replaced by the direct form.
    let di = d as i32;
    let jn = j_max as usize;
    debug_assert!(jn <= MAX_J);
    let mut z = [0.0f64; MAX_J];
    let c0 = binom(2 * d, d);
    for (ji, zj) in z.iter_mut().enumerate().take(jn) {
        *zj = c0 * g_int.get(ji).copied().unwrap_or_else(|| g(ji as f64));
    }
    let mut part = [0.0f64; MAX_J];
    let mut lnarg = [0.0f64; MAX_J];
    for k in 1..=di {
        let c = binom(2 * d, (di + k) as u32);
        let coef = if k % 2 == 0 { c } else { -c };
        let ks = f64::from(k) * s;
        for (ji, (pj, lj)) in part.iter_mut().zip(lnarg.iter_mut()).enumerate().take(jn) {
            let j = ji as f64;
            let (up, um) = (j + ks, j - ks);
            // One division for both 1/u^2.
            let (p2, q2) = (up * up, um * um);
            let inv = 1.0 / (p2 * q2);
            *pj = coef * (-6.0 + series(q2 * inv) + series(p2 * inv));
            *lj = (up * um).abs();
        }
        // The near j lie within FAR of kS (or below FAR - kS when kS < FAR).
        let lo = ((ks - FAR).floor().max(0.0) as usize).min(jn);
        let hi = ((ks + FAR).ceil() as usize + 1).min(jn);
        // g at both ends of each near pair, with the logarithms of |u - 1|, |u|, |u + 1|
        // for every such u taken in one batch (a zero argument stands as 1: its term is
        // 0^2 ln 1 = 0, as in `near_g`).
        let mut near = [0usize; 2 * FAR as usize + 2];
        let mut nn = 0;
        let mut logs = [0.0f64; 6 * (2 * FAR as usize + 2)];
        for ji in lo..hi {
            let j = ji as f64;
            let (up, um) = (j + ks, j - ks);
            if !(up.abs() >= FAR && um.abs() >= FAR) {
                near[nn] = ji;
                for (q, u) in [up, um].into_iter().enumerate() {
                    for (r, v) in [u - 1.0, u, u + 1.0].into_iter().enumerate() {
                        let a = v.abs();
                        logs[6 * nn + 3 * q + r] = if a == 0.0 { 1.0 } else { a };
                    }
                }
                nn += 1;
            }
        }
        ln_in_place(&mut logs[..6 * nn]);
        for (i, &ji) in near[..nn].iter().enumerate() {
            let j = ji as f64;
            let mut pair = 0.0;
            for (q, u) in [j + ks, j - ks].into_iter().enumerate() {
                let l = [0, 1, 2].map(|r| logs[6 * i + 3 * q + r]);
                pair += if u.abs() >= FAR {
                    far_g(u, l[1])
                } else {
                    near_g(u, l)
                };
            }
            part[ji] = coef * pair;
            lnarg[ji] = 1.0;
        }
        ln_in_place(&mut lnarg[..jn]);
        let w = -2.0 * coef;
        for (zj, (&pj, &lj)) in z.iter_mut().zip(part.iter().zip(&lnarg)).take(jn) {
            *zj += pj + w * lj;
        }
    }
    let z0 = z[0];
    let mut sum = z0 * z0;
    for (ji, &zj) in z.iter().enumerate().take(jn).skip(1) {
        sum += 2.0 * (1.0 - ji as f64 / j_max) * zj * zj;
    }
    sum
}

/// Natural logarithms of positive, finite, normal numbers, in place, to about one ulp:
/// `x = 2^e m` with `m` in `[sqrt(1/2), sqrt(2))`, `ln x = e ln 2 + 2 atanh(t)`,
/// `t = (m − 1)/(m + 1)`, `|t| <= 0.1716`, and the series of `2 atanh(t)` to `t^21`
/// (the next term is below 1e-18 relative); `ln 2` in two parts. Branch-free, so the
/// loop vectorizes, about four times the speed of `f64::ln` one by one; the flicker-PM
/// edf of a dense tau grid takes a few million logarithms. Tested against `f64::ln`.
#[inline(always)]
fn ln_in_place(xs: &mut [f64]) {
    // fdlibm's split of ln 2: the high part has 32 significant bits, so e * LN2_HI is
    // exact for |e| <= 1100.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const C: [f64; 10] = [
        1.0 / 3.0,
        1.0 / 5.0,
        1.0 / 7.0,
        1.0 / 9.0,
        1.0 / 11.0,
        1.0 / 13.0,
        1.0 / 15.0,
        1.0 / 17.0,
        1.0 / 19.0,
        1.0 / 21.0,
    ];
    const MANT: u64 = (1u64 << 52) - 1;
    const ONE: u64 = 1023u64 << 52;
    // 2^52 as f64: the biased exponent placed in its mantissa converts exactly.
    const TWO52: u64 = 0x4330_0000_0000_0000;
    for x in xs.iter_mut() {
        let b = x.to_bits();
        let m1 = f64::from_bits((b & MANT) | ONE); // in [1, 2)
        let big = m1 > std::f64::consts::SQRT_2;
        let m = if big { 0.5 * m1 } else { m1 };
        let e = f64::from_bits((b >> 52) | TWO52) - f64::from_bits(TWO52) - 1023.0
            + if big { 1.0 } else { 0.0 };
        let t = (m - 1.0) / (m + 1.0);
        let t2 = t * t;
        let mut p = C[9];
        for &c in C[..9].iter().rev() {
            p = p * t2 + c;
        }
        let ln_m = 2.0 * t + 2.0 * t * t2 * p;
        *x = e * LN2_HI + (ln_m + e * LN2_LO);
    }
}

/// `BasicSum(100, 100, S, S, 1, d)` (eq. 10 for unmodified flicker PM) in 50-digit
/// arithmetic (mpmath, from eqs. 7–10 as written), rounded to f64: `(d, S, sum)`.
#[cfg(test)]
pub(super) const FLICKER_PM_BASIC_SUM_MPMATH: [(u32, f64, f64); 15] = [
    (1, 33.4, 2299.497438003869),
    (1, 101.5, 5517.336592589961),
    (1, 1234.5, 27731.994941555196),
    (1, 1e5, 115072.079960535),
    (1, 2.5e6, 218253.20514367157),
    (2, 33.4, 21281.569588877464),
    (2, 101.5, 41174.98525486934),
    (2, 1234.5, 223644.00133976684),
    (2, 1e5, 980470.4467473987),
    (2, 2.5e6, 1887681.492043314),
    (3, 33.4, 253110.64371438403),
    (3, 101.5, 432140.3034472748),
    (3, 1234.5, 2395048.682323646),
    (3, 1e5, 10698832.0930279),
    (3, 2.5e6, 20701724.458510358),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prec::{MPMATH_QUOTED_REL, VS_STATRS_HUGE_EDF_REL, VS_STATRS_REL};
    use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

    #[test]
    fn chi2_quantile_matches_statrs() {
        let normal = Normal::standard();
        for edf in [
            0.3, 1.0, 1.5, 2.0, 3.7, 10.0, 57.3, 1e3, 4567.8, 78_260.0, 1e6, 1e7,
        ] {
            let chi = ChiSquared::new(edf).unwrap();
            let ours = Chi2::new(edf);
            for c in [0.5, 0.683, 0.9, 0.95, 0.99, 0.999] {
                let lo = (1.0 - c) / 2.0;
                for p in [lo, 1.0 - lo] {
                    let want = chi.inverse_cdf(p);
                    let got = chi2_quantile(&ours, p, normal.inverse_cdf(p));
                    // Equal to statrs' result ([`VS_STATRS_REL`], [`VS_STATRS_HUGE_EDF_REL`]
                    // at edf >= 1e6), or closer to the root where statrs stops early (its
                    // absolute step rule of 1e-9: edf = 0.3, p = 0.9995 misses cdf = p by
                    // 2e-13) ...
                    let rel = ((got - want) / want).abs();
                    let (miss, statrs_miss) = ((chi.cdf(got) - p).abs(), (chi.cdf(want) - p).abs());
                    let tol = if edf >= 1e6 {
                        VS_STATRS_HUGE_EDF_REL
                    } else {
                        VS_STATRS_REL
                    };
                    assert!(
                        rel < tol || (want > 1e-6 && miss < statrs_miss) || want < 1e-6,
                        "edf={edf} p={p}: {got} vs {want}"
                    );
                    // (Quantiles below about 1e-7, which statrs leaves inaccurate, are
                    // checked against mpmath in `tiny_chi2_quantiles_match_mpmath`.)
                }
            }
        }
    }

    /// Tiny quantiles (edf well below 1), where statrs stops early: mpmath (30 digits,
    /// bisection on the regularized lower incomplete gamma function).
    #[test]
    fn tiny_chi2_quantiles_match_mpmath() {
        for (edf, p, want) in [
            (0.5, 0.1585, 0.000_852_274_394_4),
            (0.5, 0.0005, 8.437_122_366e-14),
            (0.1, 0.1585, 1.170_502_923e-16),
            (0.1, 0.0005, 1.114_775_096e-66),
            (0.01, 0.8415, 1.155_990_084e-15),
            (0.01, 0.1585, 1.142_834_538e-160),
        ] {
            let got = chi2_quantile_log(&Chi2::new(edf), p);
            assert!(
                ((got - want) / want).abs() < MPMATH_QUOTED_REL,
                "edf={edf} p={p}: {got} vs {want}"
            );
        }
        // Below the smallest normal double (1.3e-1600): 0 (the interval's upper bound is
        // then infinite, `confidence::tests::tiny_edf_bounds`).
        assert_eq!(chi2_quantile_log(&Chi2::new(0.001), 0.1585), 0.0);
    }

    /// The stored-ln-Gamma distribution function gives statrs' bits; the density agrees
    /// with statrs' to rounding.
    #[test]
    fn chi2_cdf_is_statrs_bits() {
        use statrs::distribution::Continuous;
        for edf in [0.3, 1.0, 2.0, 2.5, 7.0, 57.3, 321.0, 4567.8, 78_260.0, 1e6] {
            let (chi, ours) = (ChiSquared::new(edf).unwrap(), Chi2::new(edf));
            for f in [1e-3, 0.1, 0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0, 5.0, 30.0] {
                let x = edf * f;
                assert_eq!(
                    ours.cdf(x).to_bits(),
                    chi.cdf(x).to_bits(),
                    "edf={edf} x={x}"
                );
                let (a, b) = (ours.pdf(x), chi.pdf(x));
                assert!(
                    (a - b).abs() <= VS_STATRS_REL * b.abs() + 1e-300,
                    "edf={edf} x={x}: {a} {b}"
                );
            }
            assert_eq!((ours.cdf(0.0), ours.cdf(f64::INFINITY)), (0.0, 1.0));
        }
    }

    #[test]
    fn flicker_pm_basic_sum_is_exact() {
        for (d, s, want) in FLICKER_PM_BASIC_SUM_MPMATH {
            let fast = basic_sum_flicker_pm(MAX_J as f64, s, d);
            assert!(
                ((fast - want) / want).abs() < crate::prec::MPMATH_FULL_REL,
                "d={d} S={s}: {fast} vs {want}"
            );
        }
    }

    /// The AVX2 build of the flicker-PM sum gives the portable build's bits.
    #[test]
    fn flicker_pm_avx2_is_the_portable_bits() {
        const J: f64 = MAX_J as f64;
        for d in 1..=3 {
            for s in [25.3, 33.4, 50.0, 101.5, 1234.5, 1e5, 2.5e6] {
                let portable = basic_sum_flicker_pm_body(J, s, d);
                assert_eq!(basic_sum_flicker_pm(J, s, d).to_bits(), portable.to_bits());
            }
        }
    }

    #[test]
    fn ln_in_place_is_f64_ln_to_an_ulp() {
        let mut xs: Vec<f64> = vec![
            1.0,
            2.0,
            0.5,
            std::f64::consts::SQRT_2,
            1.414_213_562_373_096,
            3.0,
        ];
        let mut v = 1e-300f64;
        while v < 1e300 {
            xs.push(v);
            xs.push(v * 1.000_000_1);
            v *= 1.37;
        }
        for k in 1..2000 {
            xs.push(1.0 + k as f64 * 1e-3);
            xs.push(1.0 - k as f64 * 4e-4);
        }
        let mut got = xs.clone();
        ln_in_place(&mut got);
        for (&x, &l) in xs.iter().zip(&got) {
            let want = x.ln();
            let ulp = f64::EPSILON * want.abs().max(f64::MIN_POSITIVE);
            assert!(
                (l - want).abs() <= 1.5 * ulp.max(f64::EPSILON * 0.35),
                "ln {x}: {l} vs {want}"
            );
        }
    }

    #[test]
    fn binomial_table_is_the_product_formula() {
        for n in 0..=8u32 {
            for k in 0..=n {
                let p = (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1));
                assert_eq!(binom(n, k).to_bits(), p.to_bits(), "C({n}, {k})");
            }
        }
    }
}
