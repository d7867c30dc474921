//! Variance estimators of the rate (docs/conventions.md §3) and the curve type they produce.
//!
//! All estimators take the angle array `x` of a [`Series`] (`N + 1` points, see
//! [`crate::series`]) and an averaging factor `m`, tau = m * tau0. Variances are in the
//! series' rate unit squared ((deg/h)^2 for gyros).
//!
//! | estimator | NIST SP 1065 | terms (`n_terms`, N rate samples) | cost per tau | gaps |
//! |---|---|---|---|---|
//! | [`oavar`] | §5.2.4 eq. 11 | N - 2m + 1 (used terms with gaps) | O(N); dense grids: O(N log^2 N) for all m (`oavar_many`) | skipped ([`oavar_gaps`]) |
//! | [`avar`] | §5.2.2 eq. 7 | floor(N/m) - 1 | O(N/m) | refused |
//! | [`classical`] | docs/conventions.md §3 | floor(N/m) means | O(N/m) | refused |
//! | [`mvar`], [`tvar`] | §5.2.5 eq. 14, §5.2.6 eq. 17 | N - 3m + 2 | O(N); dense grids: O(N log^2 N) for all m (`mvar_many`) | refused |
//! | [`hvar`] | §5.2.8 eq. 18 | floor(N/m) - 2 | O(N/m) | refused |
//! | [`ohvar`] | §5.2.9 eq. 20 | N - 3m + 1 | O(N); dense grids: O(N log^2 N) for all m (`ohvar_many`) | refused |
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
//! costs O(N^2) one tau at a time) is computed for all factors at once when
//! `oavar_many_is_faster` says so: eq. 11's squares expanded into prefix sums of
//! `x^2`, one FFT autocorrelation and divide-and-conquer sums of the first and last m
//! lag-m products, O(N log^2 N) in all (`oavar_many`). Each factor's rounding bound is
//! checked as for Thêo1 and the factors where it exceeds `MANY_MAX_REL` = 1e-10 of
//! the result are summed directly: the smallest factors, about 60 of 10^4 for white FM
//! and 340 for random walk FM at N = 2 10^4. Series with gaps keep the direct
//! gap-tolerant sums. At N = 10^5 the whole `all` grid takes about 45 ms of one core
//! instead of about 2 s.

mod allan;
mod allm;
mod bias;
mod hadamard;
mod kernels;
mod modified;
mod theo;
mod tie;
mod total;

pub use allan::{avar, classical, oavar, oavar_gaps};
// Internal strategies of the dispatch below: not part of the API.
pub(crate) use allan::oavar_fused;
pub(crate) use allm::mvar_sums_many;
pub(crate) use allm::{mvar_many, oavar_many, oavar_many_is_faster, ohvar_many};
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

/// MDEV, TDEV and OHDEV on a dense grid of a record without gaps: every factor at once
/// (`mvar_many`, `ohvar_many`) when [`allm::many_is_faster`] expects it to beat the
/// direct sums (the `all` grid: 33 000 factors at N = 1e5), else `None`.
fn many_of(
    estimator: Estimator,
    x: &[f64],
    tau0: f64,
    ms: &[usize],
) -> Option<Vec<Option<(f64, usize)>>> {
    let len = x.len();
    let n_samples = len.saturating_sub(1);
    let direct = |span: usize| -> f64 {
        ms.iter()
            .filter(|&&m| m >= 1 && span * m <= len)
            .map(|&m| (len - span * m) as f64)
            .sum()
    };
    match estimator {
        Estimator::Mdev | Estimator::Tdev if allm::many_is_faster(n_samples, direct(3)) => {
            let r = mvar_many(x, tau0, ms);
            Some(if estimator == Estimator::Tdev {
                r.into_iter()
                    .zip(ms)
                    .map(|(v, &m)| {
                        v.map(|(v, t)| {
                            let tau = m as f64 * tau0;
                            (tau * tau / 3.0 * v, t)
                        })
                    })
                    .collect()
            } else {
                r
            })
        }
        Estimator::Ohdev if allm::many_is_faster(n_samples, direct(3)) => {
            Some(ohvar_many(x, tau0, ms))
        }
        _ => None,
    }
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
    use rayon::prelude::*;
    let n = x.len().saturating_sub(1);
    if estimator == Estimator::Oavar {
        // Dense grids (`all`): every factor at once in O(N log^2 N) ([`oavar_many`]);
        // sparse ones (octave, per-decade) in one cache-blocked pass ([`oavar_fused`]).
        return if oavar_many_is_faster(n, ms) {
            oavar_many(x, tau0_s, ms)
        } else {
            oavar_fused(x, tau0_s, ms)
        };
    }
    if let Some(r) = many_of(estimator, x, tau0_s, ms) {
        return r;
    }
    // The largest, most costly factors first so the threads stay busy.
    let mut r: Vec<Option<(f64, usize)>> = ms
        .par_iter()
        .rev()
        .map(|&m| estimator.evaluate(x, tau0_s, m))
        .collect();
    r.reverse();
    r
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
/// # Examples
/// ```
/// use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};
/// let s = Series::from_rate(&[1.0, -1.0, 1.0, -1.0], 1.0, SeriesUnit::DegPerHour).unwrap();
/// let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
/// assert_eq!(c.points.len(), 2);
/// assert!((c.points[0].variance - 2.0).abs() < 1e-12);
/// ```
pub fn compute(series: &Series, estimator: Estimator, grid: &TauGrid) -> Result<Curve> {
    estimator.check_gaps(series)?;
    if let Some(given) = as_given(series, estimator)? {
        return compute(&given, estimator, grid);
    }
    let n = series.n_samples();
    let tau0 = series.tau0_s();
    let mut ms = grid.resolve(n, tau0, estimator.max_m(n))?;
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
    if ms.is_empty() {
        return Err(Error::TooFewSamples {
            what: format!("{} at its smallest averaging factor", estimator.name()),
            needed: 3,
            have: n as u64,
        });
    }
    // Taus in parallel (rayon; the largest, most costly factors first so the threads
    // stay busy), results in grid order whatever the number of threads.
    use rayon::prelude::*;
    let evaluated: Vec<(usize, Option<(f64, usize)>)> = if series.missing_prefix().is_none() {
        let r = evaluate_many(estimator, series.phase(), tau0, &ms);
        ms.iter().copied().zip(r).rev().collect()
    } else {
        ms.par_iter()
            .rev()
            .map(|&m| estimator.evaluate_series(series, m).map(|r| (m, r)))
            .collect::<Result<Vec<_>>>()?
    };
    let mut points = Vec::with_capacity(evaluated.len());
    for (m, r) in evaluated.into_iter().rev() {
        if let Some((v, terms)) = r {
            points.push(CurvePoint {
                m,
                tau_s: estimator.tau_s(m, tau0),
                variance: v,
                deviation: v.max(0.0).sqrt(),
                n_terms: terms,
                edf: None,
                alpha: None,
                ci_low: None,
                ci_high: None,
            });
        }
    }
    Ok(Curve {
        estimator,
        tau0_s: tau0,
        n_samples: n,
        unit: series.unit(),
        points,
    })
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
                many_of(e, s.phase(), 0.1, &[1, 2, 3]).is_none(),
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
