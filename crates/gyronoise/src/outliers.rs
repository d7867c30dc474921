//! Outliers: single samples (or short bursts) of the rate far off their neighbours, as a
//! corrupted transfer or a glitch makes them.
//!
//! ## Method
//!
//! The Allan variance of a record with outliers is not that of its noise: a spike of `S`
//! adds `S^2 tau0 / (N tau)`-like white noise to every point and makes the Allan points'
//! distribution heavy-tailed, so the fit's error model no longer holds. Detection follows
//! the median absolute deviation (MAD) outlier test of NIST SP 1065 (Riley 2008, the
//! data-preprocessing section on outliers: `MAD = median(|y - m|) / 0.6745`, outliers
//! beyond about 5 sigma, as Stable32's outlier check) and the modified z-scores of
//! Iglewicz & Hoaglin (1993, *How to Detect and Handle Outliers*, ch. 3.3), applied to the
//! **first differences** `d_k = y_k - y_(k-1)` of the rate rather than to the rate: the
//! differences remove the bias, drift, random walk and flicker that make a median of the
//! rate itself meaningless over a long record, and keep a spike's signature. A sample `k`
//! (or a run `k..j-1` of at most [`MAX_RUN`] samples) is an outlier when a difference
//! `d_k` is beyond the threshold and a difference `d_j` of the opposite sign, beyond it
//! too, follows within the run length: the rate leaves and comes back. A single large
//! difference with no return is a jump of the rate (a step), not an outlier, and is not
//! reported here; at the record's two ends, where the return cannot be seen, a large
//! first or last difference marks the end sample.
//!
//! The scale is `sigma_d = 1.4826 MAD(d)` (the normal-consistent MAD, of every
//! difference or, in a longer record, of a spread sample of [`SCALE_SAMPLE`] of them),
//! floored at the
//! smallest non-zero `|d_k|` so that a quantized record (counts, an LSB), whose MAD can be
//! zero, is judged against its own step. The threshold is `z sigma_d` with `z` the
//! larger of [`MIN_SIGMA`] and the two-sided normal quantile that gives a whole-record
//! false-alarm probability of [`FALSE_ALARM`] over the `N - 1` differences of Gaussian
//! noise (Bonferroni): about 5.7 sigma at 1e6 samples, 6.1 at 1e7. A clean record is
//! then flagged with probability at most 1 %, whatever its length.
//!
//! ## What the fit does with them
//!
//! [`OutlierPolicy`], applied by [`crate::fit::apply_outliers`]: `flag` (the default)
//! reports them and judges them by their effect: the record is fitted as recorded and
//! with them replaced (as `remove` does), and a term they move beyond its error
//! ([`crate::model::OutlierEffect`]) is not resolved, since its number then describes the
//! outliers as much as the sensor, while a term they do not move keeps its verdict;
//! `remove` replaces each outlier run by the straight line between its good neighbours
//! (Stable32's outlier removal leaves gaps; a line keeps the record gap-free for every
//! estimator, and with outliers a small share of the record it changes the white level
//! by that share at most) and fits the cleaned record; `keep` fits the record as it is
//! and resolves as usual (the user says the excursions are real motion). `keep` does
//! not screen at all ([`screen`] returns an empty report): a user who declared the
//! excursions real has no use for their list, and the analysis then runs at the bare
//! estimator's speed (the yardstick `bench/guard.sh` measures the default against).
//!
//! ## Cost
//!
//! The scale comes from a bounded sample of the differences ([`SCALE_SAMPLE`]; exact
//! medians up to that length), and one parallel pass over the angle array, without a
//! division or a branch per sample, finds the large differences: a screen costs about
//! one read of the record, a few percent of an octave Allan pass.

use crate::error::{Error, Param, Result};
use crate::series::Series;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};
use std::fmt;
use std::str::FromStr;

/// Whole-record false-alarm probability of the threshold on Gaussian noise.
pub const FALSE_ALARM: f64 = 0.01;

/// Smallest threshold, in robust standard deviations of the differences (NIST SP 1065's
/// 5 sigma).
pub const MIN_SIGMA: f64 = 5.0;

/// Longest run of consecutive samples taken as one outlier (a burst); a longer
/// excursion is a change of the rate, not an outlier.
pub const MAX_RUN: usize = 4;

/// Normal-consistency factor of the MAD, `1 / Phi^-1(3/4)`.
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// One outlier run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outlier {
    /// Its first sample (0-based, in the record's sample order).
    pub index: usize,
    /// Its samples (1 for a single spike, up to [`MAX_RUN`]).
    pub len: usize,
    /// The start of its first sample, `index * tau0`, s.
    pub time_s: f64,
    /// How far its first sample lies off the line between its good neighbours, in the
    /// rate unit.
    pub excursion: f64,
}

/// What [`detect`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutlierReport {
    /// The outlier runs, in time order.
    pub outliers: Vec<Outlier>,
    /// Outlier samples (the runs' lengths summed).
    pub n_samples_flagged: usize,
    /// Samples screened.
    pub n_samples: usize,
    /// The robust standard deviation of the first differences, rate unit.
    pub sigma_diff: f64,
    /// The threshold, in units of `sigma_diff`.
    pub threshold_sigma: f64,
}

impl OutlierReport {
    /// The report of a record of `n_samples` that was not screened
    /// ([`OutlierPolicy::Keep`]): no outliers, no scale.
    pub fn not_screened(n_samples: usize) -> Self {
        OutlierReport {
            outliers: Vec::new(),
            n_samples_flagged: 0,
            n_samples,
            sigma_diff: 0.0,
            threshold_sigma: threshold_sigma(n_samples.saturating_sub(1)),
        }
    }

    /// True when some outlier was found.
    pub fn any(&self) -> bool {
        !self.outliers.is_empty()
    }
}

/// What to do with outliers (`--outliers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum OutlierPolicy {
    /// Report them and judge them by their effect: a term they move beyond its error is
    /// not resolved, the others keep their verdict (the default; [`crate::fit::apply_outliers`]).
    #[default]
    Flag,
    /// Replace them by the line between their neighbours and analyse the cleaned record.
    Remove,
    /// Analyse the record as it is, without screening it: the user says the
    /// excursions are real motion, so none is looked for or reported, and the analysis
    /// costs what the bare estimator costs.
    Keep,
}

