//! Stationarity of a record (docs/davar.md): the dynamic Allan deviation, a test of
//! whether the record's segments share one Allan curve, and a warm-up detector.
//!
//! **Dynamic Allan variance** (Galleani & Tavella, "The dynamic Allan variance", IEEE
//! Trans. UFFC 56(3), 450-464, 2009, eq. 5): the overlapping Allan variance of the
//! samples in a window of `T_w` seconds centred at `t`, as a surface over `(t, tau)`.
//! Here the window slides by a step of whole samples and tau runs over the octave
//! factors `m <= window / 8` (the fit's default longest tau, [`crate::model`]). A
//! stationary record gives a surface flat in `t` within its chi-squared scatter.
//!
//! **The test.** The sliding windows overlap, so their values are not independent; the
//! test cuts the record into `K` disjoint segments of equal length instead. At each
//! factor `m`, segment `k`'s OAVAR `v_k` is approximately `sigma^2 chi^2(nu_k) / nu_k`
//! with `nu_k` the Greenhall–Riley edf ([`crate::confidence::edf`], noise type identified
//! on the whole tested span by [`crate::confidence::noise_id::identify_curve`]), so
//! whether the `v_k` share one `sigma^2` is Bartlett's test of homogeneity of variances
//! (Bartlett, Proc. R. Soc. A 160, 268-282, 1937; Snedecor & Cochran, *Statistical
//! Methods*, 8th ed., §13.11):
//!
//! `T = [nu ln(s^2) - sum nu_k ln v_k] / C`, `s^2 = sum nu_k v_k / nu`, `nu = sum nu_k`,
//! `C = 1 + (sum 1/nu_k - 1/nu) / (3 (K - 1))`, `T ~ chi^2(K - 1)`.
//!
//! The record is judged stationary when no factor's p-value falls below
//! `level / (number of factors)` (Bonferroni: were each factor's chi-squared model exact,
//! the false-alarm rate of the whole test would be at most `level`; measured in
//! docs/davar.md, it is above it on a simulated record with flicker: 12 % at 5 %).
//!
//! **Warm-up.** A warm-up is a drift at the start (IEEE Std 952-1997 §10 asks for a
//! stated warm-up before the record). The detector tries starts `s = j * N / 100`,
//! `j = 0, 1, ...`, up to [`DavarOptions::max_warmup_fraction`] of the record, and reports
//! the first whose remainder passes the test; `s = 0` passing means stationary, so the
//! detector's false alarms are the test's. It then says how much dropping the warm-up
//! moves each fitted term of eq. 1.

use crate::confidence::noise_id::{identify_curve, NoiseInput};
use crate::confidence::{edf, EdfKind};
use crate::error::{Error, Param, Result};
use crate::model::{FitOptions, Term};
use crate::series::Series;
use crate::tau::TauGrid;
use crate::variance::{compute, Estimator};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Default number of disjoint segments of the test.
pub const DEFAULT_SEGMENTS: usize = 4;
/// Default level of the test (its false-alarm rate on a stationary record).
pub const DEFAULT_LEVEL: f64 = 0.05;
/// Default window of the dynamic Allan deviation, as a fraction of the record.
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.25;
/// Candidate starts of the warm-up detector per record (its resolution is `N / 100`).
pub const WARMUP_CANDIDATES_PER_RECORD: usize = 100;
/// Fewest samples in a test segment (the longest factor is `segment / 8`, at least 4).
pub const MIN_SEGMENT_SAMPLES: usize = 32;

/// How to compute the dynamic Allan deviation and the test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DavarOptions {
    /// Window length in samples (default: a quarter of the record).
    pub window_samples: Option<usize>,
    /// Step between windows in samples (default: a quarter of the window).
    pub step_samples: Option<usize>,
    /// Disjoint segments of the test (at least 2).
    pub segments: usize,
    /// Level of the test.
    pub level: f64,
    /// Longest warm-up the detector looks for, as a fraction of the record.
    pub max_warmup_fraction: f64,
}

impl Default for DavarOptions {
    fn default() -> Self {
        DavarOptions {
            window_samples: None,
            step_samples: None,
            segments: DEFAULT_SEGMENTS,
            level: DEFAULT_LEVEL,
            max_warmup_fraction: 0.5,
        }
    }
}

