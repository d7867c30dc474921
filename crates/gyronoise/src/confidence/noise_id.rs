//! Power-law noise identification at one averaging factor.
//!
//! - Lag-1 autocorrelation (W. J. Riley and C. A. Greenhall, "Power law noise
//!   identification using the lag 1 autocorrelation", Proc. 18th EFTF, 2004; NIST
//!   SP 1065, noise identification): the series at averaging factor m (phase decimated by m, or
//!   frequency averaged in blocks of m) is differenced until its lag-1
//!   autocorrelation `r1` gives `delta = r1 / (1 + r1) < 0.25` (or the maximum number
//!   of differences `d_max` is reached); then `p = −2 (delta + d)` estimates the
//!   spectral exponent of the input series and `alpha = round(p) + 2` for phase input,
//!   `round(p)` for frequency input.
//! - B1 bias ratio (J. A. Barnes, "Tables of bias functions B1 and B2 for variances
//!   based on finite samples of processes with power law spectral densities", NBS TN
//!   375, 1969; SP 1065, noise identification): the ratio of the standard variance to the Allan
//!   variance of the n block averages is compared with its expectation
//!   `B1(n, mu) = n (1 − n^mu) / (2 (n − 1)(1 − 2^mu))` (`mu = −alpha − 1`, flicker FM
//!   `n ln n / (2 (n − 1) ln 2)`), and the nearest (in log) noise type is taken.
//!   B1 cannot tell white from flicker PM (both `mu = −2`); then the ratio
//!   `R(n) = MVAR / AVAR` decides (SP 1065: `R(n) ≈ 1/n` for white PM,
//!   `3.37 / (1.038 + 3 ln(pi n))` for flicker PM, from SP 1065's AVAR and MVAR
//!   expressions for white and flicker PM with `f_h = 1/(2 tau0)`).
//!
//! The rule of Stable32 and SP 1065 is followed: the lag-1 ACF method is used when the
//! decimated/averaged series has at least [`MIN_ACF_POINTS`] points (SP 1065: "a
//! minimum of about 30 data points"); below that B1 (with R(n)) is used.
//!
//! Along a curve ([`identify_curve`]), a point with fewer than [`MIN_B1_AVERAGES`]
//! block averages takes the noise type of the previous point instead of its own B1
//! estimate: with so few averages the sampling spread of B1 covers the neighbouring
//! noise types, and this reproduces Stable32's Alpha column at the last points of the
//! reference tables (6 of 8 such points; the ocxo set's last two differ, see the tests).
//!
//! Cost along a dense curve. The ACF and B1 steps cost O(N/m) per point; R(n) costs
//! O(N) (it needs the Allan and modified Allan variances at m), and on the `all` grid
//! B1 says "PM" at thousands of points of the B1 range `N/30 < m <= N/10`. There the
//! R(n) step is batched: the two sums for a whole band of factors at once, with
//! rounding bounds, O(N log^2 N) over the range (the expanded lag sums of the
//! all-at-once Allan and modified Allan variances, `crate::variance::RnSums`); a
//! verdict is
//! taken from them only where it is certain (the ratio, widened by its bounds and
//! 1e-6, lies on one side of the boundary), else from the direct R(n). The verdicts,
//! and so the identified types, are the ones the point-by-point method gives (tested
//! on white, flicker and random-walk series over full grids).

/// Fewest points (after decimation/averaging) for the lag-1 ACF method (SP 1065
/// and Stable32's rule: "at least 30").
pub const MIN_ACF_POINTS: usize = 30;

/// Which series the noise identification differences: the phase (angle) itself, or
/// the frequency (rate). Stable32 works on the data type it was given; a gyro's native
/// output is rate, so [`NoiseInput::Frequency`] is the natural choice for gyro data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoiseInput {
    /// Decimate the phase by m and difference from there.
    #[default]
    Phase,
    /// Average the frequency in non-overlapping blocks of m and difference from there.
    Frequency,
}

/// Fewest block averages for a B1 estimate to stand on its own in [`identify_curve`];
/// below it the previous point's noise type is carried forward.
pub const MIN_B1_AVERAGES: usize = 10;

