//! Variance estimators of the rate (docs/conventions.md §3) and the curve type they produce.
//!
//! All estimators take the angle array `x` of a [`Series`] (`N + 1` points, see
//! [`crate::series`]) and an averaging factor `m`, tau = m * tau0. Variances are in the
//! series' rate unit squared ((deg/h)^2 for gyros).
//!
//! | estimator | NIST SP 1065 | terms (`n_terms`, N rate samples) | cost per tau | gaps |
//! |---|---|---|---|---|
//! | [`oavar`] | §5.2.4 eq. 11 | N - 2m + 1 (used terms with gaps) | O(N); dense grids: O(N log^2 N) for all m (`allm`) | skipped ([`oavar_gaps`]) |
//! | [`avar`] | §5.2.2 eq. 7 | floor(N/m) - 1 | O(N/m) | refused |
//! | [`classical`] | docs/conventions.md §3 | floor(N/m) means | O(N/m) | refused |
//! | [`mvar`], [`tvar`] | §5.2.5 eq. 14, §5.2.6 eq. 17 | N - 3m + 2 | O(N); dense grids: O(N log^2 N) for all m (`allm`) | refused |
//! | [`hvar`] | §5.2.8 eq. 18 | floor(N/m) - 2 | O(N/m) | refused |
//! | [`ohvar`] | §5.2.9 eq. 20 | N - 3m + 1 | O(N); dense grids: O(N log^2 N) for all m (`allm`) | refused |
//! | [`totvar`] | §5.2.11 eq. 25 | N - 1 | O(N) | refused |
//! | [`mtotvar`], [`ttotvar`] | §5.2.12 eq. 28, §5.2.13 | N - 3m + 2 | O(N log N) for m > 32, else O(N m) (see below) | refused |
//! | [`htotvar`] | §5.2.14 eq. 31 | N - 3m + 1 | O(N log N) for m > 32, else O(N m) (see below) | refused |
//! | [`theo1`] | §5.2.15 eq. 32 | (N + 1 - m) m / 2 | O(N log N) (see below) | refused |
//! | [`mtie`] | §5.2.16 | N - m + 1 windows | O(N) | refused |
//! | [`tierms`] | §5.2.17 | N - m + 1 | O(N) | refused |
//!
//! The term counts are Stable32's `#` column. MTOT and HTOT sum `O(N m)` distinct terms
//! per tau (every window is detrended and reflected on its own). For `m <= 32` (and where
//! the windows are few) they are summed term by term, each in O(1) from running (prefix)
//! sums, O(N m) per tau. For larger `m` each window's sum of squares is written as a
//! quadratic form (Toeplitz plus Hankel, plus a rank-two detrend term) whose sum over the
//! windows is a set of lag products of the whole series and of its first and last `3m`
//! points, evaluated by FFT with exact integer weights: O(N log N) per tau (not
//! amortised; every tau is independent). Thêo1's `(N - m) m / 2` terms are summed
//! directly for `m <= 64`; above that its squares are expanded into lag products of the
//! (detrended) phase, evaluated by FFT autocorrelations of the whole series and of its first and last `m`
//! points (plus an O(m log^2 m) divide-and-conquer correlation), O(N log N) per tau. Both
//! fast forms check a rounding bound on every call: where the expanded sums would cancel
//! below 1e-10 relative accuracy the direct O(N m) sums are used instead (Thêo1: phase
//! dominated by low frequencies, e.g. random walk FM at small m; MTOT and HTOT: a strong
//! drift at small m, or HTOT of PM noise at large m).
//!
//! The overlapping Allan variance on a dense grid (`all`: every m up to N/2, which
//! costs O(N^2) one tau at a time) is computed for all factors at once when the cost
//! model of `allm::many_is_faster` says so: eq. 11's squares expanded into prefix sums
//! of `x^2` and lag sums of the phase over ranges that depend on m, evaluated band of
//! factors by band of factors from FFTs of blocks of the series (`bands`), O(N log^2 N)
//! in all and in memory bounded by a fraction of the series, however many factors the
//! grid has (MDEV, TDEV and OHDEV the same way). Each factor's rounding bound is
//! checked as for Thêo1 and the factors where it exceeds `MANY_MAX_REL` = 1e-10 of the
//! result are summed directly: the smallest factors, about 60 of 10^4 for white FM and
//! 340 for random walk FM at N = 2 10^4. Series with gaps keep the direct
//! gap-tolerant sums. At N = 10^5 the whole `all` grid takes about 0.1 s of one core
//! instead of about 2 s. A factor's value does not depend on the other factors of the
//! grid, so a grid evaluated in pieces ([`crate::stream`]) gives the points of the
//! grid evaluated at once.