/// One window of the dynamic Allan deviation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DavarWindow {
    /// Start of the window, s from the record's start.
    pub start_s: f64,
    /// Centre of the window, s (the `t` of Galleani & Tavella).
    pub centre_s: f64,
    /// The Allan deviation at each tau of [`Davar::tau_s`], in the rate unit.
    pub adev: Vec<f64>,
}

/// The test at one tau.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TauTest {
    /// Averaging time, s.
    pub tau_s: f64,
    /// Bartlett's statistic.
    pub statistic: f64,
    /// Its degrees of freedom, `K - 1`.
    pub dof: usize,
    /// Its p-value.
    pub p_value: f64,
    /// The segment whose deviation is farthest from the pooled one (0-based).
    pub worst_segment: usize,
    /// That segment's start, s from the record's start.
    pub worst_segment_start_s: f64,
}

/// Bartlett's test across disjoint segments of a span of the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentTest {
    /// Start of the tested span, s.
    pub start_s: f64,
    /// Number of segments.
    pub segments: usize,
    /// The test at each tau with an edf.
    pub taus: Vec<TauTest>,
    /// Level of the whole test.
    pub level: f64,
    /// True when no tau rejects at `level / taus.len()`.
    pub stationary: bool,
}

impl SegmentTest {
    /// The tau with the smallest p-value (where the record changes most).
    pub fn worst(&self) -> Option<&TauTest> {
        self.taus
            .iter()
            .min_by(|a, b| a.p_value.total_cmp(&b.p_value))
    }
}

/// How dropping the warm-up moves one term of eq. 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TermShift {
    /// The term.
    pub term: Term,
    /// Its IEEE value on the whole record.
    pub whole: Option<f64>,
    /// Its IEEE value after the warm-up.
    pub after_warmup: Option<f64>,
}

/// The stationarity verdict (`davar --json`, and `fit --json`'s `stationarity`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stationarity {
    /// True when the whole record passes the test.
    pub stationary: bool,
    /// End of the warm-up, s: the first start whose remainder passes; `None` when the
    /// record is stationary, or when no start up to the longest warm-up looked for makes
    /// it so (then `stationary` is false and `warmup_found` false).
    pub warmup_end_s: Option<f64>,
    /// Whether a warm-up end was found (false for a stationary record).
    pub warmup_found: bool,
    /// Where the whole record changes most: the tau, s.
    pub change_tau_s: Option<f64>,
    /// And the start of the segment that differs most, s.
    pub change_time_s: Option<f64>,
    /// The test on the whole record.
    pub test: SegmentTest,
}

/// The dynamic Allan deviation with the test and the warm-up detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Davar {
    /// Sample interval, s.
    pub tau0_s: f64,
    /// Window length, s.
    pub window_s: f64,
    /// Step, s.
    pub step_s: f64,
    /// Taus of the surface, s.
    pub tau_s: Vec<f64>,
    /// The windows, in time order.
    pub windows: Vec<DavarWindow>,
    /// The verdict.
    pub stationarity: Stationarity,
    /// How dropping the warm-up moves each fitted term (empty without a warm-up, or
    /// when a fit fails on either span).
    pub term_shifts: Vec<TermShift>,
}

fn octave_factors(n: usize) -> Vec<usize> {
    let top = (n / crate::model::DEFAULT_MAX_M_FRACTION).max(1);
    std::iter::successors(Some(1usize), |m| m.checked_mul(2))
        .take_while(|&m| m <= top && 2 * m <= n)
        .collect()
}

fn check(series: &Series, o: &DavarOptions) -> Result<()> {
    if series.n_missing() > 0 {
        return Err(Error::invalid(
            Param::Data,
            format!("{} missing samples", series.n_missing()),
            "the dynamic Allan deviation and its test need a record without gaps",
        ));
    }
    if o.segments < 2 {
        return Err(Error::invalid(
            Param::Named("segments"),
            o.segments,
            "the test needs at least 2 segments",
        ));
    }
    if !(o.level.is_finite() && o.level > 0.0 && o.level < 1.0) {
        return Err(Error::invalid(
            Param::Named("level"),
            o.level,
            "the level must be between 0 and 1 (0.05)",
        ));
    }
    if !(o.max_warmup_fraction.is_finite() && (0.0..1.0).contains(&o.max_warmup_fraction)) {
        return Err(Error::invalid(
            Param::Named("max_warmup_fraction"),
            o.max_warmup_fraction,
            "must be in [0, 1)",
        ));
    }
    let need = o.segments * MIN_SEGMENT_SAMPLES;
    if series.n_samples() < need {
        return Err(Error::TooFewSamples {
            what: format!("the stationarity test with {} segments", o.segments),
            needed: need as u64,
            have: series.n_samples() as u64,
        });
    }
    Ok(())
}