/// How the noise type was identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseMethod {
    /// Lag-1 autocorrelation.
    Acf,
    /// B1 ratio.
    B1,
    /// B1 ratio, then R(n) to split white and flicker PM.
    B1Rn,
    /// Too few averages for B1: the previous point's noise type, carried forward.
    Carried,
}

/// The identified noise type at one averaging factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseId {
    /// Integer frequency noise exponent alpha (`S_y ~ f^alpha`).
    pub alpha: i32,
    /// The unrounded estimate (`p + 2` for phase input), for the ACF method; for B1 the
    /// integer value as f64.
    pub alpha_est: f64,
    /// The method used.
    pub method: NoiseMethod,
}

/// Lag-1 autocorrelation of `z` (mean removed, as in Riley & Greenhall 2004).
pub fn lag1_acf(z: &[f64]) -> f64 {
    lag1_acf_diff(z.len(), 0, &|i| z[i])
}

/// Lag-1 autocorrelation of the `d`-th difference of the series `get(0..len)`,
/// computed in two passes without storing the series (so a 1e9-sample record needs
/// no copy at m = 1).
fn lag1_acf_diff<F: Fn(usize) -> f64>(len: usize, d: u32, get: &F) -> f64 {
    let d = d as usize;
    if len < d + 2 {
        return f64::NAN;
    }
    let n = len - d;
    // d-th difference coefficients (-1)^(d-k) C(d, k).
    let mut coef = [0.0f64; 8];
    let mut c = 1.0;
    for (k, slot) in coef.iter_mut().enumerate().take(d + 1) {
        *slot = if (d - k).is_multiple_of(2) { c } else { -c };
        c = c * (d - k) as f64 / (k + 1) as f64;
    }
    // The d-th difference at i (d <= 3 here; unrolled, the general sum otherwise).
    let w = |i: usize| -> f64 {
        match d {
            0 => get(i),
            1 => get(i + 1) - get(i),
            2 => get(i + 2) - 2.0 * get(i + 1) + get(i),
            3 => get(i + 3) - 3.0 * get(i + 2) + 3.0 * get(i + 1) - get(i),
            _ => (0..=d).map(|k| coef[k] * get(i + k)).sum(),
        }
    };
    // One pass over the series, on values shifted by the first one so that a large mean
    // (a drifting phase) does not cancel: with u = w - shift,
    //   sum (w_i - mean)^2             = S2 - n mu^2,
    //   sum (w_i - mean)(w_{i+1} - mean) = S11 - mu (S - u_last + S - u_first) + (n-1) mu^2,
    // where mu = S / n is the mean of u.
    let shift = w(0);
    let (mut s, mut s2, mut s11) = (0.0f64, 0.0f64, 0.0f64);
    let mut prev = 0.0;
    for i in 0..n {
        let u = w(i) - shift;
        s += u;
        s2 += u * u;
        if i > 0 {
            s11 += prev * u;
        }
        prev = u;
    }
    let (u_first, u_last) = (0.0, prev);
    let nf = n as f64;
    let mu = s / nf;
    let den = s2 - nf * mu * mu;
    let num = s11 - mu * ((s - u_last) + (s - u_first)) + (nf - 1.0) * mu * mu;
    num / den
}

/// The lag-1 ACF noise identification of Riley & Greenhall (2004) on a series `z` of
/// the given kind (already decimated/averaged), with at most `d_max` differences
/// (2 for the Allan family, 3 for the Hadamard family). Returns the unrounded alpha
/// estimate, or `None` when the series is too short (fewer than 3 points left after
/// differencing) or constant.
pub fn acf_alpha(z: &[f64], input: NoiseInput, d_max: u32) -> Option<f64> {
    acf_alpha_with(z.len(), &|i| z[i], input, d_max)
}

/// [`acf_alpha`] on the series `get(0..len)`.
fn acf_alpha_with<F: Fn(usize) -> f64>(
    len: usize,
    get: &F,
    input: NoiseInput,
    d_max: u32,
) -> Option<f64> {
    let mut d = 0u32;
    loop {
        if len < d as usize + 3 {
            return None;
        }
        let r1 = lag1_acf_diff(len, d, get);
        if !r1.is_finite() {
            return None;
        }
        let delta = r1 / (1.0 + r1);
        if delta < 0.25 || d >= d_max {
            let p = -2.0 * (delta + f64::from(d));
            let theta = if input == NoiseInput::Phase { 2.0 } else { 0.0 };
            return Some(p + theta);
        }
        d += 1;
    }
}