pub(crate) mod allan;
mod allm;
mod bands;
mod bias;
mod hadamard;
mod kernels;
mod modified;
mod seq;
mod theo;
mod tie;
mod total;

pub use allan::{avar, classical, oavar, oavar_gaps};
// Internal strategies of the dispatch below: not part of the API.
pub(crate) use allan::oavar_fused;
pub(crate) use allm::Dense;
pub(crate) use allm::RnSums;
pub(crate) use bias::correct_points;
pub use bias::{apply_bias_correction, bias_factor};
pub use hadamard::{hvar, ohvar};
pub use modified::{mvar, tvar};
pub use theo::{theo1, theo1_valid_m};
pub use tie::{mtie, tierms};
pub use total::{htotvar, mtotvar, totvar, ttotvar};

use crate::error::{Error, Param, Result};
use crate::series::Series;
use crate::tau::TauGrid;
use crate::units::SeriesUnit;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// A variance estimator (NIST SP 1065 definitions; see each function for the equation).
///
/// For every estimator the curve's `variance` is the variance-type quantity and
/// `deviation` its square root: TVAR/TDEV and TTOT in (rate unit · s), MTIE and TIE rms
/// store their value squared as `variance`. The total family and Thêo1 are uncorrected
/// for bias, as Stable32 prints them ([`bias_factor`] gives SP 1065's factors).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Estimator {
    /// Non-overlapping Allan variance ([`avar`]).
    Avar,
    /// Overlapping Allan variance, the default ([`oavar`]); the only gap-tolerant one
    /// ([`oavar_gaps`]).
    Oavar,
    /// Classical (sample) variance of non-overlapping m-sample means ([`classical`]).
    Classical,
    /// Modified Allan variance ([`mvar`]).
    Mdev,
    /// Time variance ([`tvar`]), in (rate unit · s)^2.
    Tdev,
    /// Non-overlapping Hadamard variance ([`hvar`]).
    Hdev,
    /// Overlapping Hadamard variance ([`ohvar`]).
    Ohdev,
    /// Total variance ([`totvar`]).
    Totdev,
    /// Modified total variance ([`mtotvar`]).
    Mtotdev,
    /// Time total variance ([`ttotvar`]), in (rate unit · s)^2.
    Ttotdev,
    /// Hadamard total variance ([`htotvar`]).
    Htotdev,
    /// Thêo1 ([`theo1`]); m is the averaging factor (even), tau = 0.75 m tau0.
    Theo1,
    /// Maximum time interval error ([`mtie`]); `variance` holds MTIE^2.
    Mtie,
    /// RMS time interval error ([`tierms`]); `variance` holds TIE rms^2.
    Tierms,
}

/// Every estimator, in the order of the CLI's list.
pub const ALL_ESTIMATORS: [Estimator; 14] = [
    Estimator::Oavar,
    Estimator::Avar,
    Estimator::Classical,
    Estimator::Mdev,
    Estimator::Tdev,
    Estimator::Hdev,
    Estimator::Ohdev,
    Estimator::Totdev,
    Estimator::Mtotdev,
    Estimator::Ttotdev,
    Estimator::Htotdev,
    Estimator::Theo1,
    Estimator::Mtie,
    Estimator::Tierms,
];