impl OutlierPolicy {
    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            OutlierPolicy::Flag => "flag",
            OutlierPolicy::Remove => "remove",
            OutlierPolicy::Keep => "keep",
        }
    }
}

impl FromStr for OutlierPolicy {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "flag" => Ok(OutlierPolicy::Flag),
            "remove" => Ok(OutlierPolicy::Remove),
            "keep" => Ok(OutlierPolicy::Keep),
            _ => Err(Error::invalid(
                Param::Outliers,
                s,
                "use flag (report them, resolve nothing), remove (replace them by the line between their neighbours) or keep (analyse the record as it is)",
            )),
        }
    }
}

/// The threshold in robust sigmas for `n` differences.
pub fn threshold_sigma(n: usize) -> f64 {
    let tail = FALSE_ALARM / (2.0 * n.max(1) as f64);
    let z = Normal::standard().inverse_cdf(1.0 - tail);
    if z.is_finite() {
        z.max(MIN_SIGMA)
    } else {
        // Beyond f64's resolution of 1 - tail: the normal tail's asymptote.
        (-2.0 * tail.ln()).sqrt().max(MIN_SIGMA)
    }
}

/// The rate samples of `series` as a function of the index, NaN where a sample is
/// missing: the values of [`Series::rates`] (computed from the angle array as it does),
/// so that the screen holds no copy of the record.
fn rates_with_gaps(series: &Series) -> impl Fn(usize) -> f64 + Sync + '_ {
    let (x, t, c) = (series.phase(), series.tau0_s(), series.rate_offset());
    let missing = series.missing_prefix();
    move |k| {
        if missing.is_some_and(|m| m[k + 1] > m[k]) {
            f64::NAN
        } else {
            (x[k + 1] - x[k]) / t + c
        }
    }
}

/// Differences the robust scale is computed from: every one up to this count; beyond
/// it, `SCALE_BLOCKS` blocks of consecutive differences spread evenly over the
/// record, this many in all.
///
/// Why a sample sets the threshold as well as the whole record does: the MAD of `M`
/// differences estimates the record's with a relative standard error of about
/// `1.166 / sqrt(M)` (the MAD's asymptotic efficiency for normal data is 36.8 %,
/// Hampel et al. 1986, *Robust Statistics*, §2.3), 0.46 % at `M = 65 536`; the
/// threshold is raised by [`SCALE_MARGIN_SE`] of these errors, so that a sampled
/// scale gives a lower limit than the whole record's medians in fewer than 1 record
/// in 100 (and then by a fraction of a percent): the 1 % false alarm of a clean record
/// stays, and a spike is missed only where it lies within 1.5 % of the threshold (6.1
/// against 6.2 sigma at 1e7 samples). The medians of 65 536 values cost two selections
/// of a 512 kB array, whatever the record's length, where exact medians of 1e7
/// differences took several passes over the record (70 % of an `allan` run).
pub const SCALE_SAMPLE: usize = 1 << 16;

/// Blocks of the scale's sample: many short blocks (32 differences each), so that the
/// sample covers the whole record, sees little of any one stretch's correlation, and
/// costs a few thousand cache misses.
const SCALE_BLOCKS: usize = 2048;

/// Standard errors of the sampled MAD by which the threshold is raised (one-sided
/// normal 0.6 %).
pub const SCALE_MARGIN_SE: f64 = 2.5;

/// `sqrt(M)` times the relative standard error of the MAD of `M` normal values as an
/// estimate of sigma (`1 / sqrt(2 x 0.3676)`).
const MAD_REL_SE_SQRT_M: f64 = 1.166;

/// Sampled differences below which the sample is taken as too thin (a record that is
/// mostly gaps) and every difference is used instead.
const SCALE_SAMPLE_MIN: usize = 1024;

/// Samples per task of the parallel scan.
const SCAN_CHUNK: usize = 1 << 16;

/// The rates a screen reads: `y(k)` for `k < n`, NaN where a sample is missing, and,
/// for a series without gaps, the angle array they come from (the fast scan's input).
struct Rates<'a, Y> {
    n: usize,
    y: Y,
    phase: Option<Phase<'a>>,
}

/// An angle array without gaps: `y(k) = (x[k + 1] - x[k]) / tau0 + offset`.
#[derive(Clone, Copy)]
struct Phase<'a> {
    x: &'a [f64],
    tau0: f64,
    offset: f64,
}

/// The robust scale of the differences ([`scale`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scale {
    /// The differences' median, rate unit.
    median: f64,
    /// `sigma_d`, rate unit.
    sigma: f64,
    /// The threshold, in units of `sigma`.
    threshold_sigma: f64,
}

/// Screens `series` for outliers (see the module docs). Missing samples are skipped: a
/// difference is used only between two present samples.
pub fn detect(series: &Series) -> OutlierReport {
    let n = series.n_samples();
    let (n_diff, phase) = match series.missing_prefix() {
        // A difference at k needs samples k - 1 and k.
        Some(m) => ((1..n).filter(|&k| m[k + 1] == m[k - 1]).count(), None),
        None => (
            n.saturating_sub(1),
            Some(Phase {
                x: series.phase(),
                tau0: series.tau0_s(),
                offset: series.rate_offset(),
            }),
        ),
    };
    let rates = Rates {
        n,
        y: rates_with_gaps(series),
        phase,
    };
    detect_with(&rates, n_diff, series.tau0_s())
}

/// [`detect`] on rate samples (NaN for a missing sample) at the interval `tau0_s`.
pub fn detect_rates(y: &[f64], tau0_s: f64) -> OutlierReport {
    let n = y.len();
    let n_diff = (1..n).filter(|&k| (y[k] - y[k - 1]).is_finite()).count();
    let rates = Rates {
        n,
        y: |k: usize| y[k],
        phase: None,
    };
    detect_with(&rates, n_diff, tau0_s)
}