/// Bartlett's test of `v_k` (variances) with `nu_k` degrees of freedom: the statistic
/// and its p-value from chi-squared with `K - 1` dof.
pub fn bartlett(v: &[f64], nu: &[f64]) -> Option<(f64, f64)> {
    let k = v.len();
    if k < 2 || nu.len() != k || v.iter().any(|&x| !(x > 0.0 && x.is_finite())) {
        return None;
    }
    let nu_t: f64 = nu.iter().sum();
    let pooled = v.iter().zip(nu).map(|(v, n)| v * n).sum::<f64>() / nu_t;
    let num = nu_t * pooled.ln() - v.iter().zip(nu).map(|(v, n)| n * v.ln()).sum::<f64>();
    let c = 1.0 + (nu.iter().map(|n| 1.0 / n).sum::<f64>() - 1.0 / nu_t) / (3.0 * (k - 1) as f64);
    let t = (num / c).max(0.0);
    let p = ChiSquared::new((k - 1) as f64).ok()?.sf(t);
    Some((t, p))
}

/// The test on the span of `series` from sample `start` to the end, cut into
/// `segments` disjoint pieces.
///
/// # Errors
/// [`Error::TooFewSamples`] when a segment would be shorter than
/// [`MIN_SEGMENT_SAMPLES`].
pub fn segment_test(
    series: &Series,
    start: usize,
    segments: usize,
    level: f64,
) -> Result<SegmentTest> {
    segment_test_where(series, start, segments, level, &|_| true)
}

/// [`segment_test`] at the factors whose tau (s) `testable` accepts.
fn segment_test_where(
    series: &Series,
    start: usize,
    segments: usize,
    level: f64,
    testable: &dyn Fn(f64) -> bool,
) -> Result<SegmentTest> {
    let x = &series.phase()[start..];
    let n = x.len() - 1;
    let len = n / segments;
    if len < MIN_SEGMENT_SAMPLES {
        return Err(Error::TooFewSamples {
            what: "a segment of the stationarity test".into(),
            needed: (MIN_SEGMENT_SAMPLES * segments) as u64,
            have: n as u64,
        });
    }
    let tau0 = series.tau0_s();
    let ms: Vec<usize> = octave_factors(len)
        .into_iter()
        .filter(|&m| testable(m as f64 * tau0))
        .collect();
    // One noise type per factor for every segment: identified on the whole span, so that
    // the segments' edf differ only by what they are, not by an identification's scatter.
    let ids = identify_curve(
        x,
        tau0,
        &ms,
        EdfKind::Allan { overlapping: true }.d_max(),
        NoiseInput::Phase,
    );
    let per_seg: Vec<Vec<Option<(f64, usize)>>> = (0..segments)
        .map(|k| crate::variance::allan::oavar_fused(&x[k * len..=(k + 1) * len], tau0, &ms))
        .collect();
    let kind = EdfKind::Allan { overlapping: true };
    let mut taus = Vec::new();
    for (j, &m) in ms.iter().enumerate() {
        let Some(id) = ids[j] else { continue };
        let Some(nu) = edf(kind, id.alpha, m, len) else {
            continue;
        };
        let v: Option<Vec<f64>> = per_seg.iter().map(|s| s[j].map(|(v, _)| v)).collect();
        let Some(v) = v else { continue };
        let nus = vec![nu; segments];
        let Some((t, p)) = bartlett(&v, &nus) else {
            continue;
        };
        // The segment farthest from the mean of the others (leave one out): against the
        // mean of all, one high segment would pull the mean up and make the ordinary
        // segments look the farthest.
        let total = v.iter().sum::<f64>();
        let score = |k: usize| (v[k] * (segments - 1) as f64 / (total - v[k])).ln().abs();
        let worst = (0..segments)
            .max_by(|&a, &b| score(a).total_cmp(&score(b)))
            .unwrap_or(0);
        taus.push(TauTest {
            tau_s: m as f64 * tau0,
            statistic: t,
            dof: segments - 1,
            p_value: p,
            worst_segment: worst,
            worst_segment_start_s: (start + worst * len) as f64 * tau0,
        });
    }
    let threshold = level / taus.len().max(1) as f64;
    let stationary = taus.iter().all(|t| t.p_value >= threshold);
    Ok(SegmentTest {
        start_s: start as f64 * tau0,
        segments,
        taus,
        level,
        stationary,
    })
}