impl Estimator {
    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Avar => "avar",
            Estimator::Oavar => "oavar",
            Estimator::Classical => "classical",
            Estimator::Mdev => "mdev",
            Estimator::Tdev => "tdev",
            Estimator::Hdev => "hdev",
            Estimator::Ohdev => "ohdev",
            Estimator::Totdev => "totdev",
            Estimator::Mtotdev => "mtotdev",
            Estimator::Ttotdev => "ttotdev",
            Estimator::Htotdev => "htotdev",
            Estimator::Theo1 => "theo1",
            Estimator::Mtie => "mtie",
            Estimator::Tierms => "tierms",
        }
    }

    /// The largest averaging factor this estimator can evaluate on `n` rate samples
    /// (0 when it cannot run at all). For Thêo1 only even factors are valid
    /// ([`Estimator::valid_m`]).
    pub fn max_m(self, n: usize) -> usize {
        match self {
            Estimator::Avar | Estimator::Oavar | Estimator::Classical | Estimator::Totdev => n / 2,
            Estimator::Hdev | Estimator::Ohdev | Estimator::Htotdev => n / 3,
            Estimator::Mdev | Estimator::Tdev | Estimator::Mtotdev | Estimator::Ttotdev => {
                (n + 1) / 3
            }
            Estimator::Theo1 => n,
            Estimator::Mtie | Estimator::Tierms => n.saturating_sub(1),
        }
    }

    /// Whether `m` is an averaging factor this estimator accepts on `n` rate samples:
    /// `1 <= m <= max_m(n)`, and for Thêo1 also even (SP 1065 §5.2.15).
    pub fn valid_m(self, m: usize, n: usize) -> bool {
        match self {
            Estimator::Theo1 => theo1_valid_m(m, n + 1),
            _ => m >= 1 && m <= self.max_m(n),
        }
    }

    /// The averaging time in seconds that factor `m` stands for: `m tau0`, except Thêo1's
    /// effective `0.75 m tau0`.
    pub fn tau_s(self, m: usize, tau0_s: f64) -> f64 {
        match self {
            Estimator::Theo1 => 0.75 * m as f64 * tau0_s,
            _ => m as f64 * tau0_s,
        }
    }

    /// The estimate at factor `m` on angle points `x` (no gaps): (variance, number of
    /// terms), or `None` when there are not enough data.
    pub fn evaluate(self, x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
        match self {
            Estimator::Avar => avar(x, tau0_s, m),
            Estimator::Oavar => oavar(x, tau0_s, m),
            Estimator::Classical => classical(x, tau0_s, m),
            Estimator::Mdev => mvar(x, tau0_s, m),
            Estimator::Tdev => tvar(x, tau0_s, m),
            Estimator::Hdev => hvar(x, tau0_s, m),
            Estimator::Ohdev => ohvar(x, tau0_s, m),
            Estimator::Totdev => totvar(x, tau0_s, m),
            Estimator::Mtotdev => mtotvar(x, tau0_s, m),
            Estimator::Ttotdev => ttotvar(x, tau0_s, m),
            Estimator::Htotdev => htotvar(x, tau0_s, m),
            Estimator::Theo1 => theo1(x, tau0_s, m),
            Estimator::Mtie => mtie(x, tau0_s, m),
            Estimator::Tierms => tierms(x, tau0_s, m),
        }
    }

    /// The estimate at factor `m` on a series, honouring its gaps: the overlapping Allan
    /// variance skips every term whose window holds a missing sample ([`oavar_gaps`]);
    /// every other estimator refuses a series with gaps.
    ///
    /// # Errors
    /// [`Error::GapsNotSupported`] for a series with gaps and an estimator other than
    /// [`Estimator::Oavar`].
    pub fn evaluate_series(self, series: &Series, m: usize) -> Result<Option<(f64, usize)>> {
        self.check_gaps(series)?;
        if let Some(given) = as_given(series, self)? {
            return self.evaluate_series(&given, m);
        }
        let x = series.phase();
        let tau0 = series.tau0_s();
        Ok(match series.missing_prefix() {
            Some(missing) => oavar_gaps(x, missing, tau0, m),
            None => self.evaluate(x, tau0, m),
        })
    }

    fn check_gaps(self, series: &Series) -> Result<()> {
        let n_missing = series.n_missing();
        if n_missing > 0 && self != Estimator::Oavar {
            return Err(Error::GapsNotSupported {
                estimator: self.name().to_string(),
                n_missing,
            });
        }
        Ok(())
    }
}