/// Expected B1 ratio for `n` averages and Allan slope `mu` (Barnes 1969).
pub fn b1_expected(n: f64, mu: i32) -> f64 {
    if mu == 0 {
        n * n.ln() / (2.0 * (n - 1.0) * std::f64::consts::LN_2)
    } else {
        let mu = f64::from(mu);
        n * (1.0 - n.powf(mu)) / (2.0 * (n - 1.0) * (1.0 - 2f64.powf(mu)))
    }
}

/// Noise exponent from the B1 ratio of block averages `ybar` (n >= 2), among
/// alpha = 1 (standing for PM) … −2, or `None` for too few averages.
pub fn b1_alpha(ybar: &[f64]) -> Option<i32> {
    let n = ybar.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mean = ybar.iter().sum::<f64>() / nf;
    let var = ybar.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0);
    let avar = ybar.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (2.0 * (nf - 1.0));
    if avar.is_nan() || avar <= 0.0 {
        return None;
    }
    let b1 = var / avar;
    // Candidates mu = 1 (RW FM, alpha -2), 0 (F FM), -1 (W FM), -2 (PM).
    let mut best = (f64::INFINITY, 0);
    for mu in [1, 0, -1, -2] {
        let e = b1_expected(nf, mu);
        let dist = if b1 > 0.0 && e > 0.0 {
            (b1.ln() - e.ln()).abs()
        } else {
            (b1 - e).abs()
        };
        if dist < best.0 {
            best = (dist, -mu - 1);
        }
    }
    Some(best.1)
}

/// White versus flicker PM by `R(n) = MVAR/AVAR` at averaging factor `m` on phase `x`
/// (SP 1065, noise identification). Returns 2 or 1.
pub fn rn_alpha(x: &[f64], m: usize) -> Option<i32> {
    let n = x.len().checked_sub(1)?;
    if m == 0 || n < 3 * m {
        // MVAR needs 3m + 1 phase points.
        return None;
    }
    let avar = {
        let mut s = 0.0;
        let terms = n - 2 * m + 1;
        for i in 0..terms {
            let d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
            s += d * d;
        }
        s / terms as f64
    };
    let mvar = {
        // Sum over j of (sum_{i=j}^{j+m-1} x_{i+2m} - 2x_{i+m} + x_i)^2, scaled like
        // `avar` times m^2 (the common 1/(2 tau^2) cancels in the ratio).
        let terms = n - 3 * m + 1;
        let second = |i: usize| x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        let mut window: f64 = (0..m).map(second).sum();
        let mut s = window * window;
        for j in 1..terms {
            window += second(j + m - 1) - second(j - 1);
            s += window * window;
        }
        s / (terms as f64 * (m * m) as f64)
    };
    if avar.is_nan() || avar <= 0.0 {
        return None;
    }
    let r = mvar / avar;
    Some(if r < rn_boundary(m) { 2 } else { 1 })
}

/// The R(n) boundary between white PM (`R ~ 1/n`) and flicker PM
/// (`3.37 / (1.038 + 3 ln(pi n))`): their geometric mean.
fn rn_boundary(m: usize) -> f64 {
    let nf = m as f64;
    let white = 1.0 / nf;
    let flicker = 3.37 / (1.038 + 3.0 * (std::f64::consts::PI * nf).ln());
    (white * flicker).sqrt()
}

/// The lag-1 autocorrelation is computed on at most this many (decimated) points: the
/// first 2^16 of a longer record. With that many points its standard error is about
/// 1/sqrt(2^16) = 0.004; the estimated alpha, `-2 r / (1 + r)` per difference, then moves
/// by at most about 0.03 (at `r` near -1/2, where the map is steepest) — far inside the
/// ±0.5 that rounding to an integer noise type needs — while the cost of noise
/// identification stops growing with the record: a few passes over 2^16 points per tau
/// instead of over the whole record at small m (no Stable32 reference series is that
/// long, so the reference matches are unaffected).
pub const NOISE_ID_MAX_POINTS: usize = 1 << 16;

