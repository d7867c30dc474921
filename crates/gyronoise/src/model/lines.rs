//! Spectral lines above the fitted band (issue 22, item 3): a narrow line at frequency
//! `f` (a sensor's internal clock, a vibration, an electrical pickup) raises the Allan
//! variance at `tau` near `1 / (2 f)` and, falling as `1 / tau^2`, a little beyond, and no
//! term of eq. 1 describes it. A line whose effect ends within the first octaves is part
//! of the sensor's filter region, as the low-pass is: the fit starts above it. Lines whose
//! effect reaches further are left to the sinusoidal term of the model choice
//! ([`super::extra`]).
//!
//! **The line's Allan variance.** The rate `A sin(2 pi f t + phi)` sampled at `tau0`: the
//! mean over `m` samples is a sinusoid of amplitude `A sin(pi f tau) / (m sin(pi f tau0))`
//! (the Dirichlet kernel), the difference of two means `tau = m tau0` apart has amplitude
//! `2 sin(pi f tau)` times that, so over the phase (IEEE Std 952-1997 Annex C.7 for the
//! continuous limit `m sin(pi f tau0) -> pi f tau`)
//!
//! `sigma^2(tau) = A^2 sin^4(pi f tau) / (m sin(pi f tau0))^2`.
//!
//! The spectrum gives `f` to about half its bin `df`, so the phase `pi f tau` is known to
//! `pi df tau / 2`; where that exceeds a quarter radian the mean of `sin^4` over the phase,
//! 3/8, stands in for it.
//!
//! **Which lines are taken out.** A line is known well enough to be taken out of the
//! curve when, at every fitted point where its phase is not known, its variance is below
//! [`LINE_BIAS_SHARE`] of the point's standard error (`sigma^2 sqrt(2 / edf)`): then the
//! correction is exact where the line matters and below a fifth of an error where it is
//! not. Such a line sits above the fitted band (a MEMS part's 5-25 Hz lines at 100 Hz);
//! its Allan variance is subtracted from the points before the fit, which keeps the short
//! taus that determine the white level and the sensor's filter (leaving them out instead
//! leaves the filter's deficit, `3 T_c / (2 tau)` of the white level, unmodelled: N 1-2 %
//! low at 0.9 h). A line lower in frequency (a temperature control cycle) shapes taus
//! where its phase is lost, so it is left to the sinusoidal term of the model choice
//! ([`super::extra`]). The amplitude is the line's power above the local background
//! ([`crate::psd::Line`]), of the spectrum's own error (about 1 % for a line well above
//! the background).

use super::{fit_points, FitOptions};
use crate::psd::Line;
use crate::variance::{Curve, CurvePoint};
use serde::{Deserialize, Serialize};

/// The share of a point's standard error below which a line's variance, where its phase
/// is not known, may be left as the phase mean.
pub const LINE_BIAS_SHARE: f64 = 0.2;

/// The phase uncertainty (rad) above which `sin^4` is replaced by its mean over the phase.
const PHASE_KNOWN_RAD: f64 = 0.25;

/// The record's lines the fit took out of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineCorrection {
    /// Lines taken out.
    pub n_lines: usize,
    /// The lowest frequency among them, Hz.
    pub lowest_frequency_hz: f64,
    /// The largest share of a fitted point's Allan variance taken out (over the points
    /// of the fit's final range).
    pub max_share: f64,
    /// The tau of that point, s.
    pub at_tau_s: f64,
    /// Points left out of the fit because the lines' power is not known well enough
    /// there (the error of the subtraction would be above the point's own error).
    pub dropped: usize,
}

/// [`corrected`]'s result: the curve the fit takes and, per corrected point, its tau and
/// the share of its Allan variance taken out.
pub(crate) struct Corrected {
    pub(crate) curve: Curve,
    pub(crate) shares: Vec<(f64, f64)>,
    pub(crate) n_lines: usize,
    pub(crate) lowest_frequency_hz: f64,
    pub(crate) dropped: usize,
}

impl Corrected {
    /// What was taken out over the fit's final range `tau_range_s`.
    pub(crate) fn summary(&self, tau_range_s: (f64, f64)) -> LineCorrection {
        let inside = |t: f64| {
            t >= tau_range_s.0 * (1.0 - crate::prec::TAU_MATCH_REL)
                && t <= tau_range_s.1 * (1.0 + crate::prec::TAU_MATCH_REL)
        };
        let (at_tau_s, max_share) = self
            .shares
            .iter()
            .copied()
            .filter(|&(t, _)| inside(t))
            .fold(
                (tau_range_s.0, 0.0f64),
                |best, x| if x.1 > best.1 { x } else { best },
            );
        LineCorrection {
            n_lines: self.n_lines,
            lowest_frequency_hz: self.lowest_frequency_hz,
            max_share,
            at_tau_s,
            dropped: self.dropped,
        }
    }
}