impl FromStr for Estimator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "avar" | "adev" => Estimator::Avar,
            "oavar" | "oadev" => Estimator::Oavar,
            "classical" => Estimator::Classical,
            "mdev" | "mvar" | "modadev" | "modavar" => Estimator::Mdev,
            "tdev" | "tvar" => Estimator::Tdev,
            "hdev" | "hvar" => Estimator::Hdev,
            "ohdev" | "ohvar" => Estimator::Ohdev,
            "totdev" | "totvar" => Estimator::Totdev,
            "mtotdev" | "mtotvar" => Estimator::Mtotdev,
            "ttotdev" | "ttotvar" => Estimator::Ttotdev,
            "htotdev" | "htotvar" => Estimator::Htotdev,
            "theo1" => Estimator::Theo1,
            "mtie" => Estimator::Mtie,
            "tierms" | "tie-rms" | "tie_rms" => Estimator::Tierms,
            _ => {
                return Err(Error::invalid(
                    Param::Estimator,
                    s,
                    "known estimators: oavar, avar, classical, mdev, tdev, hdev, ohdev, \
                     totdev, mtotdev, ttotdev, htotdev, theo1, mtie, tierms",
                ))
            }
        })
    }
}

/// One point of a stability curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Averaging factor.
    pub m: usize,
    /// Averaging time in seconds.
    pub tau_s: f64,
    /// The variance-type quantity, in the rate unit squared (TVAR and TTOT: (rate unit ·
    /// s)^2; MTIE and TIE rms: their value squared, (rate unit · s)^2).
    pub variance: f64,
    /// The deviation, sqrt(variance), in the rate unit (TDEV, TTOT, MTIE, TIE rms: rate
    /// unit · s).
    pub deviation: f64,
    /// Number of terms summed.
    pub n_terms: usize,
    /// Equivalent degrees of freedom, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edf: Option<f64>,
    /// Identified noise exponent alpha (S_y ~ f^alpha), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<i32>,
    /// Lower confidence bound on the deviation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ci_low: Option<f64>,
    /// Upper confidence bound on the deviation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ci_high: Option<f64>,
}

/// A stability curve: one estimator over a tau grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// The estimator.
    pub estimator: Estimator,
    /// Sampling interval, s.
    pub tau0_s: f64,
    /// Number of rate samples.
    pub n_samples: usize,
    /// The unit of the rate (variances are in its square).
    pub unit: SeriesUnit,
    /// The points, by increasing tau.
    pub points: Vec<CurvePoint>,
}

/// The series with its rate offset restored, for the estimators that are not invariant
/// to a constant rate (TIE rms and MTIE, computed on the phase as given); `None` when
/// the series can be used as it is.
fn as_given(series: &Series, estimator: Estimator) -> Result<Option<Series>> {
    if !matches!(estimator, Estimator::Mtie | Estimator::Tierms) || series.rate_offset() == 0.0 {
        return Ok(None);
    }
    Series::from_phase(
        series.phase_as_given().into_owned(),
        series.tau0_s(),
        series.unit(),
    )
    .map(Some)
}

/// How a grid is evaluated on a record without gaps.
enum Plan<'a> {
    /// Every factor at once (`all` grids of OAVAR, MDEV, TDEV, OHDEV): [`Dense`].
    Dense(Box<Dense<'a>>),
    /// OAVAR's cache-blocked pass over the array (sparse grids): [`oavar_fused`].
    Fused,
    /// MTIE on many factors from one doubling table of window extrema: [`tie::mtie_many`].
    MtieTable,
    /// Each factor on its own, the taus in parallel.
    PerTau,
}

/// Which evaluation [`plan`] chooses (for the tests).
#[cfg(test)]
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum PlanKind {
    Dense,
    Fused,
    PerTau,
}

/// The plan [`plan`] makes for the `all` grid of `estimator` on `x` (for the tests).
#[cfg(test)]
pub(crate) fn tests_plan(estimator: Estimator, x: &[f64]) -> PlanKind {
    let n = x.len() - 1;
    let len = x.len();
    let ms = 1..=estimator.max_m(n);
    match plan(estimator, x, 1.0, |span| {
        direct_terms(ms.clone(), len, span)
    }) {
        Plan::Dense(_) => PlanKind::Dense,
        Plan::Fused => PlanKind::Fused,
        Plan::MtieTable | Plan::PerTau => PlanKind::PerTau,
    }
}

