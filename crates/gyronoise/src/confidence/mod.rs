//! Confidence intervals: equivalent degrees of freedom (edf), noise identification and
//! chi-squared bounds (docs/conventions.md §3 "Confidence", issue 3).
//!
//! A variance estimate `s^2` with `edf` degrees of freedom is taken as
//! `s^2 ~ sigma^2 chi2(edf) / edf`; the two-sided interval at confidence `c` on the
//! deviation is `s sqrt(edf / chi2_{(1+c)/2}) .. s sqrt(edf / chi2_{(1−c)/2})`
//! (NIST SP 1065, confidence intervals). The edf depends on the statistic ([`EdfKind`]), the
//! noise type (exponent alpha, `S_y(f) ~ f^alpha`), the averaging factor m and the
//! length of the data:
//!
//! - Allan, modified Allan, time and Hadamard families: Greenhall & Riley (PTTI 2003),
//!   [`edf_greenhall`];
//! - total family and Theo1: SP 1065's empirical formulas ([`total`]);
//! - noise type per point: lag-1 autocorrelation (Riley & Greenhall 2004) with the B1
//!   ratio and R(n) where the data are too short ([`noise_id`]).
//!
//! Conventions matching Stable32 (checked against its tables in the tests): N is the
//! number of **phase** points (`n_samples + 1`) in the Greenhall algorithm and Theo1;
//! the total family's `T/tau` is `n_samples / m`.
//!
//! ## Agreement with Stable32 (tests/confidence.rs)
//!
//! With the tables' own Alpha column, every MinSigma/MaxSigma of the Allan, overlapping
//! Allan, modified Allan, time, Hadamard and overlapping Hadamard tables (PHASE.DAT,
//! ocxo, gps, Keysight, pink), of the total and Hadamard total tables and of the
//! modified/time total rows with m < 10 matches to 1e-3. Known, documented
//! differences, where Stable32 does not use SP 1065's published formulas:
//!
//! - modified total and time total, m >= 10: Stable32's edf (backed out of its bounds)
//!   is about 1.34 N/m − 2 for white FM and 14.3, 5.7 for flicker PM at m = 100, 200
//!   (N = 1000), 1.2–1.4 times SP 1065 the MTOTVAR table; bounds differ by up to 6.5 %. (For
//!   m < 10 Stable32 uses the MVAR edf and so do we, see [`STABLE32_TOTAL_SMALL_M`].)
//! - total variance, flicker PM, T/tau < 4 (gps m = 65536): edf 43.7 against 41.6 from
//!   the simple formula (bounds 0.3 %).
//!
//! The numerics written by hand for speed (the chi-squared distribution function and
//! quantile, the fast form of Greenhall's sum for flicker PM) are in the private module
//! `kernels`, beside the references they are tested against.
//!
//! Noise identification matches Stable32's Alpha column of the overlapping Allan
//! tables of PHASE.DAT, gps (and its Allan decade table), Keysight and pink at every
//! point, and of ocxo except the last two points (see [`noise_id`]).

pub mod greenhall;
mod kernels;
pub mod noise_id;
pub mod total;

pub use greenhall::edf_greenhall;
pub use noise_id::{identify, identify_curve, NoiseId, NoiseInput, NoiseMethod};

use crate::error::{Error, Param, Result};
use crate::series::Series;
use crate::variance::Curve;
use kernels::{chi2_quantile, Chi2};
use statrs::distribution::ContinuousCDF;

/// The default confidence level: 68.3 % (one sigma), as in Stable32.
pub const DEFAULT_CONFIDENCE: f64 = 0.683;

/// Below this averaging factor the modified total, time total and Hadamard total edf
/// are not SP 1065's empirical formulas (fitted to long averaging times) but, as in
/// Stable32, the edf of the underlying short-tau statistic: Greenhall's MVAR edf for
/// MTOT/TTOT, the simple overlapping-Allan edf for HTOT. Stable32's own bounds on
/// PHASE.DAT show the switch: its MTOT edf rises from 120 at m = 8 to 133 at m = 10.
/// The exact threshold inside 9..=10 (MTOT) or 9..=16 (HTOT) is not determined by the
/// reference tables; 10 fits both.
pub const STABLE32_TOTAL_SMALL_M: usize = 10;

