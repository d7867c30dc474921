//! Datasheet readings beside the fit: the model-free slope method of IEEE Std 952-1997
//! Annex C (C.1, Fig. C.10), which datasheets, MATLAB's allanvar example and the ROS tools
//! quote (docs/fit.md, "Datasheet readings").
//!
//! - **N** from the -1/2 line: the region of the curve where the local slope of
//!   `ln sigma` against `ln tau` agrees with -1/2 within its scatter; on it
//!   `sigma(tau) = N / sqrt(tau)`, so `N = sigma(1 s)` read on the line (in deg/h sqrt(s);
//!   `/ 60` for deg/sqrt(h)).
//! - **K** from the +1/2 line: likewise, `sigma(tau) = K sqrt(tau / 3)`, `K = sigma(3 s)` on
//!   the line (in deg/h/sqrt(s); `x 60` for deg/h/sqrt(h)).
//! - **B** = min sigma / sqrt(2 ln 2 / pi) = min sigma / 0.664, with the tau of the minimum
//!   and its chi-squared interval.
//!
//! Every reading has a 95 % interval. Where the curve does not show its line or floor, the
//! reading is an upper bound only: every noise process adds a non-negative Allan
//! variance, so at every tau `sigma^2 >= N^2 / tau`, `>= (0.664 B)^2`, `>= K^2 tau / 3`,
//! and each point's one-sided 95 % chi-squared upper bound bounds the term; the smallest
//! such bound over the points is reported (the point where the term would dominate).

use crate::model::{point_edf, Term};
use crate::variance::Curve;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Confidence level of the readings' intervals and bounds.
pub const READING_CONFIDENCE: f64 = 0.95;
/// `sqrt(2 ln 2 / pi)`: the Allan deviation of flicker rate noise over its B (IEEE Std
/// 952-1997 Table C.1).
pub const FLICKER_FLOOR: f64 = 0.664_282_626_430_812_7;
/// A local slope agrees with the line's when within this many of its standard errors
/// (two-sided 95 %).
const SLOPE_Z: f64 = crate::model::RESOLVED_Z;
/// A line is read on at least this many points (two octaves on the octave grid): one
/// local slope alone cannot tell a line from the bend between two others.
pub const MIN_LINE_POINTS: usize = 3;
const S_PER_H: f64 = 3600.0;

/// Why a reading is, or is not, resolved (one lowercase word in JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ReadingVerdict {
    /// The line or floor is on the curve: the value is read there.
    Resolved,
    /// No stretch of at least [`MIN_LINE_POINTS`] points has the line's slope: an upper
    /// bound only.
    Bound,
    /// The curve is still falling where it ends (its minimum at the last point, or
    /// reached at the white noise's -1/2 slope): the minimum is an upper bound on B.
    Falling,
}

impl ReadingVerdict {
    /// The word in JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            ReadingVerdict::Resolved => "resolved",
            ReadingVerdict::Bound => "bound",
            ReadingVerdict::Falling => "falling",
        }
    }
}

/// One reading, in the IEEE unit of the term (`Term::ieee_unit`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    /// The reading; `None` where the curve does not show it.
    pub value: Option<f64>,
    /// Lower end of its 95 % interval (0 for an upper bound only).
    pub low: f64,
    /// Upper end of its 95 % interval, or the 95 % upper bound.
    pub high: f64,
    /// The tau the value is read at, s: 1 (N), 3 (K) on their lines, the minimum's
    /// (B); for a bound, the tau of the point that gives it.
    pub tau_s: f64,
    /// The tau region of the line the value was read on, s.
    pub region_s: Option<(f64, f64)>,
    /// Whether the curve resolves it.
    pub resolved: bool,
    /// Why (not).
    pub verdict: ReadingVerdict,
}

/// The three readings of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Readings {
    /// N, deg/sqrt(h).
    pub arw: Reading,
    /// B, deg/h.
    pub bias_instability: Reading,
    /// K, deg/h/sqrt(h).
    pub rate_random_walk: Reading,
}