/// The plan for `estimator` on the angle points `x` for a grid whose direct sums at
/// `span m` (`span` = 2 or 3) have `direct(span)` terms in all: the all-at-once forms
/// where [`allm::many_is_faster`] expects them to beat the direct sums (the `all` grid:
/// 33 000 factors at N = 1e5).
fn plan<'a>(
    estimator: Estimator,
    x: &'a [f64],
    tau0: f64,
    direct: impl Fn(usize) -> f64,
) -> Plan<'a> {
    let n = x.len().saturating_sub(1);
    match estimator {
        // Dense grids (`all`): every factor at once in O(N log^2 N); sparse ones
        // (octave, per-decade) in one cache-blocked pass.
        Estimator::Oavar if allm::many_is_faster(n, direct(2)) => {
            Plan::Dense(Box::new(Dense::oavar(x, tau0)))
        }
        Estimator::Oavar => Plan::Fused,
        // The table (two arrays the size of the record) pays for itself once the
        // windows sum to a few passes over the record; beyond MTIE_TABLE_MAX points
        // the deques' O(window) memory is kept.
        Estimator::Mtie if direct(1) >= 4.0 * x.len() as f64 && x.len() <= MTIE_TABLE_MAX => {
            Plan::MtieTable
        }
        Estimator::Mdev | Estimator::Tdev if allm::many_is_faster(n, direct(3)) => {
            Plan::Dense(Box::new(Dense::mvar(x, tau0)))
        }
        Estimator::Ohdev if allm::many_is_faster(n, direct(3)) => {
            Plan::Dense(Box::new(Dense::ohvar(x, tau0)))
        }
        _ => Plan::PerTau,
    }
}

/// The longest angle array whose MTIE over many factors is computed from a table of
/// window extrema ([`tie::mtie_many`], two more arrays of its size: 512 MB here).
const MTIE_TABLE_MAX: usize = 1 << 25;

/// The terms of the direct sums at `span m` for the factors `ms` on `len` angle points
/// (the cost model of [`plan`]).
fn direct_terms(ms: impl Iterator<Item = usize>, len: usize, span: usize) -> f64 {
    ms.filter(|&m| m >= 1 && span * m <= len)
        .map(|m| (len - span * m) as f64)
        .sum()
}

/// Where [`run_plan`] hands the results of consecutive factors: (variance, number of
/// terms), `None` where the data do not reach the factor.
type ResultsSink<'a, E> =
    dyn FnMut(&[usize], &[Option<(f64, usize)>]) -> std::result::Result<(), E> + 'a;

/// Runs `plan` over the factors, given as consecutive chunks of increasing factors,
/// handing `f` the results of each chunk (cut where a band of the all-at-once sums
/// ends) in order.
fn run_plan<E>(
    plan: &Plan<'_>,
    estimator: Estimator,
    x: &[f64],
    tau0: f64,
    chunks: impl Iterator<Item = Vec<usize>>,
    f: &mut ResultsSink<'_, E>,
) -> std::result::Result<(), E> {
    use rayon::prelude::*;
    // The band of the all-at-once sums at hand (its factors may span several chunks).
    let mut band: Option<(usize, allm::BandSums)> = None;
    for ms in chunks {
        match plan {
            Plan::Dense(d) => {
                let mut k = 0;
                while k < ms.len() {
                    let g = d.band_of(ms[k]);
                    let mut e = k + 1;
                    while e < ms.len() && d.band_of(ms[e]) == g {
                        e += 1;
                    }
                    let run = &ms[k..e];
                    let mut r = match g {
                        Some(g) => {
                            if band.as_ref().is_none_or(|(h, _)| *h != g) {
                                // The band before is freed before the next is computed.
                                band.take();
                                band = Some((g, d.band(g)));
                            }
                            d.values(&band.as_ref().expect("just set").1, run)
                        }
                        None => vec![None; run.len()],
                    };
                    if estimator == Estimator::Tdev {
                        for (v, &m) in r.iter_mut().zip(run) {
                            if let Some((v, _)) = v {
                                let tau = m as f64 * tau0;
                                *v *= tau * tau / 3.0;
                            }
                        }
                    }
                    f(run, &r)?;
                    k = e;
                }
            }
            Plan::Fused => f(&ms, &oavar_fused(x, tau0, &ms))?,
            Plan::MtieTable => f(&ms, &tie::mtie_many(x, &ms))?,
            Plan::PerTau => {
                // The largest, most costly factors first so the threads stay busy.
                let mut r: Vec<Option<(f64, usize)>> = ms
                    .par_iter()
                    .rev()
                    .map(|&m| estimator.evaluate(x, tau0, m))
                    .collect();
                r.reverse();
                f(&ms, &r)?;
            }
        }
    }
    Ok(())
}