/// The statistic family, as far as its edf is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EdfKind {
    /// Allan variance (d = 2, F = m); `overlapping` selects S = m, else S = 1.
    Allan {
        /// Fully overlapping estimator.
        overlapping: bool,
    },
    /// Modified Allan variance (d = 2, F = 1, S = m).
    Modified,
    /// Time variance, `tau^2 MVAR / 3`: the edf of MVAR.
    Time,
    /// Hadamard variance (d = 3, F = m); `overlapping` selects S = m, else S = 1.
    Hadamard {
        /// Fully overlapping estimator.
        overlapping: bool,
    },
    /// Total variance (SP 1065 the TOTVAR table).
    Total,
    /// Modified total variance (SP 1065 the MTOTVAR table).
    ModTotal,
    /// Time total variance (edf of MTOTVAR).
    TimeTotal,
    /// Hadamard total variance (SP 1065 the HTOTVAR table).
    HadamardTotal,
    /// Theo1 (SP 1065 the Thêo1 formulas); m is the averaging factor, effective tau 0.75 m tau0.
    Theo1,
}

impl std::str::FromStr for EdfKind {
    type Err = Error;
    /// The statistic's command-line name (`adev`/`avar`, `oadev`/`oavar`, `mdev`,
    /// `tdev`, `hdev`, `ohdev`, `totdev`, `mtotdev`, `ttotdev`, `htotdev`, `theo1`), so a
    /// caller can map an estimator to its edf family by name.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::Estimator`] for a statistic without an edf
    /// here (e.g. `classical`, `mtie`, `tierms`).
    ///
    /// # Examples
    /// ```
    /// use gyronoise::confidence::EdfKind;
    /// assert_eq!("ohdev".parse::<EdfKind>().unwrap(), EdfKind::Hadamard { overlapping: true });
    /// assert!("mtie".parse::<EdfKind>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "adev" | "avar" => EdfKind::Allan { overlapping: false },
            "oadev" | "oavar" => EdfKind::Allan { overlapping: true },
            "mdev" | "mvar" => EdfKind::Modified,
            "tdev" | "tvar" => EdfKind::Time,
            "hdev" | "hvar" => EdfKind::Hadamard { overlapping: false },
            "ohdev" | "ohvar" => EdfKind::Hadamard { overlapping: true },
            "totdev" | "totvar" => EdfKind::Total,
            "mtotdev" | "mtotvar" => EdfKind::ModTotal,
            "ttotdev" | "ttotvar" => EdfKind::TimeTotal,
            "htotdev" | "htotvar" => EdfKind::HadamardTotal,
            "theo1" => EdfKind::Theo1,
            _ => {
                return Err(Error::invalid(
                    Param::Estimator,
                    s,
                    "no confidence interval for this statistic (edf is defined for the \
                     Allan, modified, time, Hadamard and total families and Theo1)",
                ))
            }
        })
    }
}

impl crate::Estimator {
    /// The estimator's edf family, or `None` for those without an edf model here
    /// (classical variance, MTIE, TIE rms).
    pub fn edf_kind(self) -> Option<EdfKind> {
        use crate::Estimator as E;
        Some(match self {
            E::Avar => EdfKind::Allan { overlapping: false },
            E::Oavar => EdfKind::Allan { overlapping: true },
            E::Mdev => EdfKind::Modified,
            E::Tdev => EdfKind::Time,
            E::Hdev => EdfKind::Hadamard { overlapping: false },
            E::Ohdev => EdfKind::Hadamard { overlapping: true },
            E::Totdev => EdfKind::Total,
            E::Mtotdev => EdfKind::ModTotal,
            E::Ttotdev => EdfKind::TimeTotal,
            E::Htotdev => EdfKind::HadamardTotal,
            E::Theo1 => EdfKind::Theo1,
            E::Classical | E::Mtie | E::Tierms => return None,
        })
    }
}

impl EdfKind {
    /// The largest number of differences the noise identification may take for this
    /// statistic (Riley & Greenhall 2004: 2 for the Allan family, 3 for Hadamard), so
    /// that the identified alpha is one the statistic converges for.
    pub fn d_max(self) -> u32 {
        match self {
            EdfKind::Hadamard { .. } | EdfKind::HadamardTotal => 3,
            _ => 2,
        }
    }
}