/// Identifies the dominant power-law noise at averaging factor `m` from the phase
/// points `x` (N + 1 of them) at interval `tau0_s`, for a statistic whose differences
/// are at most `d_max` (2 for Allan / modified / time / total family, 3 for Hadamard).
/// Uses the lag-1 ACF when the decimated series has at least [`MIN_ACF_POINTS`]
/// points, else B1 and R(n) (see the module documentation).
///
/// Returns `None` when there are too few data for any method (fewer than two block
/// averages).
///
/// # Examples
/// ```
/// use gyronoise::confidence::{identify, NoiseInput};
/// // White phase noise (alpha = 2): the NBS14 Lehmer generator's uniform values as phase.
/// let mut s: u64 = 1_234_567_890;
/// let x: Vec<f64> = (0..2001)
///     .map(|_| {
///         s = 16807 * s % 2_147_483_647;
///         s as f64 / 2_147_483_647.0
///     })
///     .collect();
/// let id = identify(&x, 1.0, 1, 2, NoiseInput::Phase).unwrap();
/// assert_eq!(id.alpha, 2);
/// ```
pub fn identify(
    x: &[f64],
    tau0_s: f64,
    m: usize,
    d_max: u32,
    input: NoiseInput,
) -> Option<NoiseId> {
    identify_stepped(x, 0.0, tau0_s, m, d_max, input)
}

/// [`identify`] on the phase `x_k + step * k`: a series whose rate offset was removed
/// before integrating ([`crate::Series::rate_offset`]) is identified as the phase it was
/// given. Only the ACF of the undifferenced phase depends on a linear term; every other
/// step differences it away or removes a mean.
fn identify_stepped(
    x: &[f64],
    step: f64,
    tau0_s: f64,
    m: usize,
    d_max: u32,
    input: NoiseInput,
) -> Option<NoiseId> {
    Some(match identify_partial(x, step, tau0_s, m, d_max, input)? {
        Partial::Done(id) => id,
        Partial::NeedsRn => finish_rn(rn_alpha(x, m)),
    })
}

/// [`identify`] without its R(n) step.
fn identify_partial(
    x: &[f64],
    step: f64,
    tau0_s: f64,
    m: usize,
    d_max: u32,
    input: NoiseInput,
) -> Option<Partial> {
    if m == 0 || x.len() < 2 {
        return None;
    }
    let n = x.len() - 1;
    let tau = m as f64 * tau0_s;
    // The decimated phase x[0], x[m], ... (n/m + 1 points) or the block-averaged
    // frequency (n/m points; the 1/tau scale does not change an autocorrelation), at
    // most NOISE_ID_MAX_POINTS of them (see there).
    let (len, phase_get, freq_get) = (
        (n / m + 1).min(NOISE_ID_MAX_POINTS),
        move |i: usize| x[i * m] + step * (i * m) as f64,
        move |i: usize| x[(i + 1) * m] - x[i * m],
    );
    let acf = match input {
        NoiseInput::Phase if len >= MIN_ACF_POINTS => acf_alpha_with(len, &phase_get, input, d_max),
        NoiseInput::Frequency if len > MIN_ACF_POINTS => {
            acf_alpha_with(len - 1, &freq_get, input, d_max)
        }
        _ => None,
    };
    if let Some(a) = acf {
        let lo = (2 - 2 * d_max as i32).max(-4);
        let alpha = (a.round() as i32).clamp(lo, 2);
        return Some(Partial::Done(NoiseId {
            alpha,
            alpha_est: a,
            method: NoiseMethod::Acf,
        }));
    }
    let nblocks = n / m;
    let ybar: Vec<f64> = (0..nblocks)
        .map(|k| (x[(k + 1) * m] - x[k * m]) / tau)
        .collect();
    let alpha = b1_alpha(&ybar)?;
    Some(if alpha == 1 {
        Partial::NeedsRn
    } else {
        Partial::Done(NoiseId {
            alpha,
            alpha_est: f64::from(alpha),
            method: NoiseMethod::B1,
        })
    })
}