/// The estimates at the averaging factors `ms` on angle points `x` without gaps, in the
/// order of `ms`: (variance, number of terms) per factor, `None` where the data do not
/// reach it. This is [`compute`]'s evaluation (the all-factors-at-once forms on dense
/// grids, the taus in parallel otherwise) for callers that hold a borrowed phase array
/// and choose their own factors, such as the Python bindings; it does not check `ms`
/// against [`Estimator::valid_m`].
pub fn evaluate_many(
    estimator: Estimator,
    x: &[f64],
    tau0_s: f64,
    ms: &[usize],
) -> Vec<Option<(f64, usize)>> {
    let len = x.len();
    let plan = plan(estimator, x, tau0_s, |span| {
        direct_terms(ms.iter().copied(), len, span)
    });
    let mut sorted = ms.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut values = Vec::with_capacity(sorted.len());
    let run = run_plan(
        &plan,
        estimator,
        x,
        tau0_s,
        std::iter::once(sorted.clone()),
        &mut |_, r| {
            values.extend_from_slice(r);
            Ok::<(), std::convert::Infallible>(())
        },
    );
    let Ok(()) = run;
    ms.iter()
        .map(|m| values[sorted.binary_search(m).expect("every factor evaluated")])
        .collect()
}

/// The averaging factors of a grid that an estimator evaluates on a series, increasing:
/// every valid factor up to the largest (the `all` grid, generated as needed: it has
/// `N/2` of them), or a list.
enum Factors {
    Upto {
        estimator: Estimator,
        n: usize,
        max_m: usize,
    },
    List(Vec<usize>),
}

impl Factors {
    fn iter(&self) -> Box<dyn Iterator<Item = usize> + '_> {
        match self {
            Factors::Upto {
                estimator,
                n,
                max_m,
            } => Box::new((1..=*max_m).filter(move |&m| estimator.valid_m(m, *n))),
            Factors::List(v) => Box::new(v.iter().copied()),
        }
    }

    /// Consecutive runs of at most `chunk` factors.
    fn chunks(&self, chunk: usize) -> impl Iterator<Item = Vec<usize>> + '_ {
        let mut it = self.iter();
        let chunk = chunk.clamp(1, 1 << 16);
        std::iter::from_fn(move || {
            let c: Vec<usize> = it.by_ref().take(chunk).collect();
            (!c.is_empty()).then_some(c)
        })
    }
}

/// The averaging factors of `grid` that `estimator` evaluates on `series` ([`compute`]'s
/// checks).
fn factors(series: &Series, estimator: Estimator, grid: &TauGrid) -> Result<Factors> {
    let n = series.n_samples();
    let tau0 = series.tau0_s();
    let max_m = estimator.max_m(n);
    let ms = if *grid == TauGrid::All {
        // As `TauGrid::resolve` checks it, without the list of every factor.
        if max_m == 0 {
            TauGrid::All.resolve(n, tau0, max_m)?;
        }
        Factors::Upto {
            estimator,
            n,
            max_m,
        }
    } else {
        let mut ms = grid.resolve(n, tau0, max_m)?;
        if let TauGrid::List(taus) = grid {
            if let Some(&m) = ms.iter().find(|&&m| !estimator.valid_m(m, n)) {
                let t = taus
                    .iter()
                    .copied()
                    .find(|t| (t / tau0).round() as usize == m)
                    .unwrap_or(m as f64 * tau0);
                return Err(Error::invalid(
                    Param::Taus,
                    t,
                    &format!(
                        "{} cannot use averaging factor m = {m} on {n} samples \
                         (Theo1 needs an even m)",
                        estimator.name()
                    ),
                ));
            }
        }
        ms.retain(|&m| estimator.valid_m(m, n));
        Factors::List(ms)
    };
    if ms.iter().next().is_none() {
        return Err(Error::TooFewSamples {
            what: format!("{} at its smallest averaging factor", estimator.name()),
            needed: 3,
            have: n as u64,
        });
    }
    Ok(ms)
}