/// Equivalent degrees of freedom of `kind` at averaging factor `m` for noise exponent
/// `alpha` on a series of `n_samples` rate samples (`n_samples + 1` phase points).
///
/// - Allan / modified / time / Hadamard: [`edf_greenhall`] with N = `n_samples + 1`.
/// - Total: SP 1065 the TOTVAR table for alpha = 0, −1, −2 with `T/tau = n_samples / m`; for
///   white and flicker PM (where SP 1065 gives no formula) the simple edf of the
///   overlapping Allan variance ([`total::edf_oavar_simple`]), as Stable32 does.
/// - Modified total and time total: SP 1065 the MTOTVAR table for m >= [`STABLE32_TOTAL_SMALL_M`];
///   below it the Greenhall edf of MVAR, as Stable32 does.
/// - Hadamard total: SP 1065 the HTOTVAR table for alpha <= 0 and m >= [`STABLE32_TOTAL_SMALL_M`];
///   for PM noise (no SP 1065 entry) and for smaller m the simple overlapping-Allan edf
///   ([`total::edf_oavar_simple`]; the HTOTVAR table for alpha < −2 where it has none), which is what Stable32's bounds imply (PHASE.DAT:
///   edf 676, 579, 353, 187 at m = 1, 2, 4, 8 against 666, 570, 346, 182 from the simple
///   formula and 1786, 891, 444, 220 from the HTOTVAR table; frequency run, white PM: about 508
///   at m = 1..16 against 500; the overlapping Hadamard edf, 432, does not match).
/// - Theo1: SP 1065 the Thêo1 formulas with N = `n_samples + 1`.
///
/// `None` when the formula does not cover `alpha` or there are too few data.
///
/// # Examples
/// ```
/// use gyronoise::confidence::{edf, EdfKind};
/// // Overlapping Allan, white FM, m = 8 on 1000 samples (Stable32: about 168).
/// let e = edf(EdfKind::Allan { overlapping: true }, 0, 8, 1000).unwrap();
/// assert!((e - 166.0).abs() < 1.0);
/// ```
pub fn edf(kind: EdfKind, alpha: i32, m: usize, n_samples: usize) -> Option<f64> {
    let n_phase = n_samples + 1;
    let e = match kind {
        EdfKind::Allan { overlapping } => edf_greenhall(alpha, 2, m, false, overlapping, n_phase),
        EdfKind::Modified | EdfKind::Time => edf_greenhall(alpha, 2, m, true, true, n_phase),
        EdfKind::Hadamard { overlapping } => {
            edf_greenhall(alpha, 3, m, false, overlapping, n_phase)
        }
        EdfKind::Total => total::edf_totvar(alpha, n_samples, m)
            .or_else(|| total::edf_oavar_simple(alpha, n_phase, m)),
        EdfKind::ModTotal | EdfKind::TimeTotal if m < STABLE32_TOTAL_SMALL_M => {
            edf_greenhall(alpha, 2, m, true, true, n_phase)
        }
        EdfKind::ModTotal | EdfKind::TimeTotal => total::edf_mtotvar(alpha, n_samples, m),
        EdfKind::HadamardTotal if m < STABLE32_TOTAL_SMALL_M => {
            total::edf_oavar_simple(alpha, n_phase, m)
                .or_else(|| total::edf_htotvar(alpha, n_samples, m))
        }
        EdfKind::HadamardTotal => total::edf_htotvar(alpha, n_samples, m)
            .or_else(|| total::edf_oavar_simple(alpha, n_phase, m)),
        EdfKind::Theo1 => total::edf_theo1(alpha, n_phase, m),
    }?;
    (e.is_finite() && e > 0.0).then_some(e)
}

/// The confidence levels an interval is computed for, inclusive. Below 0.5 the central
/// interval of a skewed chi-squared can lie wholly on one side of the estimate (at
/// 0.001 both quantiles are near the median, below the edf, so the "interval" started
/// at the estimate); above `1 - 1e-9` the upper tail probability (below 5e-10) is no
/// longer resolved by the distribution function near 1 (at `0.9999999999999999` the
/// upper tail rounded to 0 and ci_low printed 0).
pub const CONFIDENCE_RANGE: (f64, f64) = (0.5, 1.0 - 1e-9);

/// Checks a confidence level.
///
/// # Errors
/// [`Error::InvalidParameter`] naming [`Param::Confidence`] outside [`CONFIDENCE_RANGE`].
pub fn check_confidence(confidence: f64) -> Result<()> {
    let (lo, hi) = CONFIDENCE_RANGE;
    if confidence >= lo && confidence <= hi {
        Ok(())
    } else {
        Err(Error::invalid(
            Param::Confidence,
            confidence,
            "the confidence level must be from 0.5 to 0.999999999 (e.g. 0.683, 0.95): \
             below 0.5 a chi-squared interval can lie wholly on one side of the estimate, \
             and above 1 - 1e-9 its tail is not resolved",
        ))
    }
}