/// [`detect`] on `r`, of which `n_diff` differences are finite: the scale from a
/// bounded sample ([`scale`]), then one parallel pass over the record for the large
/// differences ([`candidates`]), then the runs among them.
fn detect_with<Y>(r: &Rates<'_, Y>, n_diff: usize, tau0_s: f64) -> OutlierReport
where
    Y: Fn(usize) -> f64 + Sync,
{
    let report = OutlierReport {
        outliers: Vec::new(),
        n_samples_flagged: 0,
        n_samples: r.n,
        sigma_diff: 0.0,
        threshold_sigma: threshold_sigma(n_diff),
    };
    if n_diff < 3 {
        return report;
    }
    match scale(r, n_diff) {
        Some(s) => runs(r, s, tau0_s, report),
        // A constant record: no noise to judge against.
        None => report,
    }
}

/// The outlier runs of `r` under the scale `s`, into `report`.
fn runs<Y>(r: &Rates<'_, Y>, s: Scale, tau0_s: f64, mut report: OutlierReport) -> OutlierReport
where
    Y: Fn(usize) -> f64 + Sync,
{
    let n = r.n;
    report.sigma_diff = s.sigma;
    report.threshold_sigma = s.threshold_sigma;
    let limit = s.threshold_sigma * s.sigma;
    let y = &r.y;
    let diff = |k: usize| y(k) - y(k - 1);
    // +1 / -1 for a difference beyond the limit (about the differences' median), 0 else.
    let big = |k: usize| -> i8 {
        let v = diff(k) - s.median;
        if v > limit {
            1
        } else if v < -limit {
            -1
        } else {
            0
        }
    };
    // Every k with big(k) != 0, increasing; the walk below visits them as a scan of
    // every k would.
    let cands = candidates(r, s.median, limit, &big);
    let mut k = 1;
    for &c in &cands {
        if c < k {
            continue;
        }
        k = c;
        let s = big(k);
        // The return: the first large difference of the opposite sign within MAX_RUN.
        let back = (k + 1..(k + 1 + MAX_RUN).min(n)).find(|&j| big(j) == -s);
        let run = match back {
            Some(j) => Some((k, j - k)),
            // The record's first sample is off when the first difference leaves it.
            None if k == 1 => Some((0, 1)),
            // The last sample, when the last difference reaches it.
            None if k == n - 1 => Some((n - 1, 1)),
            None => None,
        };
        match run {
            Some((first, len)) => {
                report.outliers.push(Outlier {
                    index: first,
                    len,
                    time_s: first as f64 * tau0_s,
                    excursion: excursion(n, y, first, len),
                });
                report.n_samples_flagged += len;
                k = if first == 0 { 2 } else { first + len + 1 };
            }
            None => k += 1,
        }
    }
    report
}

/// The differences' indices the scale is computed from: every `k` in `1..n`, or
/// [`SCALE_BLOCKS`] evenly spread blocks of them ([`SCALE_SAMPLE`] in all) when there
/// are more. Blocks do not overlap: their starts are at least a block apart.
fn sample_positions(n: usize) -> Box<dyn Iterator<Item = usize>> {
    if n <= SCALE_SAMPLE + 1 {
        return Box::new(1..n);
    }
    let block = SCALE_SAMPLE / SCALE_BLOCKS;
    let span = (n - 1 - block) as u128;
    Box::new((0..SCALE_BLOCKS).flat_map(move |b| {
        let start = 1 + (b as u128 * span / (SCALE_BLOCKS as u128 - 1)) as usize;
        start..start + block
    }))
}

/// The median of `v` (its element at `len / 2` in order, as the screen has always
/// taken it), reordering `v`.
fn median(v: &mut [f64]) -> f64 {
    let k = v.len() / 2;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

/// The robust scale of the differences of `r` (`n_diff` of them finite): median and
/// MAD of [`sample_positions`]' differences, the MAD floored at the smallest step of
/// the whole record, the threshold raised by the sample's error when it is a sample
/// (see [`SCALE_SAMPLE`]). `None` for a constant record.
fn scale<Y>(r: &Rates<'_, Y>, n_diff: usize) -> Option<Scale>
where
    Y: Fn(usize) -> f64 + Sync,
{
    let (n, y) = (r.n, &r.y);
    let diff = |k: usize| y(k) - y(k - 1);
    let mut sampled = n > SCALE_SAMPLE + 1;
    let collect = |ks: Box<dyn Iterator<Item = usize>>| {
        let mut d = Vec::with_capacity(SCALE_SAMPLE.min(n));
        let mut a = Vec::with_capacity(SCALE_SAMPLE.min(n) + 1);
        for k in ks {
            let v = diff(k);
            if v.is_finite() {
                d.push(v);
            }
            let v = y(k);
            if v.is_finite() {
                a.push(v.abs());
            }
        }
        (d, a)
    };
    let (mut d, mut a) = collect(sample_positions(n));
    if sampled && d.len() < SCALE_SAMPLE_MIN {
        // The sampled blocks are nearly all gaps: every difference instead.
        (d, a) = collect(Box::new(1..n));
        sampled = false;
    }
    if !sampled && y(0).is_finite() {
        a.push(y(0).abs());
    }
    // Rates rebuilt from an integrated angle differ by rounding where the readout gave
    // equal values: such a difference is no step of the readout.
    let rounding = crate::prec::STEP_ROUNDING_REL * median(&mut a);
    let step = |v: f64| {
        if v.abs() > rounding {
            v.abs()
        } else {
            f64::INFINITY
        }
    };
    let mut smallest_step = d.iter().map(|&v| step(v)).fold(f64::INFINITY, f64::min);
    let med = median(&mut d);
    d.iter_mut().for_each(|v| *v = (*v - med).abs());
    let sigma_mad = MAD_TO_SIGMA * median(&mut d);
    if sampled && smallest_step >= sigma_mad {
        // The floor may bind (a quantized record, MAD zero): the whole record's
        // smallest step, as the unsampled screen takes it.
        use rayon::prelude::*;
        smallest_step = (1..n)
            .into_par_iter()
            .with_min_len(SCAN_CHUNK)
            .map(|k| {
                let v = diff(k);
                if v.is_finite() {
                    step(v)
                } else {
                    f64::INFINITY
                }
            })
            .reduce(|| f64::INFINITY, f64::min);
    }
    if !smallest_step.is_finite() {
        return None;
    }
    let margin = if sampled {
        1.0 + SCALE_MARGIN_SE * MAD_REL_SE_SQRT_M / (d.len() as f64).sqrt()
    } else {
        1.0
    };
    Some(Scale {
        median: med,
        sigma: sigma_mad.max(smallest_step),
        threshold_sigma: threshold_sigma(n_diff) * margin,
    })
}

/// Every `k` in `1..r.n` with `big(k) != 0` (`big` judges the difference `y(k) -
/// y(k - 1)` against `median +- limit`), increasing: the record in parallel chunks.
/// Without gaps the angle array is scanned in blocks without a division or a branch
/// per sample (a loose test on `x[k+1] - 2 x[k] + x[k-1]`), and `big` decides only in
/// the rare blocks where the loose test fires: about the cost of reading the array
/// once.
fn candidates<Y>(
    r: &Rates<'_, Y>,
    median: f64,
    limit: f64,
    big: &(impl Fn(usize) -> i8 + Sync),
) -> Vec<usize>
where
    Y: Fn(usize) -> f64 + Sync,
{
    use rayon::prelude::*;
    let n = r.n;
    let chunks: Vec<usize> = (1..n).step_by(SCAN_CHUNK).collect();
    let per: Vec<Vec<usize>> = chunks
        .par_iter()
        .map(|&lo| {
            let hi = (lo + SCAN_CHUNK).min(n);
            let mut out = Vec::new();
            match r.phase {
                Some(p) => scan_phase(p, lo, hi, median, limit, big, &mut out),
                None => out.extend((lo..hi).filter(|&k| big(k) != 0)),
            }
            out
        })
        .collect();
    per.concat()
}

/// Differences per block of [`scan_phase`]'s loose test.
const SCAN_BLOCK: usize = 256;

/// [`candidates`] on the angle points `p` for `k` in `lo..hi`. The loose test
/// `|(x[k+1] - x[k]) - (x[k] - x[k-1]) - median tau0| > limit tau0 - tol` holds
/// wherever `big(k) != 0`: `tol` (a thousandth of the limit and 16 ulp of the terms)
/// is above the rounding difference between it and `big`'s `(y(k) - y(k-1)) - median`.
/// It is applied per block of [`SCAN_BLOCK`] to the block's maxima ([`block_maxima`]),
/// with the block's largest `|d1| + |d0|` in `tol`: a looser test than per sample, so
/// it still fires wherever `big` would, and a vectorized max per sample is all it costs.
fn scan_phase(
    p: Phase<'_>,
    lo: usize,
    hi: usize,
    median: f64,
    limit: f64,
    big: &impl Fn(usize) -> i8,
    out: &mut Vec<usize>,
) {
    let (x, t) = (p.x, p.tau0);
    let mt = median * t;
    let loose = limit * t * (1.0 - 1e-3);
    let eps = 16.0 * f64::EPSILON;
    let fixed = eps * (p.offset.abs() * t + mt.abs());
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    let mut k = lo;
    while k < hi {
        let e = (k + SCAN_BLOCK).min(hi);
        let (a, b, c) = (&x[k + 1..e + 1], &x[k..e], &x[k - 1..e - 1]);
        #[cfg(target_arch = "x86_64")]
        let (dev, size) = if avx2 {
            // SAFETY: the CPU supports AVX2 (checked above).
            unsafe { block_maxima_avx2(a, b, c, mt) }
        } else {
            block_maxima(a, b, c, mt)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let (dev, size) = block_maxima(a, b, c, mt);
        if dev > loose - eps * size - fixed {
            out.extend((k..e).filter(|&j| big(j) != 0));
        }
        k = e;
    }
}

/// Independent lanes of [`block_maxima`], so that it vectorizes.
const SCAN_LANES: usize = 8;

/// With `d1 = a[i] - b[i]` and `d0 = b[i] - c[i]`: the largest `|d1 - d0 - mt|` and the
/// largest `|d1| + |d0|` over the block (0 for an empty one). A NaN term (an angle
/// array that overflowed) counts as no hit, as the per-sample test took it.
#[inline(always)]
fn block_maxima(a: &[f64], b: &[f64], c: &[f64], mt: f64) -> (f64, f64) {
    const L: usize = SCAN_LANES;
    let pick = |p: f64, q: f64| if p > q { p } else { q };
    let len = a.len().min(b.len()).min(c.len());
    let (a, b, c) = (&a[..len], &b[..len], &c[..len]);
    let (mut dev, mut size) = ([0.0f64; L], [0.0f64; L]);
    // Exact chunks of equal slices: no bounds check in the loop, which then vectorizes.
    let (ca, cb, cc) = (a.chunks_exact(L), b.chunks_exact(L), c.chunks_exact(L));
    let n = len / L * L;
    for ((qa, qb), qc) in ca.zip(cb).zip(cc) {
        for l in 0..L {
            let (d1, d0) = (qa[l] - qb[l], qb[l] - qc[l]);
            dev[l] = pick((d1 - d0 - mt).abs(), dev[l]);
            size[l] = pick(d1.abs() + d0.abs(), size[l]);
        }
    }
    let (mut dv, mut sz) = (
        dev.iter().copied().fold(0.0, pick),
        size.iter().copied().fold(0.0, pick),
    );
    for i in n..len {
        let (d1, d0) = (a[i] - b[i], b[i] - c[i]);
        dv = pick((d1 - d0 - mt).abs(), dv);
        sz = pick(d1.abs() + d0.abs(), sz);
    }
    (dv, sz)
}

/// [`block_maxima`] with AVX2 registers: the same operations (subtractions, absolute
/// values, maxima, all exact or rounded as the portable code rounds them), so the same
/// bits. `vmaxpd(v, acc)` returns `acc` when `v` is NaN, as `pick(v, acc)` does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn block_maxima_avx2(a: &[f64], b: &[f64], c: &[f64], mt: f64) -> (f64, f64) {
    use std::arch::x86_64::*;
    const L: usize = SCAN_LANES;
    let pick = |p: f64, q: f64| if p > q { p } else { q };
    let len = a.len().min(b.len()).min(c.len());
    let chunks = len / L;
    let (mut dev, mut size) = ([0.0f64; L], [0.0f64; L]);
    // SAFETY: every load reads 4 values at `k * L + 4 j + 3 < chunks * L <= len`, inside
    // the three slices; the stores write the two arrays of `L`; AVX2 is enabled here.
    unsafe {
        let sign = _mm256_set1_pd(-0.0);
        let vmt = _mm256_set1_pd(mt);
        let mut dv = [_mm256_setzero_pd(); L / 4];
        let mut sz = [_mm256_setzero_pd(); L / 4];
        for k in 0..chunks {
            for j in 0..L / 4 {
                let o = k * L + 4 * j;
                let va = _mm256_loadu_pd(a.as_ptr().add(o));
                let vb = _mm256_loadu_pd(b.as_ptr().add(o));
                let vc = _mm256_loadu_pd(c.as_ptr().add(o));
                let d1 = _mm256_sub_pd(va, vb);
                let d0 = _mm256_sub_pd(vb, vc);
                let v = _mm256_andnot_pd(sign, _mm256_sub_pd(_mm256_sub_pd(d1, d0), vmt));
                let w = _mm256_add_pd(_mm256_andnot_pd(sign, d1), _mm256_andnot_pd(sign, d0));
                dv[j] = _mm256_max_pd(v, dv[j]);
                sz[j] = _mm256_max_pd(w, sz[j]);
            }
        }
        for j in 0..L / 4 {
            _mm256_storeu_pd(dev.as_mut_ptr().add(4 * j), dv[j]);
            _mm256_storeu_pd(size.as_mut_ptr().add(4 * j), sz[j]);
        }
    }
    let (mut dv, mut sz) = (
        dev.iter().copied().fold(0.0, pick),
        size.iter().copied().fold(0.0, pick),
    );
    for i in chunks * L..len {
        let (d1, d0) = (a[i] - b[i], b[i] - c[i]);
        dv = pick((d1 - d0 - mt).abs(), dv);
        sz = pick(d1.abs() + d0.abs(), sz);
    }
    (dv, sz)
}

/// The good neighbours of the run `first..first + len` of the `n` samples `y`: the
/// samples before and after.
fn neighbours(
    n: usize,
    y: &impl Fn(usize) -> f64,
    first: usize,
    len: usize,
) -> (Option<f64>, Option<f64>) {
    let before = first.checked_sub(1).map(y).filter(|v| v.is_finite());
    let after = (first + len < n)
        .then(|| y(first + len))
        .filter(|v| v.is_finite());
    (before, after)
}

/// The line between the neighbours at offset `i` of the run (`len` samples).
fn line(before: Option<f64>, after: Option<f64>, i: usize, len: usize) -> f64 {
    match (before, after) {
        (Some(a), Some(b)) => a + (b - a) * (i + 1) as f64 / (len + 1) as f64,
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => f64::NAN,
    }
}

fn excursion(n: usize, y: &impl Fn(usize) -> f64, first: usize, len: usize) -> f64 {
    let (a, b) = neighbours(n, y, first, len);
    y(first) - line(a, b, 0, len)
}

/// Screens `series` for outliers under `policy`: the report of what was found and the
/// series the analysis goes on with (cleaned with [`OutlierPolicy::Remove`] when any
/// were found, else as recorded). Every front end screens through this one function.
///
/// # Errors
/// Those of [`remove`].
pub fn screen(series: Series, policy: OutlierPolicy) -> Result<(Series, OutlierReport)> {
    if policy == OutlierPolicy::Keep {
        // The user says the excursions are real: nothing to screen for, and the
        // analysis is the bare kernel's.
        let n = series.n_samples();
        return Ok((series, OutlierReport::not_screened(n)));
    }
    let report = detect(&series);
    if policy == OutlierPolicy::Remove && report.any() {
        let clean = remove(&series, &report)?;
        return Ok((clean, report));
    }
    Ok((series, report))
}

/// `series` with every outlier run of `report` replaced by the straight line between
/// its good neighbours ([`OutlierPolicy::Remove`]); gaps stay gaps. The cleaned rates
/// go straight into the new angle array (as [`Series::from_rate`] builds it): the
/// record is held twice, never three times.
///
/// # Errors
/// Those of [`Series::from_rate`] (none for a series [`detect`] screened).
pub fn remove(series: &Series, report: &OutlierReport) -> Result<Series> {
    let (n, tau0) = (series.n_samples(), series.tau0_s());
    let y = rates_with_gaps(series);
    crate::series::check_tau0(tau0)?;
    let mut b = crate::PhaseBuilder::new(tau0, n);
    let mut sorted: Vec<&Outlier> = report.outliers.iter().collect();
    sorted.sort_by_key(|o| o.index);
    let mut runs = sorted.into_iter().peekable();
    let mut k = 0;
    while k < n {
        match runs.peek() {
            Some(o) if o.index == k => {
                let (a, after) = neighbours(n, &y, o.index, o.len);
                for i in 0..o.len.min(n - k) {
                    push(&mut b, line(a, after, i, o.len));
                }
                k += o.len.min(n - k);
                runs.next();
            }
            // A run overlapping the one before is already replaced.
            Some(o) if o.index < k => {
                runs.next();
            }
            _ => {
                push(&mut b, y(k));
                k += 1;
            }
        }
    }
    b.finish(series.unit())
}

/// One rate sample into the builder, as [`Series::from_rate`] takes it: NaN is a gap.
fn push(b: &mut crate::PhaseBuilder, y: f64) {
    if y.is_nan() {
        b.push_missing();
    } else {
        b.push_rate(y);
    }
}

/// The runs of `report` listed in messages.
pub const LISTED: usize = 5;

impl fmt::Display for OutlierReport {
    /// `"3 outlier runs (3 samples) beyond 5.7 sigma of the rate's first differences
    /// (sigma 1.2): sample 100 (t = 1 s, +30), ..."`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} outlier run(s) ({} of {} samples) beyond {:.1} robust standard deviations ({:.4e}) of the rate's first differences, at ",
            self.outliers.len(),
            self.n_samples_flagged,
            self.n_samples,
            self.threshold_sigma,
            self.sigma_diff
        )?;
        for (i, o) in self.outliers.iter().take(LISTED).enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            // index x tau0 in binary is rarely the decimal time (2849 x 0.01 prints as
            // 28.490000000000002): 12 significant digits say it without the noise.
            let t: f64 = format!("{:.11e}", o.time_s).parse().unwrap_or(o.time_s);
            write!(f, "sample {} (t = {} s", o.index, t)?;
            if o.len > 1 {
                write!(f, ", {} samples", o.len)?;
            }
            write!(f, ", {:+.4e})", o.excursion)?;
        }
        if self.outliers.len() > LISTED {
            write!(f, " and {} more", self.outliers.len() - LISTED)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{GyroParams, OutputKind, SensorStages, Simulator, Spikes, WhiteRate};
    use crate::units::SeriesUnit;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| r.sample::<f64, _>(StandardNormal)).collect()
    }

    #[test]
    fn finds_spikes_and_bursts_where_they_are() {
        let mut y = white(10_000, 1);
        y[100] += 30.0;
        y[5000] -= 25.0;
        y[7000] += 20.0;
        y[7001] += 22.0;
        y[0] += 40.0;
        y[9999] -= 40.0;
        let r = detect_rates(&y, 0.5);
        let at: Vec<(usize, usize)> = r.outliers.iter().map(|o| (o.index, o.len)).collect();
        assert_eq!(at, [(0, 1), (100, 1), (5000, 1), (7000, 2), (9999, 1)]);
        assert_eq!(r.n_samples_flagged, 6);
        assert_eq!(r.outliers[1].time_s, 50.0);
        assert!((r.outliers[1].excursion - 30.0).abs() < 5.0);
        // The robust scale is the differences' sigma, sqrt(2), not the spikes'.
        assert!(
            (r.sigma_diff / 2f64.sqrt() - 1.0).abs() < 0.05,
            "{}",
            r.sigma_diff
        );
    }

    #[test]
    fn a_step_and_drift_are_not_outliers() {
        let mut y = white(20_000, 2);
        for (k, v) in y.iter_mut().enumerate() {
            *v += 1e-3 * k as f64 + if k >= 12_345 { 50.0 } else { 0.0 };
        }
        assert!(!detect_rates(&y, 1.0).any());
    }

    #[test]
    fn clean_gaussian_records_are_rarely_flagged() {
        // The threshold is set for a 1 % whole-record false alarm: of 200 records of
        // 20 000 samples at most a handful may be flagged (binomial 99.9 % point: 7).
        let flagged = (0..200)
            .filter(|&s| detect_rates(&white(20_000, 100 + s), 1.0).any())
            .count();
        assert!(flagged <= 7, "{flagged} of 200 clean records flagged");
    }

    #[test]
    fn quantized_records_are_judged_against_their_step() {
        // Counts alternating 6 and 7 (most differences zero, MAD zero): no outliers.
        let y: Vec<f64> = (0..10_000)
            .map(|k| if k % 7 == 0 { 6.0 } else { 7.0 })
            .collect();
        assert!(!detect_rates(&y, 1.0).any());
        let mut z = y.clone();
        z[500] = 40.0;
        let r = detect_rates(&z, 1.0);
        assert_eq!(r.outliers.len(), 1);
        assert_eq!(r.outliers[0].index, 500);
    }

    #[test]
    fn quantized_rates_rebuilt_from_an_angle_are_judged_against_their_step() {
        // Counts of 0 or 1 on an offset, integrated to an angle and differenced back (as
        // a Series holds them): equal counts give rates differing by rounding only, which
        // must not set the scale (it flagged about a fifth of such a record).
        let (q, offset) = (0.0467, 1234.5678);
        let mut angle = vec![0.0f64];
        for k in 0..20_000u64 {
            let n = ((k * 2_654_435_761) >> 7) % 5 == 0;
            let last = *angle.last().unwrap();
            angle.push(last + offset + if n { q } else { 0.0 });
        }
        let y: Vec<f64> = angle.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(y
            .windows(2)
            .any(|w| w[0] != w[1] && (w[0] - w[1]).abs() < 1e-6));
        let r = detect_rates(&y, 1.0);
        assert!(!r.any(), "{r}");
        assert!(r.sigma_diff > 0.5 * q, "{}", r.sigma_diff);
    }

    #[test]
    fn removal_draws_the_line_between_neighbours_and_keeps_the_rest() {
        let mut y = white(1000, 3);
        y[10] += 50.0;
        y[400] -= 60.0;
        y[401] -= 55.0;
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        let r = detect(&s);
        assert_eq!(r.outliers.len(), 2);
        let c = remove(&s, &r).unwrap();
        let cy: Vec<f64> = c.rates().collect();
        assert!((cy[10] - (y[9] + y[11]) / 2.0).abs() < crate::prec::RATE_FROM_ANGLE_ABS);
        let step = (y[402] - y[399]) / 3.0;
        assert!((cy[400] - (y[399] + step)).abs() < crate::prec::RATE_FROM_ANGLE_ABS);
        assert!((cy[401] - (y[399] + 2.0 * step)).abs() < crate::prec::RATE_FROM_ANGLE_ABS);
        for k in [0, 9, 11, 399, 402, 999] {
            assert!((cy[k] - y[k]).abs() < crate::prec::RATE_FROM_ANGLE_ABS);
        }
        assert!(!detect(&c).any());
    }

    /// The screen and the removal computed from the angle array on the fly give the
    /// report and the cleaned series that the rates' array gave (the array form is the
    /// reference, written out here): outliers at both ends, bursts, gaps, a rate offset.
    #[test]
    fn on_the_fly_rates_give_the_arrays_results() {
        let mut y: Vec<f64> = white(5000, 11).iter().map(|v| v + 1e4).collect();
        y[0] += 80.0;
        y[2500] -= 90.0;
        y[2501] -= 85.0;
        y[4999] += 70.0;
        y[1200] = f64::NAN;
        let mut b = crate::PhaseBuilder::new(0.5, y.len());
        b.set_reference(y[0], 1.0);
        for &v in &y {
            super::push(&mut b, v);
        }
        for s in [
            Series::from_rate(&y, 0.5, SeriesUnit::DegPerHour).unwrap(),
            b.finish(SeriesUnit::DegPerHour).unwrap(),
        ] {
            let mut rates: Vec<f64> = s.rates().collect();
            if let Some(m) = s.missing_prefix() {
                for (k, v) in rates.iter_mut().enumerate() {
                    if m[k + 1] > m[k] {
                        *v = f64::NAN;
                    }
                }
            }
            let r = detect(&s);
            assert_eq!(r, detect_rates(&rates, 0.5));
            assert_eq!(r.outliers.len(), 3, "{r:?}");
            for o in &r.outliers {
                let before = o
                    .index
                    .checked_sub(1)
                    .map(|k| rates[k])
                    .filter(|v| v.is_finite());
                let after = rates
                    .get(o.index + o.len)
                    .copied()
                    .filter(|v| v.is_finite());
                for i in 0..o.len {
                    rates[o.index + i] = line(before, after, i, o.len);
                }
            }
            let want = Series::from_rate(&rates, 0.5, SeriesUnit::DegPerHour).unwrap();
            let got = remove(&s, &r).unwrap();
            assert_eq!(got.n_missing(), want.n_missing());
            assert!(got
                .phase()
                .iter()
                .zip(want.phase())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    /// The scale from every difference, by sorting (the reference the sampled scale is
    /// checked against): median, MAD, smallest step, as the module docs define them.
    fn exact_scale(y: &[f64]) -> Scale {
        let mut d: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
        let mut a: Vec<f64> = y.iter().map(|v| v.abs()).collect();
        a.sort_by(f64::total_cmp);
        let rounding = crate::prec::STEP_ROUNDING_REL * a[a.len() / 2];
        let smallest = d
            .iter()
            .filter(|v| v.abs() > rounding)
            .fold(f64::INFINITY, |m, v| m.min(v.abs()));
        d.sort_by(f64::total_cmp);
        let med = d[d.len() / 2];
        let mut dev: Vec<f64> = d.iter().map(|v| (v - med).abs()).collect();
        dev.sort_by(f64::total_cmp);
        Scale {
            median: med,
            sigma: (MAD_TO_SIGMA * dev[dev.len() / 2]).max(smallest),
            threshold_sigma: threshold_sigma(d.len()),
        }
    }

    /// Seeded records longer than the sample, with isolated spikes and bursts of 12 to
    /// 60 sigma, on white noise, on a random walk with drift, on low-pass-filtered
    /// noise and on a quantized readout: the sampled scale finds the outliers that the
    /// exact medians find, and its sigma is within 2 % of theirs.
    #[test]
    fn the_sampled_scale_finds_what_the_exact_medians_find() {
        let n = 300_000;
        for seed in 0..8u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
            let mut y = white(n, seed + 50);
            match seed % 4 {
                1 => {
                    let mut w = 0.0;
                    for (k, v) in y.iter_mut().enumerate() {
                        w += 0.05 * rng.sample::<f64, _>(StandardNormal);
                        *v += w + 1e-5 * k as f64;
                    }
                }
                2 => {
                    let mut f = 0.0;
                    for v in y.iter_mut() {
                        f = 0.7 * f + 0.3 * *v;
                        *v = f;
                    }
                }
                3 => y.iter_mut().for_each(|v| *v = (*v * 3.0).round() + 500.0),
                _ => {}
            }
            let sd = exact_scale(&y).sigma;
            for _ in 0..40 {
                let k = rng.random_range(1..n - 6);
                let size =
                    rng.random_range(12.0..60.0) * sd * if rng.random() { 1.0 } else { -1.0 };
                for j in 0..rng.random_range(1..=3) {
                    y[k + j] += size;
                }
            }
            let got = detect_rates(&y, 1.0);
            let rates = Rates {
                n,
                y: |k: usize| y[k],
                phase: None,
            };
            let exact = exact_scale(&y);
            let want = runs(&rates, exact, 1.0, detect_rates(&y[..10], 1.0));
            assert_eq!(got.outliers, want.outliers, "seed {seed}");
            assert!(
                got.outliers.len() >= 30,
                "seed {seed}: {}",
                got.outliers.len()
            );
            assert!(
                (got.sigma_diff / exact.sigma - 1.0).abs() < 0.02,
                "seed {seed}: {} vs {}",
                got.sigma_diff,
                exact.sigma
            );
            let margin = got.threshold_sigma / exact.threshold_sigma - 1.0;
            assert!((0.0..0.02).contains(&margin), "{margin}");
        }
    }

    /// The limit a sampled scale sets (`threshold_sigma x sigma_diff`) on records of
    /// 2e6 samples (30 times the sample), white and low-pass filtered, against the
    /// exact medians' limit: the threshold is raised by the stated margin
    /// (`SCALE_MARGIN_SE x 1.166 / sqrt(M)` = 1.14 % at `M = 65 536`), and the limit lies
    /// within that margin plus or minus 4 standard errors of the sampled MAD
    /// (`1.166 / sqrt(M)` = 0.46 %) of the exact one; never more than one standard
    /// error below it (the module docs: below in fewer than 1 in 100, then by a fraction
    /// of a percent).
    #[test]
    fn the_sampled_threshold_is_within_its_margin_of_the_exact_medians() {
        let n = 2_000_000;
        let m = SCALE_SAMPLE as f64;
        let se = MAD_REL_SE_SQRT_M / m.sqrt();
        let margin = SCALE_MARGIN_SE * se;
        assert!((margin - 0.0114).abs() < 1e-4, "{margin}");
        for seed in 0..6u64 {
            let mut y = white(n, 7000 + seed);
            if seed % 2 == 1 {
                let mut f = 0.0;
                for v in y.iter_mut() {
                    f = 0.6 * f + 0.4 * *v;
                    *v = f;
                }
            }
            let got = detect_rates(&y, 1.0);
            let exact = exact_scale(&y);
            assert!(
                (got.threshold_sigma / exact.threshold_sigma - (1.0 + margin)).abs() < 1e-12,
                "seed {seed}: threshold {} vs {}",
                got.threshold_sigma,
                exact.threshold_sigma
            );
            let rel =
                got.threshold_sigma * got.sigma_diff / (exact.threshold_sigma * exact.sigma) - 1.0;
            assert!(
                rel > margin - 4.0 * se && rel < margin + 4.0 * se,
                "seed {seed}: limit off the exact one by {rel}"
            );
            assert!(rel > -se, "seed {seed}: limit {rel} below the exact one");
        }
    }

    #[test]
    fn clean_long_records_are_rarely_flagged_with_the_sampled_scale() {
        // 40 records longer than the sample: at a 1 % false alarm, 3 or more flagged
        // has probability 0.8 %.
        let flagged = (0..40)
            .filter(|&s| detect_rates(&white(100_000, 500 + s), 1.0).any())
            .count();
        assert!(flagged <= 2, "{flagged} of 40 clean records flagged");
    }

    /// The fast scan of the angle array finds what judging every difference finds, on
    /// a series longer than the sample with a large rate offset.
    #[test]
    fn the_angle_scan_finds_what_every_difference_finds() {
        let mut y: Vec<f64> = white(200_000, 12).iter().map(|v| v + 3e5).collect();
        for k in [1, 777, 65_535, 65_536, 65_537 + 3, 150_001, 199_999] {
            // 10 robust sigmas of the differences (1.41): well beyond the 5.5-sigma
            // threshold whatever the noise beside them, so that the count is the
            // scan's and not the seed's.
            y[k] += 14.0;
        }
        y[100_000] -= 12.0;
        y[100_001] -= 12.5;
        let s = Series::from_rate(&y, 0.01, SeriesUnit::DegPerHour).unwrap();
        let rates: Vec<f64> = s.rates().collect();
        let r = detect(&s);
        assert_eq!(r, detect_rates(&rates, 0.01));
        // 65 535 and 65 536 are adjacent: one run of two, as is the burst at 100 000.
        assert_eq!(r.outliers.len(), 7, "{r}");
        assert_eq!(r.n_samples_flagged, 9, "{r}");
    }

    #[test]
    fn keep_does_not_screen() {
        let mut y = white(1000, 3);
        y[10] += 50.0;
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        let (kept, r) = screen(s.clone(), OutlierPolicy::Keep).unwrap();
        assert!(!r.any());
        assert_eq!(kept.phase(), s.phase());
        assert!(screen(s, OutlierPolicy::Flag).unwrap().1.any());
    }

    #[test]
    fn gaps_are_skipped() {
        let mut y = white(2000, 4);
        y[700] = f64::NAN;
        y[701] = f64::NAN;
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        assert!(!detect(&s).any());
        y[1500] += 40.0;
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        let r = detect(&s);
        assert_eq!(
            r.outliers.iter().map(|o| o.index).collect::<Vec<_>>(),
            [1500]
        );
    }

    #[test]
    fn finds_the_simulators_spikes() {
        // A MEMS-like record with 1800 deg/h spikes at 1e-3 per sample: every spike is
        // found, at its sample, and nothing else.
        let p = GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 0.3,
            },
            bias_instability_deg_per_h: 5.0,
            rrw_deg_per_h_per_sqrt_h: 10.0,
            tau0_s: 0.01,
            n_samples: 50_000,
            seed: 9,
            ..GyroParams::default()
        };
        let clean = SensorStages {
            lowpass_bandwidth_hz: Some(25.0),
            decimation: 4,
            lsb_deg_per_h: Some(12.0),
            ..SensorStages::none()
        };
        let spiky = SensorStages {
            spikes: Some(Spikes {
                size_deg_per_h: 1800.0,
                probability: 1e-3,
            }),
            ..clean.clone()
        };
        let rates = |st: &SensorStages| -> Vec<f64> {
            Simulator::with_stages(&p, st)
                .unwrap()
                .into_series(OutputKind::IdealRate)
                .unwrap()
                .rates()
                .collect()
        };
        let (a, b) = (rates(&clean), rates(&spiky));
        let truth: Vec<usize> = (0..a.len())
            .filter(|&k| (a[k] - b[k]).abs() > 1.0)
            .collect();
        assert!(truth.len() > 20, "{} spikes drawn", truth.len());
        assert!(!detect_rates(&a, p.tau0_s).any());
        let r = detect_rates(&b, p.tau0_s);
        let found: Vec<usize> = r
            .outliers
            .iter()
            .flat_map(|o| o.index..o.index + o.len)
            .collect();
        assert_eq!(found, truth);
    }

    #[test]
    fn policy_names_round_trip_and_bad_ones_name_the_flag() {
        for p in [
            OutlierPolicy::Flag,
            OutlierPolicy::Remove,
            OutlierPolicy::Keep,
        ] {
            assert_eq!(p.name().parse::<OutlierPolicy>().unwrap(), p);
        }
        let e = "drop".parse::<OutlierPolicy>().unwrap_err().to_string();
        assert!(e.contains("invalid outliers"), "{e}");
    }

    #[test]
    fn threshold_grows_with_the_record() {
        assert_eq!(threshold_sigma(10), MIN_SIGMA);
        let (a, b) = (threshold_sigma(1_000_000), threshold_sigma(10_000_000));
        assert!(
            (5.6..5.9).contains(&a) && (6.0..6.3).contains(&b),
            "{a} {b}"
        );
    }
}