/// [`compute`] handing the points to `f` in consecutive chunks of at most `chunk`
/// factors' points (by increasing tau), so that a dense grid's curve need not be held
/// whole. Every check of [`compute`] is made before the first chunk. Returns the curve
/// without its points.
pub(crate) fn for_each_chunk<E: From<Error>>(
    series: &Series,
    estimator: Estimator,
    grid: &TauGrid,
    chunk: usize,
    f: &mut dyn FnMut(&mut [CurvePoint]) -> std::result::Result<(), E>,
) -> std::result::Result<Curve, E> {
    estimator.check_gaps(series)?;
    if let Some(given) = as_given(series, estimator)? {
        return for_each_chunk(&given, estimator, grid, chunk, f);
    }
    let ms = factors(series, estimator, grid)?;
    let tau0 = series.tau0_s();
    let curve = Curve {
        estimator,
        tau0_s: tau0,
        n_samples: series.n_samples(),
        unit: series.unit(),
        points: Vec::new(),
    };
    let mut emit = |ms: &[usize], r: &[Option<(f64, usize)>]| -> std::result::Result<(), E> {
        let mut points: Vec<CurvePoint> = ms
            .iter()
            .zip(r)
            .filter_map(|(&m, r)| {
                r.map(|(v, terms)| CurvePoint {
                    m,
                    tau_s: estimator.tau_s(m, tau0),
                    variance: v,
                    deviation: v.max(0.0).sqrt(),
                    n_terms: terms,
                    edf: None,
                    alpha: None,
                    ci_low: None,
                    ci_high: None,
                })
            })
            .collect();
        if points.is_empty() {
            return Ok(());
        }
        f(&mut points)
    };
    if series.missing_prefix().is_none() {
        let x = series.phase();
        let len = x.len();
        let plan = plan(estimator, x, tau0, |span| {
            direct_terms(ms.iter(), len, span)
        });
        run_plan(&plan, estimator, x, tau0, ms.chunks(chunk), &mut emit)?;
    } else {
        use rayon::prelude::*;
        for c in ms.chunks(chunk) {
            // Taus in parallel (the largest, most costly factors first so the threads
            // stay busy), results in grid order whatever the number of threads.
            let mut r = c
                .par_iter()
                .rev()
                .map(|&m| estimator.evaluate_series(series, m))
                .collect::<Result<Vec<_>>>()?;
            r.reverse();
            emit(&c, &r)?;
        }
    }
    Ok(curve)
}