/// The two-sided chi-squared interval on a deviation `dev` with `edf` degrees of
/// freedom at `confidence` (SP 1065, chi-squared confidence intervals): `(dev sqrt(edf/chi2_hi), dev
/// sqrt(edf/chi2_lo))` with `chi2_lo`, `chi2_hi` the `(1 − c)/2` and `(1 + c)/2`
/// quantiles of chi-squared with `edf` (not necessarily whole) degrees of freedom.
///
/// # Errors
/// [`Error::InvalidParameter`] for a confidence outside (0, 1) or an edf that is not
/// positive and finite.
///
/// # Examples
/// ```
/// use gyronoise::confidence::chi2_bounds;
/// let (lo, hi) = chi2_bounds(1.0, 100.0, 0.683).unwrap();
/// assert!(lo < 1.0 && hi > 1.0);
/// // chi-squared is skewed: the interval reaches further up than down.
/// assert!(hi - 1.0 > 1.0 - lo);
/// ```
pub fn chi2_bounds(dev: f64, edf: f64, confidence: f64) -> Result<(f64, f64)> {
    Chi2Levels::new(confidence)?.bounds(dev, edf)
}

/// The two tail probabilities of a two-sided interval and their standard normal
/// quantiles, worked out once per confidence level: a dense tau grid asks for 1e5
/// chi-squared quantiles at the same level.
#[derive(Debug, Clone, Copy)]
struct Chi2Levels {
    p: [f64; 2],
    z: [f64; 2],
}

impl Chi2Levels {
    fn new(confidence: f64) -> Result<Self> {
        use statrs::distribution::Normal;
        check_confidence(confidence)?;
        let lo = (1.0 - confidence) / 2.0;
        let p = [lo, 1.0 - lo];
        let n = Normal::standard();
        Ok(Chi2Levels {
            p,
            z: p.map(|q| n.inverse_cdf(q)),
        })
    }

    /// [`chi2_bounds`] at this level.
    fn bounds(&self, dev: f64, edf: f64) -> Result<(f64, f64)> {
        if !(edf.is_finite() && edf > 0.0) {
            return Err(Error::invalid(
                Param::Edf,
                edf,
                "degrees of freedom must be positive",
            ));
        }
        let chi = Chi2::new(edf);
        let lo_q = chi2_quantile(&chi, self.p[0], self.z[0]);
        let hi_q = chi2_quantile(&chi, self.p[1], self.z[1]);
        let (lo, hi) = (dev * (edf / hi_q).sqrt(), dev * (edf / lo_q).sqrt());
        // Below about one degree of freedom chi-squared is so skewed that its upper
        // quantile can fall below its mean edf (at edf = 0.1 the 84 % point is 0.038; mpmath),
        // which would put the whole interval above the estimate (Theo1 on 4 samples).
        // Such an interval says nothing useful either way; widening it to reach the
        // estimate keeps it honest (never narrower than the chi-squared one).
        Ok((lo.min(dev), hi.max(dev)))
    }
}

/// Options of [`annotate_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnnotateOptions {
    /// Confidence level, default [`DEFAULT_CONFIDENCE`].
    pub confidence: f64,
    /// A noise exponent to use at every point instead of identifying it (Stable32's
    /// fixed "Alpha" option).
    pub alpha: Option<i32>,
    /// Which series noise identification differences.
    pub input: NoiseInput,
}

impl Default for AnnotateOptions {
    fn default() -> Self {
        AnnotateOptions {
            confidence: DEFAULT_CONFIDENCE,
            alpha: None,
            input: NoiseInput::Phase,
        }
    }
}