/// The stationarity verdict of a record: the test on the whole record, then the
/// warm-up detector (see the module docs).
///
/// # Errors
/// As [`davar`] for the options; a record with gaps is refused.
pub fn stationarity(series: &Series, o: &DavarOptions) -> Result<Stationarity> {
    stationarity_where(series, o, &|_| true)
}

/// [`stationarity`] tested at the taus (s) `testable` accepts: the fit's check tests
/// only where its model is power-law noise ([`power_law_taus`]).
///
/// # Errors
/// As [`stationarity`].
pub fn stationarity_where(
    series: &Series,
    o: &DavarOptions,
    testable: &dyn Fn(f64) -> bool,
) -> Result<Stationarity> {
    check(series, o)?;
    let whole = segment_test_where(series, 0, o.segments, o.level, testable)?;
    let worst = whole.worst().copied();
    let mut v = Stationarity {
        stationary: whole.stationary,
        warmup_end_s: None,
        warmup_found: false,
        change_tau_s: worst.filter(|_| !whole.stationary).map(|w| w.tau_s),
        change_time_s: worst
            .filter(|_| !whole.stationary)
            .map(|w| w.worst_segment_start_s),
        test: whole,
    };
    if v.stationary {
        return Ok(v);
    }
    let n = series.n_samples();
    let step = (n / WARMUP_CANDIDATES_PER_RECORD).max(1);
    let last = (n as f64 * o.max_warmup_fraction) as usize;
    let mut s = step;
    while s <= last && (n - s) / o.segments >= MIN_SEGMENT_SAMPLES {
        if segment_test_where(series, s, o.segments, o.level, testable)?.stationary {
            v.warmup_end_s = Some(s as f64 * series.tau0_s());
            v.warmup_found = true;
            break;
        }
        s += step;
    }
    Ok(v)
}

/// The share of a model's Allan variance that may come from a term that is not power-law
/// noise where the test still uses the power-law edf.
pub const NON_POWER_LAW_SHARE: f64 = 0.1;

/// Whether the test's chi-squared model holds at `tau_s` for a record of `model`: the
/// Greenhall–Riley edf is that of power-law noise, so a tau where a sinusoid, or a Markov
/// term within a decade of its correlation time (outside that it is white or random-walk
/// noise, both power laws), carries more than [`NON_POWER_LAW_SHARE`] of the model's Allan
/// variance is not tested. A sensor's filter (a Markov term of a few ms) and a
/// temperature-control cycle made a stationary simulated record fail the test in 3 of 3
/// records without this (docs/davar.md).
pub fn power_law_taus(model: &crate::model::NoiseModel, tau_s: f64) -> bool {
    let total = model.avar(tau_s);
    if !(total.is_finite() && total > 0.0) {
        return true;
    }
    let sines: f64 = model.sinusoids.iter().map(|s| s.avar(tau_s)).sum();
    let markov: f64 = model
        .markov
        .iter()
        .filter(|m| tau_s > m.t_c_s / 10.0 && tau_s < 10.0 * m.t_c_s)
        .map(|m| m.avar(tau_s))
        .sum();
    sines + markov <= NON_POWER_LAW_SHARE * total
}

/// The IEEE terms of eq. 1 fitted on the span from sample `start` on.
fn fitted_terms(series: &Series, start: usize) -> Option<[Option<f64>; 5]> {
    let sub = Series::from_phase(
        series.phase()[start..].to_vec(),
        series.tau0_s(),
        series.unit(),
    )
    .ok()?;
    let mut c = compute(&sub, Estimator::Oavar, &TauGrid::Octave).ok()?;
    crate::confidence::annotate(
        &mut c,
        &sub,
        EdfKind::Allan { overlapping: true },
        crate::confidence::DEFAULT_CONFIDENCE,
    )
    .ok()?;
    // The analytic errors: the shift is what is asked for, not a bootstrap's errors.
    let o = FitOptions {
        uncertainty: crate::model::UncertaintyMethod::Analytic,
        ..FitOptions::default()
    };
    let f = crate::fit::fit(&c, &o).ok()?;
    let t = f.terms;
    Some(Term::ALL.map(|term| t.get(term).value))
}