impl Readings {
    /// The three readings with their terms and JSON keys (`arw`, `bias_instability`,
    /// `rate_random_walk`), in the tables' order.
    pub fn list(&self) -> [(Term, &'static str, &Reading); 3] {
        [
            (Term::AngleRandomWalk, "arw", &self.arw),
            (
                Term::BiasInstability,
                "bias_instability",
                &self.bias_instability,
            ),
            (
                Term::RateRandomWalk,
                "rate_random_walk",
                &self.rate_random_walk,
            ),
        ]
    }

    /// The reading of an IEEE term, for N, B and K.
    pub fn get(&self, term: Term) -> Option<&Reading> {
        match term {
            Term::AngleRandomWalk => Some(&self.arw),
            Term::BiasInstability => Some(&self.bias_instability),
            Term::RateRandomWalk => Some(&self.rate_random_walk),
            _ => None,
        }
    }
}

/// A usable point: tau, variance, edf.
#[derive(Clone, Copy)]
struct Pt {
    tau_s: f64,
    var: f64,
    edf: f64,
}

/// Variance factors `(low, high)` of a two-sided interval at `c` with `edf`, and the
/// one-sided upper factor at `c`.
fn factors(edf: f64, c: f64) -> (f64, f64, f64) {
    match ChiSquared::new(edf) {
        Ok(d) => (
            edf / d.inverse_cdf(0.5 + c / 2.0),
            edf / d.inverse_cdf(0.5 - c / 2.0),
            edf / d.inverse_cdf(1.0 - c),
        ),
        Err(_) => (0.0, f64::INFINITY, f64::INFINITY),
    }
}

/// The readings of `curve`.
///
/// # Examples
/// ```
/// use gyronoise::model::readings::{read, ReadingVerdict};
/// use gyronoise::{Curve, CurvePoint, Estimator, SeriesUnit};
/// // White rate noise only, N = 0.1 deg/sqrt(h): sigma^2 = N^2 / tau_h.
/// let points = (0..12).map(|k| {
///     let tau_s = 2f64.powi(k);
///     let v = 0.01 / (tau_s / 3600.0);
///     CurvePoint { m: 1 << k, tau_s, variance: v, deviation: v.sqrt(), n_terms: 1 << 20,
///                  edf: Some(1e6 / tau_s), alpha: None, ci_low: None, ci_high: None }
/// }).collect();
/// let curve = Curve { estimator: Estimator::Oavar, tau0_s: 1.0, n_samples: 1 << 20,
///                     unit: SeriesUnit::DegPerHour, points };
/// let r = read(&curve);
/// assert!(r.arw.resolved);
/// assert!((r.arw.value.unwrap() - 0.1).abs() < 1e-9);
/// assert_eq!(r.bias_instability.verdict, ReadingVerdict::Falling);
/// assert!(!r.rate_random_walk.resolved);
/// ```
pub fn read(curve: &Curve) -> Readings {
    let pts: Vec<Pt> = curve
        .points
        .iter()
        .filter(|p| p.variance > 0.0 && p.variance.is_finite() && p.tau_s > 0.0)
        .map(|p| Pt {
            tau_s: p.tau_s,
            var: p.variance,
            edf: point_edf(curve, p).max(1.0),
        })
        .collect();
    Readings {
        arw: line_reading(&pts, -0.5, 1.0, |v, t| (v * t / S_PER_H).sqrt()),
        bias_instability: floor_reading(&pts),
        rate_random_walk: line_reading(&pts, 0.5, 3.0, |v, t| (3.0 * v * S_PER_H / t).sqrt()),
    }
}

/// The local slope of `ln sigma` between two points and its standard error
/// (`var ln sigma^2 = 2 / edf`, the points taken as independent: adjacent Allan points are
/// positively correlated, so this overstates the scatter and widens the region).
fn slope(a: Pt, b: Pt) -> (f64, f64) {
    let d = (b.tau_s / a.tau_s).ln();
    let s = 0.5 * (b.var / a.var).ln() / d;
    let se = 0.5 * (2.0 / a.edf + 2.0 / b.edf).sqrt() / d;
    (s, se)
}

/// The reading on the line of slope `s0` (-1/2 for N, +1/2 for K), read at `tau_read_s`;
/// `term(var, tau_s)` is the term a point on the line gives.
fn line_reading(pts: &[Pt], s0: f64, tau_read_s: f64, term: impl Fn(f64, f64) -> f64) -> Reading {
    let bound = upper_bound(pts, &term, tau_read_s);
    if pts.len() < MIN_LINE_POINTS {
        return bound;
    }
    // Runs of adjacent points whose local slopes all agree with s0; the one holding the
    // most information (sum of edf) is the line.
    let ok: Vec<bool> = pts
        .windows(2)
        .map(|w| {
            let (s, se) = slope(w[0], w[1]);
            (s - s0).abs() <= SLOPE_Z * se
        })
        .collect();
    let mut best: Option<(usize, usize, f64)> = None;
    let mut i = 0;
    while i < ok.len() {
        if !ok[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < ok.len() && ok[i] {
            i += 1;
        }
        // Points start..=i.
        let run = &pts[start..=i];
        let info: f64 = run.iter().map(|p| p.edf).sum();
        if run.len() >= MIN_LINE_POINTS && best.is_none_or(|b| info > b.2) {
            best = Some((start, i, info));
        }
    }
    let Some((a, b, _)) = best else {
        return bound;
    };
    let run = &pts[a..=b];
    // The line's overall slope must tell it from a floor (slope 0): a region of a few
    // low-edf points agrees with any slope.
    let (s_all, se_all) = slope(run[0], run[run.len() - 1]);
    if s_all.abs() <= SLOPE_Z * se_all {
        return bound;
    }
    // ln(term) as the edf-weighted mean of the points' ln(term); its standard error is
    // bounded by that of perfectly correlated points (sum of w_i sd_i), since the Allan
    // points of one record are positively correlated.
    let wsum: f64 = run.iter().map(|p| p.edf).sum();
    let (mut mean, mut sd) = (0.0, 0.0);
    for p in run {
        let w = p.edf / wsum;
        mean += w * term(p.var, p.tau_s).ln();
        sd += w * (0.5 / p.edf).sqrt(); // sd of ln sigma = sqrt(var ln sigma^2) / 2
    }
    // The equivalent edf of the level (var ln sigma = 1 / (2 edf)) gives a chi-squared
    // interval, as for one point.
    let edf = 1.0 / (2.0 * sd * sd);
    let (lo, hi, _) = factors(edf, READING_CONFIDENCE);
    let v = mean.exp();
    Reading {
        value: Some(v),
        low: v * lo.sqrt(),
        high: v * hi.sqrt(),
        tau_s: tau_read_s,
        region_s: Some((run[0].tau_s, run[run.len() - 1].tau_s)),
        resolved: true,
        verdict: ReadingVerdict::Resolved,
    }
}

/// The model-free 95 % upper bound of a term: the smallest over the points of the term a
/// point's one-sided upper bound would give if that term alone made it.
fn upper_bound(pts: &[Pt], term: &impl Fn(f64, f64) -> f64, fallback_tau_s: f64) -> Reading {
    let mut best = (f64::INFINITY, fallback_tau_s);
    for p in pts {
        let (_, _, up) = factors(p.edf, READING_CONFIDENCE);
        let t = term(p.var * up, p.tau_s);
        if t < best.0 {
            best = (t, p.tau_s);
        }
    }
    Reading {
        value: None,
        low: 0.0,
        high: best.0,
        tau_s: best.1,
        region_s: None,
        resolved: false,
        verdict: ReadingVerdict::Bound,
    }
}

/// B from the minimum of the curve.
fn floor_reading(pts: &[Pt]) -> Reading {
    let b_of = |v: f64| v.sqrt() / FLICKER_FLOOR;
    let Some((i, p)) = pts
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.var.total_cmp(&b.1.var))
    else {
        return Reading {
            value: None,
            low: 0.0,
            high: f64::INFINITY,
            tau_s: f64::NAN,
            region_s: None,
            resolved: false,
            verdict: ReadingVerdict::Bound,
        };
    };
    let (lo, hi, up) = factors(p.edf, READING_CONFIDENCE);
    // A floor: not the last point, and the curve has flattened before it (its slope into
    // the minimum is above the white noise's -1/2 beyond its scatter); the first point
    // as the minimum is a curve rising from the start, whose floor is at or below it.
    let flattened = i > 0 && {
        let (s, se) = slope(pts[i - 1], *p);
        s > -0.5 + SLOPE_Z * se
    };
    if i + 1 == pts.len() || !flattened {
        return Reading {
            value: None,
            low: 0.0,
            high: b_of(p.var * up),
            tau_s: p.tau_s,
            region_s: None,
            resolved: false,
            verdict: ReadingVerdict::Falling,
        };
    }
    Reading {
        value: Some(b_of(p.var)),
        low: b_of(p.var * lo),
        high: b_of(p.var * hi),
        tau_s: p.tau_s,
        region_s: None,
        resolved: true,
        verdict: ReadingVerdict::Resolved,
    }
}