/// Fills each point's `alpha`, `edf`, `ci_low` and `ci_high` for a curve computed on
/// `series` with a statistic of family `kind`, at `confidence`, identifying the noise
/// at every point (see [`annotate_with`]).
///
/// # Errors
/// As [`annotate_with`].
///
/// # Examples
/// ```
/// use gyronoise::confidence::{annotate, EdfKind};
/// use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};
/// let y: Vec<f64> = (0..1000u64).map(|k| ((k * 7919) % 1000) as f64 / 1000.0).collect();
/// let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
/// let mut c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
/// annotate(&mut c, &s, EdfKind::Allan { overlapping: true }, 0.683).unwrap();
/// let p = &c.points[0];
/// assert!(p.ci_low.unwrap() < p.deviation && p.deviation < p.ci_high.unwrap());
/// ```
pub fn annotate(curve: &mut Curve, series: &Series, kind: EdfKind, confidence: f64) -> Result<()> {
    annotate_with(
        curve,
        series,
        kind,
        &AnnotateOptions {
            confidence,
            ..AnnotateOptions::default()
        },
    )
}

/// Fills each point's `alpha`, `edf`, `ci_low` and `ci_high`.
///
/// The noise exponent is `options.alpha` when given, else identified at the point's m
/// by [`identify_curve`] (lag-1 ACF, or B1/R(n) on short data, the previous point's
/// type where even B1 has too few averages) with the statistic's [`EdfKind::d_max`]. A point whose noise cannot be identified or whose edf formula
/// does not cover the identified alpha keeps `edf`, `ci_low`, `ci_high` as `None`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a confidence outside (0, 1), or when the noise
/// must be identified on a series with gaps (the ACF of a gap-filled series would be
/// wrong; give `alpha` instead).
pub fn annotate_with(
    curve: &mut Curve,
    series: &Series,
    kind: EdfKind,
    options: &AnnotateOptions,
) -> Result<()> {
    Annotator::new(series, kind, options)?.annotate(&mut curve.points)
}

/// [`annotate_with`] chunk by chunk along a curve (the points of each chunk by
/// increasing factor, after those of the chunk before): what a point's noise type takes
/// from the points before it is carried from one chunk to the next, so the chunks are
/// annotated as the whole curve would be (a dense grid's points need not all be held).
pub(crate) struct Annotator<'a> {
    kind: EdfKind,
    levels: Chi2Levels,
    alpha: Option<i32>,
    n: usize,
    ids: noise_id::CurveIds<'a>,
}

impl<'a> Annotator<'a> {
    /// # Errors
    /// As [`annotate_with`].
    pub(crate) fn new(
        series: &'a Series,
        kind: EdfKind,
        options: &AnnotateOptions,
    ) -> Result<Self> {
        let levels = Chi2Levels::new(options.confidence)?;
        if options.alpha.is_none() && series.n_missing() > 0 {
            return Err(Error::invalid(
                Param::Alpha,
                "auto",
                "noise identification needs a series without gaps; state the noise exponent",
            ));
        }
        Ok(Annotator {
            kind,
            levels,
            alpha: options.alpha,
            n: series.n_samples(),
            ids: noise_id::CurveIds::new(
                series.phase(),
                series.rate_offset() * series.tau0_s(),
                series.tau0_s(),
                kind.d_max(),
                options.input,
            ),
        })
    }