/// A window or step given in seconds as whole samples of `tau0_s` (at least one): what
/// [`DavarOptions::window_samples`] and [`DavarOptions::step_samples`] take. `param`
/// names the value in the caller's words (a flag, a keyword).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `param` for a value not positive and finite.
pub fn samples_of_seconds(
    param: Param,
    seconds: Option<f64>,
    tau0_s: f64,
) -> Result<Option<usize>> {
    match seconds {
        None => Ok(None),
        Some(t) if t.is_finite() && t > 0.0 => Ok(Some(((t / tau0_s).round() as usize).max(1))),
        Some(t) => Err(Error::invalid(
            param,
            t,
            "must be a positive number of seconds",
        )),
    }
}

/// The dynamic Allan deviation of `series` with the test and the warm-up detector.
///
/// # Errors
/// [`Error::InvalidParameter`] for a record with gaps, fewer than 2 segments, a level
/// outside (0, 1), a window shorter than 16 samples or longer than the record, or a zero
/// step; [`Error::TooFewSamples`] for a record too short for the test.
pub fn davar(series: &Series, o: &DavarOptions) -> Result<Davar> {
    check(series, o)?;
    let n = series.n_samples();
    let tau0 = series.tau0_s();
    let w = o
        .window_samples
        .unwrap_or(((n as f64) * DEFAULT_WINDOW_FRACTION) as usize);
    if w < 16 || w > n {
        return Err(Error::invalid(
            Param::Named("window"),
            w as f64 * tau0,
            &format!("the window must hold 16 to {n} samples"),
        ));
    }
    let step = o.step_samples.unwrap_or((w / 4).max(1));
    if step == 0 {
        return Err(Error::invalid(
            Param::Named("step"),
            0,
            "the step must be at least one sample",
        ));
    }
    let ms = octave_factors(w);
    let x = series.phase();
    let mut windows = Vec::new();
    let mut s = 0;
    while s + w <= n {
        let v = crate::variance::allan::oavar_fused(&x[s..=s + w], tau0, &ms);
        windows.push(DavarWindow {
            start_s: s as f64 * tau0,
            centre_s: (s as f64 + w as f64 / 2.0) * tau0,
            adev: v
                .iter()
                .map(|p| p.map_or(f64::NAN, |(v, _)| v.sqrt()))
                .collect(),
        });
        s += step;
    }
    let st = stationarity(series, o)?;
    let mut term_shifts = Vec::new();
    if let Some(end) = st.warmup_end_s {
        let start = (end / tau0).round() as usize;
        if let (Some(a), Some(b)) = (fitted_terms(series, 0), fitted_terms(series, start)) {
            for term in Term::ALL {
                let (whole, after) = (a[term.index()], b[term.index()]);
                if whole.is_some() || after.is_some() {
                    term_shifts.push(TermShift {
                        term,
                        whole,
                        after_warmup: after,
                    });
                }
            }
        }
    }
    Ok(Davar {
        tau0_s: tau0,
        window_s: w as f64 * tau0,
        step_s: step as f64 * tau0,
        tau_s: ms.iter().map(|&m| m as f64 * tau0).collect(),
        windows,
        stationarity: st,
        term_shifts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{GyroParams, OutputKind, Simulator, WhiteRate};
    use crate::units::SeriesUnit;

    /// Bartlett's statistic by hand for three variances with 10 dof each.
    #[test]
    fn bartlett_by_hand() {
        let v = [1.0, 2.0, 4.0];
        let nu = [10.0; 3];
        let (t, p) = bartlett(&v, &nu).unwrap();
        let s2 = 7.0 / 3.0;
        let num = 30.0 * f64::ln(s2) - 10.0 * (0.0 + 2f64.ln() + 4f64.ln());
        let c = 1.0 + (0.3 - 1.0 / 30.0) / 6.0;
        assert!((t - num / c).abs() < 1e-12);
        assert!(
            (p - (-t / 2.0).exp()).abs() < 1e-12,
            "chi2(2) sf = exp(-t/2)"
        );
        // Equal variances: statistic 0, p = 1.
        let (t, p) = bartlett(&[3.0; 4], &[5.0; 4]).unwrap();
        assert!(t.abs() < 1e-12 && (p - 1.0).abs() < 1e-12);
    }

    pub(crate) fn sim(n: u64, seed: u64) -> Vec<f64> {
        let p = GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 0.01,
            },
            bias_instability_deg_per_h: 0.005,
            resolution: 64,
            tau0_s: 1.0,
            n_samples: n,
            seed,
            ..GyroParams::default()
        };
        let s = Simulator::new(&p)
            .unwrap()
            .into_series(OutputKind::Rate)
            .unwrap();
        s.rates().collect()
    }

    /// A warm-up transient `A exp(-t/T)` on a stationary record: its end is found within
    /// 10 % of the transient's length `L = T ln(A / sigma_y(tau0))`, the time the drift
    /// takes to fall to the rate's sample-to-sample noise (docs/davar.md; on a longer
    /// record the test sees a smaller residual drift and the end found moves later).
    #[test]
    fn finds_a_warmup_transient() {
        let n = 1 << 15;
        let base = sim(n, 7);
        let flat = Series::from_rate(&base, 1.0, SeriesUnit::DegPerHour).unwrap();
        let st = stationarity(&flat, &DavarOptions::default()).unwrap();
        assert!(st.stationary, "{st:?}");
        assert_eq!(st.warmup_end_s, None);
        let (s, len) = warmed(&base, &flat, 600.0);
        let d = davar(&s, &DavarOptions::default()).unwrap();
        assert!(!d.stationarity.stationary);
        let end = d.stationarity.warmup_end_s.expect("a warm-up is found");
        assert!(
            (end - len).abs() <= 0.1 * len,
            "end {end} s, length {len} s"
        );
        assert!(!d.term_shifts.is_empty());
        // The change is in the first segment, where the transient is.
        assert_eq!(
            d.stationarity.change_time_s,
            Some(0.0),
            "{:?}",
            d.stationarity
        );
        assert_eq!(d.windows[0].adev.len(), d.tau_s.len());
    }

    fn adev_at(s: &Series, m: usize) -> f64 {
        crate::variance::allan::oavar(s.phase(), s.tau0_s(), m)
            .unwrap()
            .0
            .sqrt()
    }

    #[test]
    fn refuses_bad_options() {
        let s = Series::from_rate(&sim(1000, 1), 1.0, SeriesUnit::DegPerHour).unwrap();
        let bad = |o: DavarOptions| davar(&s, &o).unwrap_err().to_string();
        assert!(bad(DavarOptions {
            segments: 1,
            ..Default::default()
        })
        .contains("segments"));
        assert!(bad(DavarOptions {
            level: 0.0,
            ..Default::default()
        })
        .contains("level"));
        assert!(bad(DavarOptions {
            window_samples: Some(5),
            ..Default::default()
        })
        .contains("window"));
        let short = Series::from_rate(&[1.0; 20], 1.0, SeriesUnit::DegPerHour).unwrap();
        assert!(davar(&short, &DavarOptions::default()).is_err());
    }

    /// `base` (whose series is `flat`) with the warm-up `a exp(-t / t_c)`, `a` 2000 times
    /// the deviation at `t_c`, and the warm-up's length `t_c ln(a / sigma0)`: the time
    /// the drift takes to fall to the one-sample deviation.
    fn warmed(base: &[f64], flat: &Series, t_c: f64) -> (Series, f64) {
        let a = 2000.0 * adev_at(flat, t_c as usize);
        let len = t_c * (a / adev_at(flat, 1)).ln();
        let y: Vec<f64> = base
            .iter()
            .enumerate()
            .map(|(k, y)| y + a * (-(k as f64) / t_c).exp())
            .collect();
        (
            Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap(),
            len,
        )
    }

    /// The seeds of a study: `DAVAR_STUDY_RUNS`, else `default`.
    fn study_runs(default: u64) -> u64 {
        std::env::var("DAVAR_STUDY_RUNS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    }

    /// The warm-up detector's end against the transient's length, over seeds: the
    /// exponential drift `a exp(-t / T_c)` of `finds_a_warmup_transient`, its length the
    /// time it takes to fall to the white noise's one-sample deviation. Prints the
    /// ratio's median, quartiles and the share within 10 % and 25 %; run with
    /// `cargo test -p gyronoise --release --lib davar::tests::warmup_accuracy -- --ignored --nocapture`
    /// (`DAVAR_STUDY_RUNS` seeds, default 100).
    #[test]
    #[ignore]
    fn warmup_accuracy() {
        let runs = study_runs(100);
        let n = 1 << 15;
        let t_c = 600.0;
        let mut ratios = Vec::new();
        let mut missed = 0;
        for seed in 0..runs {
            let base = sim(n, 5000 + seed);
            let flat = Series::from_rate(&base, 1.0, SeriesUnit::DegPerHour).unwrap();
            let (s, len) = warmed(&base, &flat, t_c);
            let st = stationarity(&s, &DavarOptions::default()).unwrap();
            match st.warmup_end_s.filter(|_| !st.stationary) {
                Some(end) => ratios.push(end / len),
                None => missed += 1,
            }
        }
        ratios.sort_by(f64::total_cmp);
        let q = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
        let within = |r: f64| ratios.iter().filter(|x| (*x - 1.0).abs() <= r).count();
        println!(
            "warm-up end / length over {runs} seeds: median {:.3}, quartiles {:.3} .. {:.3}; \
             within 10 %: {}, within 25 %: {}, not found: {missed}",
            q(0.5),
            q(0.25),
            q(0.75),
            within(0.1),
            within(0.25)
        );
    }

    /// False alarms on stationary simulations: at most the test's level (Bonferroni makes
    /// it conservative). 400 seeds by default (`DAVAR_STUDY_RUNS` sets another count:
    /// 400 tell a 5 % rate from a 10 % one by 4 standard errors); run with
    /// `cargo test -p gyronoise --release --lib davar::tests::false_alarms -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn false_alarms() {
        let runs = study_runs(400);
        let mut alarms = 0;
        for seed in 0..runs {
            let s =
                Series::from_rate(&sim(1 << 15, 1000 + seed), 1.0, SeriesUnit::DegPerHour).unwrap();
            let st = stationarity(&s, &DavarOptions::default()).unwrap();
            if !st.stationary {
                alarms += 1;
                // Which taus rejected, and how strongly.
                let thr = st.test.level / st.test.taus.len() as f64;
                let bad: Vec<String> = st
                    .test
                    .taus
                    .iter()
                    .filter(|t| t.p_value < thr)
                    .map(|t| format!("tau {} s: p {:.1e}", t.tau_s, t.p_value))
                    .collect();
                println!("seed {seed}: {bad:?}");
            }
        }
        println!("false alarms: {alarms} of {runs} at level {DEFAULT_LEVEL}");
        // At most the level, with three binomial standard errors of room.
        let p = DEFAULT_LEVEL;
        let bound = runs as f64 * p + 3.0 * (runs as f64 * p * (1.0 - p)).sqrt();
        assert!(f64::from(alarms) <= bound, "{alarms} > {bound}");
    }
}

#[cfg(test)]
mod cost {
    use super::*;
    use crate::units::SeriesUnit;

    /// The cost of the verdict a fit carries against the fit's own, on 1e6 samples:
    /// `cargo test -p gyronoise --release --lib davar::cost -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn verdict_against_fit() {
        let base = super::tests::sim(1_000_000, 11);
        for (name, amp) in [("stationary", 0.0), ("warm-up", 50.0)] {
            let y: Vec<f64> = base
                .iter()
                .enumerate()
                .map(|(k, y)| y + amp * (-(k as f64) / 6000.0).exp())
                .collect();
            let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
            let t = std::time::Instant::now();
            let st = stationarity(&s, &DavarOptions::default()).unwrap();
            let t_st = t.elapsed().as_secs_f64();
            for u in [
                crate::model::UncertaintyMethod::Analytic,
                crate::model::UncertaintyMethod::default(),
            ] {
                let t = std::time::Instant::now();
                let mut c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
                crate::confidence::annotate(&mut c, &s, EdfKind::Allan { overlapping: true }, 0.95)
                    .unwrap();
                let _ = crate::fit::fit(
                    &c,
                    &FitOptions {
                        uncertainty: u,
                        ..FitOptions::default()
                    },
                );
                println!("{name}: stationarity {t_st:.3} s (stationary {}, warm-up end {:?}); curve + fit ({u:?}) {:.3} s", st.stationary, st.warmup_end_s, t.elapsed().as_secs_f64());
            }
        }
    }
}