/// [`identify`] up to the O(N) R(n) step: the identification, or the B1 verdict "PM",
/// which R(n) then splits into white and flicker PM ([`finish_rn`]).
enum Partial {
    Done(NoiseId),
    NeedsRn,
}

/// The identification after B1 said PM, given R(n)'s verdict (`None`: R(n) could not
/// run, and B1's alpha = 1 stands).
fn finish_rn(rn: Option<i32>) -> NoiseId {
    match rn {
        Some(a) => NoiseId {
            alpha: a,
            alpha_est: f64::from(a),
            method: NoiseMethod::B1Rn,
        },
        None => NoiseId {
            alpha: 1,
            alpha_est: 1.0,
            method: NoiseMethod::B1,
        },
    }
}

/// [`rn_alpha`] at every factor of `ms` (increasing), with the same verdicts. Few
/// factors: one O(N) [`rn_alpha`] each. Many (a dense grid has thousands in the B1 range
/// `N/30 < m <= N/10`), or factors whose band of sums is at hand already: the Allan and
/// modified Allan sums, O(N log^2 N) for a whole band of factors
/// ([`crate::variance::RnSums`]), each with a rounding bound; the verdict `r < boundary`
/// is taken from them when the whole interval that the bounds allow for `r`, widened by
/// [`RN_MANY_MARGIN`], lies on one side of the boundary, and from [`rn_alpha`] itself
/// otherwise. So the verdicts are those of [`rn_alpha`] except where its own sums would
/// be off by more than the margin, however the factors are batched.
fn rn_alpha_many<'a>(
    x: &'a [f64],
    ms: &[usize],
    sums: &mut Option<crate::variance::RnSums<'a>>,
) -> Vec<Option<i32>> {
    use rayon::prelude::*;
    let n = x.len().saturating_sub(1);
    let ok = |m: usize| m >= 1 && 3 * m <= n;
    let at_hand = sums
        .as_ref()
        .is_some_and(|s| ms.iter().all(|&m| !ok(m) || s.has(m)));
    // Direct: two O(N) passes per factor; batched: about that of RN_MANY_MIN factors.
    if ms.is_empty() || n < 1024 || (ms.len() < RN_MANY_MIN && !at_hand) {
        return ms.par_iter().map(|&m| rn_alpha(x, m)).collect();
    }
    let sums = sums.get_or_insert_with(|| crate::variance::RnSums::new(x));
    let at: Vec<Option<[f64; 4]>> = ms.iter().map(|&m| ok(m).then(|| sums.at(m))).collect();
    ms.par_iter()
        .zip(at)
        .map(|(&m, at)| {
            let [s2, b2, s3, b3] = at?;
            let (t2, t3) = ((n - 2 * m + 1) as f64, (n - 3 * m + 1) as f64);
            let mm = (m * m) as f64;
            if s2 - b2 > 0.0 {
                let r_lo = ((s3 - b3).max(0.0) / (t3 * mm)) / ((s2 + b2) / t2);
                let r_hi = ((s3 + b3) / (t3 * mm)) / ((s2 - b2) / t2);
                let boundary = rn_boundary(m);
                if r_hi * (1.0 + RN_MANY_MARGIN) < boundary {
                    return Some(2);
                }
                if r_lo * (1.0 - RN_MANY_MARGIN) > boundary {
                    return Some(1);
                }
            }
            rn_alpha(x, m)
        })
        .collect()
}

/// From this many factors on, [`rn_alpha_many`] batches (see there).
const RN_MANY_MIN: usize = 64;

use crate::prec::RN_MANY_MARGIN;

/// Identifies the noise at each averaging factor of a curve (`ms` increasing), as
/// [`identify`] but carrying the previous point's noise type forward where a point has
/// fewer than [`MIN_B1_AVERAGES`] block averages (see the module documentation).
pub fn identify_curve(
    x: &[f64],
    tau0_s: f64,
    ms: &[usize],
    d_max: u32,
    input: NoiseInput,
) -> Vec<Option<NoiseId>> {
    CurveIds::new(x, 0.0, tau0_s, d_max, input).next(ms)
}