    /// Fills the points' `alpha`, `edf`, `ci_low` and `ci_high`.
    ///
    /// # Errors
    /// As [`annotate_with`].
    pub(crate) fn annotate(&mut self, points: &mut [crate::CurvePoint]) -> Result<()> {
        let ms: Vec<usize> = points.iter().map(|p| p.m).collect();
        let ids: Vec<Option<i32>> = match self.alpha {
            Some(a) => vec![Some(a); ms.len()],
            None => self
                .ids
                .next(&ms)
                .into_iter()
                .map(|id| id.map(|i| i.alpha))
                .collect(),
        };
        let (kind, n, levels) = (self.kind, self.n, self.levels);
        // Points in parallel (each on its own; a dense grid has N/2 of them).
        use rayon::prelude::*;
        points
            .par_iter_mut()
            .zip(ids)
            .try_for_each(|(p, alpha)| -> Result<()> {
                p.alpha = alpha;
                p.edf = None;
                p.ci_low = None;
                p.ci_high = None;
                let Some(a) = alpha else { return Ok(()) };
                let Some(e) = edf(kind, a, p.m, n) else {
                    return Ok(());
                };
                let (lo, hi) = levels.bounds(p.deviation, e)?;
                p.edf = Some(e);
                p.ci_low = Some(lo);
                p.ci_high = Some(hi);
                Ok(())
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{cumsum, white};
    use crate::units::SeriesUnit;
    use crate::variance::{compute, Estimator};
    use crate::TauGrid;

    #[test]
    fn identifies_synthetic_power_laws() {
        let w = white(8192, 7);
        // White FM: white rate.
        let wfm = Series::from_rate(&w, 1.0, SeriesUnit::None).unwrap();
        // White PM: white phase.
        let mut xp = vec![0.0];
        xp.extend_from_slice(&w);
        let wpm = Series::from_phase(xp, 1.0, SeriesUnit::None).unwrap();
        // Random walk FM: integrated white rate.
        let rw = Series::from_rate(&cumsum(&w), 1.0, SeriesUnit::None).unwrap();
        for (s, want) in [(&wfm, 0), (&wpm, 2), (&rw, -2)] {
            for m in [1usize, 2, 4, 16, 64] {
                for input in [NoiseInput::Phase, NoiseInput::Frequency] {
                    let id = identify(s.phase(), 1.0, m, 2, input).unwrap();
                    assert_eq!(id.alpha, want, "m={m} {input:?} {id:?}");
                    assert_eq!(id.method, NoiseMethod::Acf);
                }
            }
        }
        // Short data (20 averages): B1, and R(n) for PM.
        let id = identify(wfm.phase(), 1.0, 400, 2, NoiseInput::Phase).unwrap();
        assert_eq!((id.alpha, id.method), (0, NoiseMethod::B1));
        let id = identify(wpm.phase(), 1.0, 400, 2, NoiseInput::Phase).unwrap();
        assert_eq!((id.alpha, id.method), (2, NoiseMethod::B1Rn));
        let id = identify(rw.phase(), 1.0, 400, 2, NoiseInput::Phase).unwrap();
        assert_eq!((id.alpha, id.method), (-2, NoiseMethod::B1));
        // Names.
        assert_eq!("mtotdev".parse::<EdfKind>().unwrap(), EdfKind::ModTotal);
        assert!("classical".parse::<EdfKind>().is_err());
        for e in crate::variance::ALL_ESTIMATORS {
            assert_eq!(e.edf_kind(), e.name().parse::<EdfKind>().ok(), "{e:?}");
        }
    }

    #[test]
    fn greenhall_agrees_with_simple_formulas_for_white_fm() {
        // SP 1065's simple overlapping-ADEV edf is an approximation of the same
        // quantity: they agree to some per cent for white and random-walk FM once m > 1
        // (at m = 1 the simple white-FM factor 4m^2/(4m^2 + 5) is crude: 666 vs 782).
        for &(n, m) in &[(1001usize, 4usize), (1001, 16), (10001, 100)] {
            for alpha in [0, -2] {
                let g = edf_greenhall(alpha, 2, m, false, true, n).unwrap();
                let s = total::edf_oavar_simple(alpha, n, m).unwrap();
                assert!(
                    ((g - s) / s).abs() < 0.15,
                    "alpha={alpha} n={n} m={m}: {g} vs {s}"
                );
            }
        }
    }

    #[test]
    fn bounds_and_errors() {
        let (lo, hi) = chi2_bounds(2.0, 1e6, 0.683).unwrap();
        // Large edf: +-1 sigma of sqrt(chi2/edf) is about 1/sqrt(2 edf).
        let half = 1.0 / (2.0e6f64).sqrt();
        assert!((lo / 2.0 - (1.0 - half)).abs() < 1e-5, "{lo}");
        assert!((hi / 2.0 - (1.0 + half)).abs() < 1e-5, "{hi}");
        assert!(chi2_bounds(1.0, 10.0, 1.0).is_err());
        assert!(chi2_bounds(1.0, 10.0, 0.0).is_err());
        assert!(chi2_bounds(1.0, 0.0, 0.683).is_err());
        assert!(chi2_bounds(1.0, f64::NAN, 0.683).is_err());
        // Below one degree of freedom the interval still holds the estimate.
        for edf in [0.01, 0.1, 0.3, 0.6, 1.0] {
            for c in [0.5, 0.683, 0.95] {
                let (lo, hi) = chi2_bounds(2.0, edf, c).unwrap();
                assert!(lo <= 2.0 && 2.0 <= hi, "edf {edf} c {c}: {lo} .. {hi}");
            }
        }
        // Wider at higher confidence.
        let (l95, h95) = chi2_bounds(1.0, 10.0, 0.95).unwrap();
        let (l68, h68) = chi2_bounds(1.0, 10.0, 0.683).unwrap();
        assert!(l95 < l68 && h95 > h68);
    }

    /// Intervals below one degree of freedom, from the quantiles of
    /// `kernels::tests::tiny_chi2_quantiles_match_mpmath`.
    #[test]
    fn tiny_edf_bounds() {
        // A quantile below the smallest normal double: the upper bound is infinite.
        let (lo, hi) = chi2_bounds(1.0, 0.001, 0.683).unwrap();
        assert!(hi.is_infinite() && lo > 0.0 && lo.is_finite(), "{lo} {hi}");
        // The whole interval at edf = 0.1 (c = 0.683): sqrt(edf / q).
        let (lo, hi) = chi2_bounds(1.0, 0.1, 0.683).unwrap();
        assert!(
            (hi - (0.1f64 / 1.170_502_923e-16).sqrt()).abs() < 1e-7 * hi,
            "{hi}"
        );
        // chi-squared alone gives sqrt(0.1 / 0.0377) = 1.63 as the lower bound, above the
        // estimate itself: widened to the estimate.
        assert!((0.1f64 / 0.037_725_713_08).sqrt() > 1.6);
        assert_eq!(lo, 1.0, "{lo}");
    }

    #[test]
    fn theo1_and_total_edf_are_sane() {
        for alpha in -2..=2 {
            let mut prev = f64::INFINITY;
            for m in [10usize, 20, 40, 100, 200, 400] {
                let e = edf(EdfKind::Theo1, alpha, m, 1000).unwrap();
                assert!(e > 0.0 && e.is_finite(), "alpha={alpha} m={m}: {e}");
                if alpha <= 0 {
                    assert!(e < prev, "alpha={alpha} m={m}: {e} >= {prev}");
                }
                prev = e;
            }
        }
        for kind in [EdfKind::Total, EdfKind::ModTotal, EdfKind::TimeTotal] {
            for alpha in -2..=2 {
                assert!(edf(kind, alpha, 8, 1000).unwrap() > 1.0, "{kind:?} {alpha}");
            }
        }
        for alpha in -4..=2 {
            assert!(edf(EdfKind::HadamardTotal, alpha, 8, 1000).unwrap() > 1.0);
            assert!(edf(EdfKind::Hadamard { overlapping: true }, alpha, 8, 1000).is_some());
        }
        // The Allan family does not converge for alpha < -2.
        assert!(edf(EdfKind::Allan { overlapping: true }, -3, 8, 1000).is_none());
    }

    #[test]
    fn annotate_fills_points() {
        let w = white(4096, 3);
        let s = Series::from_rate(&w, 0.5, SeriesUnit::None).unwrap();
        let mut c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
        annotate(&mut c, &s, EdfKind::Allan { overlapping: true }, 0.683).unwrap();
        for p in &c.points {
            let (lo, hi, e) = (p.ci_low.unwrap(), p.ci_high.unwrap(), p.edf.unwrap());
            assert!(lo < p.deviation && p.deviation < hi, "{p:?}");
            assert!(e > 0.0);
            assert!(p.alpha.is_some());
        }
        // Early points of white FM are identified as white FM.
        assert!(c.points[..6].iter().all(|p| p.alpha == Some(0)));
        // A fixed alpha is used as given.
        let opts = AnnotateOptions {
            alpha: Some(-1),
            ..AnnotateOptions::default()
        };
        annotate_with(&mut c, &s, EdfKind::Allan { overlapping: true }, &opts).unwrap();
        assert!(c.points.iter().all(|p| p.alpha == Some(-1)));
        // Bad confidence.
        assert!(annotate(&mut c, &s, EdfKind::Modified, 1.5).is_err());
    }

    #[test]
    fn gaps_need_an_explicit_alpha() {
        let mut b = crate::PhaseBuilder::new(1.0, 100);
        for (k, v) in white(100, 1).into_iter().enumerate() {
            if k == 50 {
                b.push_missing();
            } else {
                b.push_rate(v);
            }
        }
        let s = b.finish(SeriesUnit::None).unwrap();
        let mut c = Curve {
            estimator: Estimator::Oavar,
            tau0_s: 1.0,
            n_samples: s.n_samples(),
            unit: SeriesUnit::None,
            points: vec![],
        };
        let k = EdfKind::Allan { overlapping: true };
        assert!(annotate(&mut c, &s, k, 0.683).is_err());
        let opts = AnnotateOptions {
            alpha: Some(0),
            ..AnnotateOptions::default()
        };
        assert!(annotate_with(&mut c, &s, k, &opts).is_ok());
    }
}