/// The Allan variance of `line` at the point `p` of a record at `tau0` whose line scan has
/// bins of `bin_hz` (the module's formula; in the line amplitude's unit squared), and
/// whether the line's phase is known there.
pub fn line_avar(line: &Line, p: &CurvePoint, tau0_s: f64, bin_hz: f64) -> (f64, bool) {
    let x = std::f64::consts::PI * line.frequency_hz;
    let den = p.m as f64 * (x * tau0_s).sin();
    if den == 0.0 {
        return (0.0, true);
    }
    let known = std::f64::consts::PI * bin_hz * p.tau_s / 2.0 <= PHASE_KNOWN_RAD;
    let s4 = if known {
        (x * p.tau_s).sin().powi(4)
    } else {
        3.0 / 8.0
    };
    (line.amplitude * line.amplitude * s4 / (den * den), known)
}

/// The standard error of the point's Allan variance, `sigma^2 sqrt(2 / edf)` (`None`
/// without an edf).
fn point_se(p: &CurvePoint) -> Option<f64> {
    p.edf
        .filter(|e| *e > 0.0)
        .map(|edf| p.variance * (2.0 / edf).sqrt())
}

/// Whether `line` can be taken out of the points `pts` (the module's rule).
fn known_where_it_matters(line: &Line, pts: &[&CurvePoint], tau0_s: f64, bin_hz: f64) -> bool {
    pts.iter().all(|p| {
        let (v, known) = line_avar(line, p, tau0_s, bin_hz);
        match point_se(p) {
            Some(se) => known || v <= LINE_BIAS_SHARE * se,
            None => known,
        }
    })
}

/// Whether a fit of an `estimator` curve under `opts` takes the record's lines out: the
/// overlapping Allan variance (whose sinusoid response is the module's formula) with the
/// automatic range (a range set by hand is the user's). The pipeline scans a record for
/// lines only then ([`crate::analysis::run`]).
pub(crate) fn takes_lines(estimator: crate::Estimator, opts: &FitOptions) -> bool {
    estimator == crate::Estimator::Oavar
        && opts.tau_min_s.is_none()
        && opts.range == super::RangeChoice::Auto
}