/// [`identify_curve`] taken in consecutive runs of factors: what a point's type depends
/// on from the points before it (whether one of them had enough averages, the type
/// carried forward) is kept from one run to the next, so the runs give the types the
/// whole curve would, however it is cut.
pub(crate) struct CurveIds<'a> {
    x: &'a [f64],
    step: f64,
    tau0_s: f64,
    d_max: u32,
    input: NoiseInput,
    /// A point with at least [`MIN_B1_AVERAGES`] averages came before.
    seen_ok: bool,
    prev: Option<NoiseId>,
    sums: Option<crate::variance::RnSums<'a>>,
}

impl<'a> CurveIds<'a> {
    /// The identification on the phase `x_k + step * k` (see [`identify_stepped`]).
    pub(crate) fn new(x: &'a [f64], step: f64, tau0_s: f64, d_max: u32, input: NoiseInput) -> Self {
        CurveIds {
            x,
            step,
            tau0_s,
            d_max,
            input,
            seen_ok: false,
            prev: None,
            sums: None,
        }
    }

    /// The types at the next factors `ms` (increasing, above the previous run's).
    pub(crate) fn next(&mut self, ms: &[usize]) -> Vec<Option<NoiseId>> {
        use rayon::prelude::*;
        let (x, step, tau0_s, d_max, input) =
            (self.x, self.step, self.tau0_s, self.d_max, self.input);
        let n = x.len().saturating_sub(1);
        // Each point's own identification is independent: compute them in parallel,
        // then carry forward in order. A point with fewer than MIN_B1_AVERAGES averages
        // takes the previous point's type unless its own comes from the ACF, which needs
        // at least MIN_ACF_POINTS > MIN_B1_AVERAGES points, so its own is computed only
        // when there is no previous point to carry from (the B1/R(n) estimate there
        // costs O(N) per point).
        let few = |m: usize| m > 0 && n / m < MIN_B1_AVERAGES;
        let first_ok = ms.iter().position(|&m| !few(m));
        let seen_ok = self.seen_ok;
        // The R(n) step (O(N) each) is batched over the points that need it
        // ([`rn_alpha_many`]; a dense grid has thousands).
        let partials: Vec<Option<Partial>> = ms
            .par_iter()
            .enumerate()
            .map(|(k, &m)| {
                if few(m) && (seen_ok || first_ok.is_some_and(|f| f < k)) {
                    None
                } else {
                    identify_partial(x, step, tau0_s, m, d_max, input)
                }
            })
            .collect();
        let need: Vec<usize> = ms
            .iter()
            .zip(&partials)
            .filter(|(_, p)| matches!(p, Some(Partial::NeedsRn)))
            .map(|(&m, _)| m)
            .collect();
        let mut rn = rn_alpha_many(x, &need, &mut self.sums).into_iter();
        let owns: Vec<Option<NoiseId>> = partials
            .into_iter()
            .map(|p| match p? {
                Partial::Done(id) => Some(id),
                Partial::NeedsRn => Some(finish_rn(rn.next().expect("one verdict per point"))),
            })
            .collect();
        let mut out = Vec::with_capacity(ms.len());
        let mut prev = self.prev;
        for (&m, mut own) in ms.iter().zip(owns) {
            let few = few(m);
            if few && own.is_none() && prev.is_none() {
                own = identify_stepped(x, step, tau0_s, m, d_max, input);
            }
            let carry = |p: NoiseId| NoiseId {
                alpha: p.alpha,
                alpha_est: f64::from(p.alpha),
                method: NoiseMethod::Carried,
            };
            let id = match (own, prev) {
                (Some(o), Some(p)) if few && o.method != NoiseMethod::Acf => Some(carry(p)),
                // Too few averages for any estimate (fewer than two): carry as well.
                (None, Some(p)) if few => Some(carry(p)),
                (o, _) => o,
            };
            if id.is_some() {
                prev = id;
            }
            out.push(id);
        }
        self.prev = prev;
        self.seen_ok |= first_ok.is_some();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{flicker, phase_from_rate, white};

    /// Phase series of the four classic types, `n` rate samples each.
    fn series(n: usize, seed: u64) -> Vec<(&'static str, Vec<f64>)> {
        let w = white(n, seed);
        let mut rw = Vec::with_capacity(n);
        let mut s = 0.0;
        for v in &w {
            s += v;
            rw.push(s);
        }
        let mut wpm = vec![0.0];
        wpm.extend_from_slice(&w);
        let mut fpm = vec![0.0];
        fpm.extend_from_slice(&flicker(n, seed + 1));
        vec![
            ("white PM", wpm),
            ("flicker PM", fpm),
            ("white FM", phase_from_rate(&w, 1.0)),
            ("random walk FM", phase_from_rate(&rw, 1.0)),
        ]
    }

    #[test]
    fn batched_rn_gives_the_direct_verdicts() {
        for (name, x) in series(3000, 5) {
            let n = x.len() - 1;
            let ms: Vec<usize> = (1..=n / 3 + 2).collect();
            let many = rn_alpha_many(&x, &ms, &mut None);
            for (&m, got) in ms.iter().zip(&many) {
                assert_eq!(*got, rn_alpha(&x, m), "{name} m={m}");
            }
            // Both verdicts occur on these series (white PM: 2, the others: 1).
            let twos = many.iter().filter(|a| **a == Some(2)).count();
            assert_eq!(twos > ms.len() / 2, name == "white PM", "{name}: {twos}");
        }
    }

    /// The curve identification before the R(n) step was batched: every point by
    /// [`identify`], then the carry rule.
    fn identify_curve_reference(
        x: &[f64],
        ms: &[usize],
        input: NoiseInput,
    ) -> Vec<Option<NoiseId>> {
        let n = x.len() - 1;
        let few = |m: usize| n / m < MIN_B1_AVERAGES;
        let mut out = Vec::new();
        let mut prev: Option<NoiseId> = None;
        for &m in ms {
            let own = identify(x, 1.0, m, 2, input);
            let id = match (own, prev) {
                (Some(o), Some(p)) if few(m) && o.method != NoiseMethod::Acf => Some(NoiseId {
                    alpha: p.alpha,
                    alpha_est: f64::from(p.alpha),
                    method: NoiseMethod::Carried,
                }),
                (None, Some(p)) if few(m) => Some(NoiseId {
                    alpha: p.alpha,
                    alpha_est: f64::from(p.alpha),
                    method: NoiseMethod::Carried,
                }),
                (o, _) => o,
            };
            if id.is_some() {
                prev = id;
            }
            out.push(id);
        }
        out
    }

    #[test]
    fn dense_curve_identification_is_unchanged() {
        let mut with_rn = 0;
        for (name, x) in series(4000, 9) {
            let n = x.len() - 1;
            let ms: Vec<usize> = (1..=n / 2).collect();
            for input in [NoiseInput::Phase, NoiseInput::Frequency] {
                let got = identify_curve(&x, 1.0, &ms, 2, input);
                let want = identify_curve_reference(&x, &ms, input);
                assert_eq!(got, want, "{name} {input:?}");
                let k = got
                    .iter()
                    .filter(|id| id.is_some_and(|i| i.method == NoiseMethod::B1Rn))
                    .count();
                with_rn = with_rn.max(k);
            }
        }
        // The batched R(n) step was exercised (a curve with well over RN_MANY_MIN points).
        assert!(with_rn > 2 * RN_MANY_MIN, "{with_rn}");
    }

    /// A curve identified in runs of factors (a streamed curve) gets the types of the
    /// curve identified at once, whatever the runs: the carried type, the first point
    /// with enough averages and the batched R(n) sums cross the cuts.
    #[test]
    fn runs_give_the_whole_curves_types() {
        for (name, x) in series(4000, 9) {
            let n = x.len() - 1;
            let ms: Vec<usize> = (1..=n / 2).collect();
            let want = identify_curve(&x, 1.0, &ms, 2, NoiseInput::Phase);
            for run in [1usize, 7, 64, 150, 1000] {
                let mut ids = CurveIds::new(&x, 0.0, 1.0, 2, NoiseInput::Phase);
                let got: Vec<Option<NoiseId>> = ms.chunks(run).flat_map(|c| ids.next(c)).collect();
                assert_eq!(got, want, "{name} runs of {run}");
            }
        }
    }
}