/// Computes `estimator` on `series` over `grid`.
///
/// # Errors
/// [`Error::TooFewSamples`] when the series is too short for the grid (or for a tau of
/// an explicit list), [`Error::InvalidParameter`] for a tau that is not a multiple of tau0
/// (or, for Thêo1, an odd factor in an explicit list), [`Error::GapsNotSupported`] for a
/// series with gaps and an estimator other than [`Estimator::Oavar`].
///
/// For Thêo1 the grid runs over the averaging factor m (even factors only) and each
/// point's `tau_s` is `0.75 m tau0`; an explicit list means `m = tau / tau0`.
///
/// A dense grid's curve can be computed, annotated and written a chunk of points at a
/// time, without holding it whole: [`crate::stream::compute_streamed`] (the same
/// points).
///
/// # Examples
/// ```
/// use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};
/// let s = Series::from_rate(&[1.0, -1.0, 1.0, -1.0], 1.0, SeriesUnit::DegPerHour).unwrap();
/// let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
/// assert_eq!(c.points.len(), 2);
/// assert!((c.points[0].variance - 2.0).abs() < 1e-12);
/// ```
pub fn compute(series: &Series, estimator: Estimator, grid: &TauGrid) -> Result<Curve> {
    let mut points = Vec::new();
    let mut curve = for_each_chunk(series, estimator, grid, usize::MAX, &mut |c| {
        points.extend_from_slice(c);
        Ok::<(), Error>(())
    })?;
    curve.points = points;
    Ok(curve)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::white;

    /// On a dense grid MDEV, TDEV and OHDEV take every factor at once; the curve is the
    /// direct one to 1e-9.
    #[test]
    fn dense_grids_match_the_direct_sums() {
        let s = Series::from_rate(&white(3000, 5), 0.1, SeriesUnit::None).unwrap();
        for e in [Estimator::Mdev, Estimator::Tdev, Estimator::Ohdev] {
            let c = compute(&s, e, &TauGrid::All).unwrap();
            assert!(c.points.len() > 900, "{e:?}");
            assert!(
                matches!(
                    plan(e, s.phase(), 0.1, |span| direct_terms(1..=3, 3001, span)),
                    Plan::PerTau
                ),
                "a sparse grid is direct"
            );
            for p in &c.points {
                let (v, t) = e.evaluate(s.phase(), 0.1, p.m).unwrap();
                assert_eq!(p.n_terms, t);
                assert!(
                    ((p.variance - v) / v).abs() < crate::prec::FAST_VS_NAIVE_REL,
                    "{e:?} m={}: {} vs {v}",
                    p.m,
                    p.variance
                );
            }
        }
    }

    #[test]
    fn names_round_trip_and_aliases() {
        for e in ALL_ESTIMATORS {
            assert_eq!(e.name().parse::<Estimator>().unwrap(), e);
            let json = serde_json::to_string(&e).unwrap();
            assert_eq!(json, format!("\"{}\"", e.name()));
        }
        for (alias, e) in [
            ("adev", Estimator::Avar),
            ("oadev", Estimator::Oavar),
            ("mvar", Estimator::Mdev),
            ("tvar", Estimator::Tdev),
            ("hvar", Estimator::Hdev),
            ("ohvar", Estimator::Ohdev),
            ("totvar", Estimator::Totdev),
            ("mtotvar", Estimator::Mtotdev),
            ("ttotvar", Estimator::Ttotdev),
            ("htotvar", Estimator::Htotdev),
            ("TIE-RMS", Estimator::Tierms),
        ] {
            assert_eq!(alias.parse::<Estimator>().unwrap(), e);
        }
        assert!("theo2".parse::<Estimator>().is_err());
    }

    #[test]
    fn theo1_grid_uses_even_factors_and_effective_tau() {
        let s = Series::from_rate(&white(200, 1), 0.5, SeriesUnit::None).unwrap();
        let c = compute(&s, Estimator::Theo1, &TauGrid::Octave).unwrap();
        let ms: Vec<usize> = c.points.iter().map(|p| p.m).collect();
        assert_eq!(ms, vec![2, 4, 8, 16, 32, 64, 128]);
        for p in &c.points {
            assert_eq!(p.tau_s, 0.75 * p.m as f64 * 0.5);
        }
        // An explicit list means m = tau / tau0, Thêo1 included; odd m is refused.
        let c = compute(&s, Estimator::Theo1, &TauGrid::List(vec![5.0])).unwrap();
        assert_eq!(c.points[0].m, 10);
        let err = compute(&s, Estimator::Theo1, &TauGrid::List(vec![5.5])).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{err}");
        // Every estimator's grid stays inside its range and yields a point per m.
        for e in ALL_ESTIMATORS {
            for grid in [TauGrid::Octave, TauGrid::All] {
                let c = compute(&s, e, &grid).unwrap();
                assert!(!c.points.is_empty());
                for p in &c.points {
                    assert!(e.valid_m(p.m, 200), "{} m={}", e.name(), p.m);
                    assert!(p.n_terms >= 1 && p.variance >= 0.0);
                }
            }
        }
    }

    #[test]
    fn gaps_refused_except_oavar() {
        let mut y = white(100, 2);
        y[10] = f64::NAN;
        y[50] = f64::NAN;
        let s = Series::from_rate(&y, 1.0, SeriesUnit::None).unwrap();
        assert_eq!(s.n_missing(), 2);
        let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
        assert_eq!(c.points[0].n_terms, 99 - 4);
        for e in ALL_ESTIMATORS
            .into_iter()
            .filter(|&e| e != Estimator::Oavar)
        {
            let err = compute(&s, e, &TauGrid::Octave).unwrap_err();
            let msg = err.to_string();
            assert!(
                msg.contains(e.name()) && msg.contains(" 2 missing"),
                "{msg}"
            );
        }
    }
}