/// `curve` with the Allan variance of the record's lines that are known where they
/// matter subtracted from its points; `None` when the options hold no lines, the fit
/// takes none ([`takes_lines`]), or no line qualifies. A point where the subtraction's own error
/// (each line's power error, [`crate::psd::RecordLines::power_rel_error`], times its
/// variance there) exceeds the point's own error is left out of the fit instead: a line
/// that dwarfs the noise there leaves nothing measurable of it. (A fifth of the error, the
/// rule for the phase, left out the points that determine the sensor's filter on the
/// 0.9 h record of regime h, whose lines' power is known to about 4 %, and doubled N's
/// error; subtracted there, N covers as often as without lines.)
pub(crate) fn corrected(curve: &Curve, opts: &FitOptions) -> Option<Corrected> {
    let record = opts.spectral_lines.as_ref()?;
    let bin_hz = record.bin_hz;
    if !takes_lines(curve.estimator, opts) {
        return None;
    }
    let pts = fit_points(curve, opts, None);
    let taken: Vec<&Line> = record
        .lines
        .iter()
        .filter(|l| {
            l.frequency_hz.is_finite()
                && l.frequency_hz > 0.0
                && l.amplitude.is_finite()
                && l.amplitude > 0.0
        })
        .filter(|l| known_where_it_matters(l, &pts, curve.tau0_s, bin_hz))
        .collect();
    if taken.is_empty() {
        return None;
    }
    let mut out = curve.clone();
    let mut shares = Vec::new();
    let mut dropped = 0;
    out.points.retain_mut(|p| {
        if !(p.variance.is_finite() && p.variance > 0.0) {
            return true;
        }
        let (mut l, mut l_var) = (0.0, 0.0);
        for line in &taken {
            let v = line_avar(line, p, curve.tau0_s, bin_hz).0;
            l += v;
            l_var += (record.power_rel_error(line) * v).powi(2);
        }
        if l <= 0.0 {
            return true;
        }
        let v = p.variance - l;
        if v <= 0.0 || point_se(p).is_some_and(|se| l_var.sqrt() > se) {
            dropped += 1;
            return false;
        }
        shares.push((p.tau_s, l / p.variance));
        let scale = (v / p.variance).sqrt();
        p.variance = v;
        p.deviation *= scale;
        p.ci_low = p.ci_low.map(|c| c * scale);
        p.ci_high = p.ci_high.map(|c| c * scale);
        true
    });
    Some(Corrected {
        curve: out,
        shares,
        n_lines: taken.len(),
        lowest_frequency_hz: taken
            .iter()
            .map(|l| l.frequency_hz)
            .fold(f64::INFINITY, f64::min),
        dropped,
    })
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{run, AnalysisRequest};
    use crate::model::{FitWarning, Term, TermVerdict, UncertaintyMethod};
    use crate::outliers::OutlierPolicy;
    use crate::{Estimator, InputKind, RateUnit, Series, SeriesUnit, TauGrid};

    fn sines(n: usize, tau0: f64, lines: &[(f64, f64)]) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 * tau0;
                lines
                    .iter()
                    .enumerate()
                    .map(|(j, &(a, f))| a * (2.0 * std::f64::consts::PI * f * t + j as f64).sin())
                    .sum()
            })
            .collect()
    }

    /// The formula against the estimator on a sampled sinusoid, near Nyquist too (where
    /// the continuous `(pi f tau)^2` is 30 % off at tau0).
    #[test]
    fn line_avar_is_the_estimators_value_of_a_sampled_sinusoid() {
        let tau0 = 0.01;
        for f in [5.8, 23.9, 41.0] {
            let y = sines(1 << 17, tau0, &[(3.0, f)]);
            let s = Series::from_rate(&y, tau0, SeriesUnit::DegPerHour).unwrap();
            let c = crate::compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
            let line = Line {
                frequency_hz: f,
                amplitude: 3.0,
                ratio: 1e3,
            };
            for p in c.points.iter().filter(|p| p.m <= 64) {
                let (v, known) = line_avar(&line, p, tau0, 1e-6);
                assert!(known);
                assert!(
                    (p.variance - v).abs() <= 0.02 * p.variance.max(1e-3),
                    "f {f} m {}: estimator {} formula {v}",
                    p.m,
                    p.variance
                );
            }
        }
    }

    fn analysed(y: &[f64], tau0: f64) -> crate::model::ModelFit {
        let s = Series::from_rate(y, tau0, SeriesUnit::DegPerHour).unwrap();
        let mut o = crate::model::FitOptions::new();
        o.uncertainty = UncertaintyMethod::Analytic;
        let req =
            AnalysisRequest::fitted(Estimator::Oavar, TauGrid::Octave, o, OutlierPolicy::Flag);
        run(s, InputKind::Rate(RateUnit::DegPerHour), &req)
            .unwrap()
            .fit
            .unwrap()
    }

    /// A line far above the noise (3 deg/h at 24 Hz on white noise of 1 deg/h per sample:
    /// 90 % of the Allan variance at 20 ms): its power is known to a fraction of a percent
    /// (ratio in the thousands), so it is subtracted, not clamped or dropped, and the fit
    /// reads N from tau0 with no term added for it.
    #[test]
    fn a_line_that_dwarfs_the_noise_is_subtracted_exactly() {
        let (n, tau0) = (400_000, 0.01);
        let white = crate::testutil::white(n, 11);
        let y: Vec<f64> = white
            .iter()
            .zip(sines(n, tau0, &[(3.0, 24.0)]))
            .map(|(w, l)| w + l)
            .collect();
        let f = analysed(&y, tau0);
        let n_true = (tau0 / 3600.0f64).sqrt();
        let got = f.terms.arw_deg_per_sqrt_h;
        let (v, se) = (got.value.unwrap(), got.stderr.unwrap());
        assert!(
            (v - n_true).abs() <= 3.0 * se,
            "N {v} ± {se}, true {n_true}"
        );
        assert!(
            (f.tau_range_s.0 - tau0).abs() < 1e-12,
            "{:?}",
            f.tau_range_s
        );
        assert!(f.markov.is_none() && f.sinusoid.is_none());
        let c = f
            .warnings
            .iter()
            .find_map(|w| match w {
                FitWarning::LinesTakenOut { correction } => Some(*correction),
                _ => None,
            })
            .expect("taken out");
        assert_eq!((c.n_lines, c.dropped), (1, 0), "{c:?}");
        assert!(c.max_share > 0.5, "{c:?}");
    }

    /// White rate noise with four lines at 6-24 Hz of 100 Hz data (each about the white
    /// Allan variance where it peaks, at 40-80 ms): N is within its error, resolved, and
    /// the fit says which lines it took out. Without lines nothing is taken out.
    #[test]
    fn lines_above_the_band_are_taken_out_and_n_is_the_white_level() {
        let (n, tau0) = (400_000, 0.01);
        let white = crate::testutil::white(n, 7);
        let lines = [(0.5, 5.8), (0.5, 8.8), (0.5, 19.5), (0.5, 23.9)];
        let y: Vec<f64> = white
            .iter()
            .zip(sines(n, tau0, &lines))
            .map(|(w, l)| w + l)
            .collect();
        // 1 deg/h per sample at tau0: N = sqrt(tau0 / 3600) deg/sqrt(h).
        let n_true = (tau0 / 3600.0f64).sqrt();
        let f = analysed(&y, tau0);
        let got = f.terms.arw_deg_per_sqrt_h;
        let (v, se) = (got.value.unwrap(), got.stderr.unwrap());
        assert_eq!(f.verdict(Term::AngleRandomWalk), TermVerdict::Resolved);
        assert!(
            (v - n_true).abs() <= 3.0 * se,
            "N {v} ± {se}, true {n_true}"
        );
        let taken = f.warnings.iter().find_map(|w| match w {
            FitWarning::LinesTakenOut { correction } => Some(*correction),
            _ => None,
        });
        let c = taken.expect("the lines were taken out");
        assert_eq!(c.n_lines, 4, "{c:?}");
        assert!((c.lowest_frequency_hz - 5.8).abs() < 0.05, "{c:?}");
        let plain = analysed(&white, tau0);
        assert!(!plain
            .warnings
            .iter()
            .any(|w| matches!(w, FitWarning::LinesTakenOut { .. })));
    }
}
