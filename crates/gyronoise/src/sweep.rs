//! The intensity sweep (docs/conventions.md §6, eq. 10): `a1 = b0 + b1 / P` per campaign.
//!
//! Each campaign's runs `(P_k, a1_k)` are fitted by least squares in `x = 1/P`: ordinary
//! least squares by default (this reproduces the paper's published b0, b1/P and Error),
//! or weighted by each run's own a1 uncertainty (`1 / sigma_k^2`) when asked and known.
//!
//! **Which interval is default, and why.** OLS with the Student-t interval on n - 2
//! degrees of freedom is the default: it needs nothing but the a1 values (a CSV table
//! from the paper has no a1 errors), it reproduces the published numbers, and its
//! coverage is exact for independent normal a1 errors of equal variance and close to
//! nominal for the mild heteroscedasticity of a sweep (the a1 error grows with a1, at
//! most by the ratio of the largest to the smallest a1, 1.6 in docs/conventions.md §6's campaign 1).
//! `--weight-by-a1` propagates each run's a1 standard error (the calibrated bootstrap
//! error of [`crate::fit::fit()`]) into weights with a normal interval: narrower when
//! the runs' errors are right, and protected by a lack-of-fit test (below) when the runs
//! scatter more than their errors say. A run's error scales with its a1 (the bootstrap
//! simulates the fitted model), so each run's *relative* error is applied to the fitted
//! line, `sigma_k = (se_k / a1_k) (b0 + b1 / P_k)`, iteratively: weighting by the error
//! of each run's own estimate would favour the runs that scattered low and bias b0 down
//! (a second-order effect: 0.5 % of coverage at 12 % a1 errors in the unit test). Both intervals' coverage is measured by
//! the `calibration` example (`cargo run --release -p gyronoise --example calibration`).
//! Reported per campaign: b0 (the non-quantum part a1e), b1, their standard errors and
//! 95 % intervals (Student t with n - 2 degrees of freedom for OLS; normal for the
//! weighted fit, whose errors come from the runs' stated uncertainties), R^2 and the
//! paper's fitting error `Error = sqrt(sum_k (a1_fit - a1_exp)^2 / n)`; per run: a1,
//! fitted a1, the quantum part b1/P and its share (b1/P)/a1. All a1-like values are in
//! 1e-8 deg^2/h. P values (and b1) compare only within one campaign: the detection gain
//! changes between campaigns; b0 compares across campaigns.

use crate::error::{Error, Location, Param, Result};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};
use std::path::Path;

/// Fewest runs a campaign needs: two parameters and at least one degree of freedom.
pub const MIN_RUNS: usize = 3;

/// Reweighting steps of the weighted sweep fit (relative a1 errors on the fitted line).
const SWEEP_REWEIGHT_ITERATIONS: usize = 4;

/// A weighted straight-line fit in `x = 1/P`.
struct LineFit {
    b0: f64,
    b1: f64,
    sw: f64,
    xm: f64,
    sxx: f64,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRun {
    /// Campaign name.
    pub campaign: String,
    /// Discharge current, mA.
    pub current_ma: f64,
    /// Detected signal intensity P, V.
    pub intensity: f64,
    /// a1, 1e-8 deg^2/h.
    pub a1: f64,
    /// Standard error of a1, 1e-8 deg^2/h, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a1_stderr: Option<f64>,
}

/// Options of [`fit_sweep`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepOptions {
    /// Weight each run by `1/a1_stderr^2` (every run must carry a positive stderr).
    pub weight_by_a1_uncertainty: bool,
}

/// The fit of one run inside its campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFit {
    /// Discharge current, mA.
    pub current_ma: f64,
    /// Intensity P, V.
    pub intensity: f64,
    /// Measured a1, 1e-8 deg^2/h.
    pub a1: f64,
    /// Its standard error, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a1_stderr: Option<f64>,
    /// Fitted a1 = b0 + b1/P.
    pub a1_fit: f64,
    /// Quantum part b1/P.
    pub b1_over_p: f64,
    /// Quantum share (b1/P)/a1.
    pub quantum_share: f64,
}

/// The fit of one campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignFit {
    /// Campaign name.
    pub name: String,
    /// Non-quantum part b0, 1e-8 deg^2/h.
    pub b0: f64,
    /// Standard error of b0.
    pub b0_stderr: f64,
    /// 95 % interval of b0.
    pub b0_ci95: (f64, f64),
    /// Quantum coefficient b1, 1e-8 deg^2/h · V.
    pub b1: f64,
    /// Standard error of b1.
    pub b1_stderr: f64,
    /// 95 % interval of b1.
    pub b1_ci95: (f64, f64),
    /// Correlation of the b0 and b1 estimates.
    pub b0_b1_correlation: f64,
    /// The paper's fitting error, sqrt(mean squared residual), 1e-8 deg^2/h.
    pub error: f64,
    /// Coefficient of determination.
    pub r_squared: f64,
    /// Whether the runs were weighted by their a1 uncertainty.
    pub weighted: bool,
    /// The runs, in input order.
    pub runs: Vec<RunFit>,
    /// Warnings (unresolved quantum part, few degrees of freedom).
    pub warnings: Vec<String>,
}

/// The intensities a sweep takes, V: a detector's intensity is within a few decades of
/// 1 V, and outside this range 1/P and its squares leave f64's range in the line's sums
/// (an intensity of 1e-160 printed `b0 = 26.18 +- NaN`; 1e-200 read as "all runs have
/// the same intensity").
pub const INTENSITY_RANGE_V: (f64, f64) = (1e-30, 1e30);

/// The largest current a sweep takes, mA (1 kA: a ring laser runs at about 1 mA; a
/// larger number is a unit error).
pub const MAX_CURRENT_MA: f64 = 1e6;

/// The largest a1 a sweep takes (1e-8 deg^2/h): 1e100 leaves room for every product
/// of the line's sums.
pub const MAX_A1: f64 = 1e100;

/// Checks one run's current and intensity (the sweep's rule, also the manifest's): the
/// intensity within [`INTENSITY_RANGE_V`], the current positive and at most
/// [`MAX_CURRENT_MA`] (a discharge current is positive; a negative or zero one is a
/// sign or unit error). Values in messages are in exponent notation when large.
///
/// # Errors
/// [`Error::InvalidParameter`] naming [`Param::Intensity`] or [`Param::CurrentMa`].
pub fn check_run_point(campaign: &str, current_ma: f64, intensity: f64) -> Result<()> {
    let short = |v: f64| crate::fmt::short(v, 6);
    let (lo, hi) = INTENSITY_RANGE_V;
    if !(intensity >= lo && intensity <= hi) {
        return Err(Error::invalid(
            Param::Intensity,
            short(intensity),
            &format!(
                "campaign {campaign:?}, current {} mA: the intensity P must be from {} to {} V",
                short(current_ma),
                short(lo),
                short(hi)
            ),
        ));
    }
    if !(current_ma > 0.0 && current_ma <= MAX_CURRENT_MA) {
        return Err(Error::invalid(
            Param::CurrentMa,
            short(current_ma),
            &format!(
                "campaign {campaign:?}, intensity {} V: the discharge current must be positive and at most {} mA",
                short(intensity),
                short(MAX_CURRENT_MA)
            ),
        ));
    }
    Ok(())
}

/// Fits eq. 10 to every campaign, campaigns in order of first appearance.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive or non-finite intensity, a non-finite
/// current, a negative or non-finite a1, a campaign with fewer than [`MIN_RUNS`] runs or
/// [`MIN_RUNS`] distinct intensities (the repeated ones are named), or missing a1 uncertainties when
/// weighting; [`Error::Numerical`] when a campaign's intensities are all equal.
///
/// # Examples
/// ```
/// use gyronoise::sweep::{fit_sweep, SweepOptions, SweepRun};
/// let run = |p: f64| SweepRun { campaign: "c".into(), current_ma: 1.0, intensity: p,
///                              a1: 14.0 + 3.8 / p, a1_stderr: None };
/// let r = fit_sweep(&[run(0.2), run(0.4), run(0.8)], SweepOptions::default()).unwrap();
/// assert!((r[0].b0 - 14.0).abs() < 1e-9 && (r[0].b1 - 3.8).abs() < 1e-9);
/// ```
pub fn fit_sweep(runs: &[SweepRun], opts: SweepOptions) -> Result<Vec<CampaignFit>> {
    let mut names: Vec<&str> = Vec::new();
    for r in runs {
        check_run_point(&r.campaign, r.current_ma, r.intensity)?;
        // a1 is a variance coefficient: a negative one is a sign or unit error upstream,
        // and a line through it would give a meaningless b0.
        if !(r.a1.is_finite() && r.a1 >= 0.0 && r.a1 <= MAX_A1) {
            return Err(Error::invalid(
                Param::A1,
                crate::fmt::short(r.a1, 6),
                &format!(
                    "campaign {:?}, current {} mA: a1 must be finite, not negative and at most {}",
                    r.campaign,
                    crate::fmt::short(r.current_ma, 6),
                    crate::fmt::short(MAX_A1, 6)
                ),
            ));
        }
        if !names.contains(&r.campaign.as_str()) {
            names.push(&r.campaign);
        }
    }
    if names.is_empty() {
        return Err(Error::invalid(
            Param::Sweep,
            "no runs",
            "a sweep needs runs",
        ));
    }
    names
        .iter()
        .map(|name| {
            let rs: Vec<&SweepRun> = runs.iter().filter(|r| r.campaign == *name).collect();
            fit_campaign(name, &rs, opts)
        })
        .collect()
}

fn fit_campaign(name: &str, runs: &[&SweepRun], opts: SweepOptions) -> Result<CampaignFit> {
    let n = runs.len();
    if n < MIN_RUNS {
        return Err(Error::invalid(
            Param::Campaign,
            format!("{name:?}"),
            &format!("has {n} run(s); fitting a1 = b0 + b1/P needs at least {MIN_RUNS} runs at different intensities"),
        ));
    }
    // Distinct intensities, not runs: a duplicated run adds no lever arm, and two
    // distinct points fit a line exactly (zero residual, so a zero standard error).
    let mut ps: Vec<f64> = runs.iter().map(|r| r.intensity).collect();
    ps.sort_by(f64::total_cmp);
    let mut dups: Vec<f64> = ps
        .windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0])
        .collect();
    dups.dedup();
    ps.dedup();
    if ps.len() < MIN_RUNS {
        let listed: Vec<String> = dups.iter().map(|p| format!("{p} V")).collect();
        return Err(Error::invalid(
            Param::Campaign,
            format!("{name:?}"),
            &format!(
                "has {} distinct intensit{} among {n} runs (repeated: {}); fitting a1 = b0 + b1/P needs at least {MIN_RUNS} distinct intensities",
                ps.len(),
                if ps.len() == 1 { "y" } else { "ies" },
                listed.join(", ")
            ),
        ));
    }
    let x: Vec<f64> = runs.iter().map(|r| 1.0 / r.intensity).collect();
    let y: Vec<f64> = runs.iter().map(|r| r.a1).collect();
    let w: Vec<f64> = if opts.weight_by_a1_uncertainty {
        runs.iter()
            .map(|r| match r.a1_stderr {
                Some(s) if s.is_finite() && s > 0.0 => Ok(1.0 / (s * s)),
                other => Err(Error::invalid(
                    Param::A1Stderr,
                    format!("{other:?}"),
                    &format!(
                        "campaign {name:?}, current {} mA: weighting by a1 uncertainty needs a positive a1 standard error for every run",
                        r.current_ma
                    ),
                )),
            })
            .collect::<Result<_>>()?
    } else {
        vec![1.0; n]
    };
    let line = |w: &[f64]| -> Result<LineFit> {
        let sw: f64 = w.iter().sum();
        let xm = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
        let ym = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
        let sxx: f64 = (0..n).map(|i| w[i] * (x[i] - xm).powi(2)).sum();
        let sxy: f64 = (0..n).map(|i| w[i] * (x[i] - xm) * (y[i] - ym)).sum();
        if sxx <= f64::EPSILON * sw * xm * xm {
            return Err(Error::Numerical(format!(
                "campaign {name:?}: all runs have the same intensity; b0 and b1 cannot be separated"
            )));
        }
        let b1 = sxy / sxx;
        Ok(LineFit {
            b0: ym - b1 * xm,
            b1,
            sw,
            xm,
            sxx,
        })
    };
    let mut w = w;
    let mut fit = line(&w)?;
    if opts.weight_by_a1_uncertainty {
        // A run's a1 error scales with its a1 (the bootstrap simulates the fitted model:
        // for angle random walk the error is a fixed fraction of a1), so weighting by
        // the error of each run's own estimate favours the runs that scattered low and
        // biases b0 down, with too narrow an interval. Each run's relative error is
        // applied to the fitted a1 instead, iteratively (as the uncertainty weighting of
        // the Allan fit does, crate::model).
        let rel: Vec<f64> = (0..n)
            .map(|i| (1.0 / w[i]).sqrt() / y[i].abs().max(f64::MIN_POSITIVE))
            .collect();
        for _ in 0..SWEEP_REWEIGHT_ITERATIONS {
            let next: Vec<f64> = (0..n)
                .map(|i| {
                    let a = fit.b0 + fit.b1 * x[i];
                    let a = if a > 0.0 { a } else { y[i].abs() };
                    1.0 / (rel[i] * a).powi(2)
                })
                .collect();
            if !next.iter().all(|v| v.is_finite() && *v > 0.0) {
                break;
            }
            w = next;
            fit = line(&w)?;
        }
    }
    let LineFit {
        b0,
        b1,
        sw,
        xm,
        sxx,
    } = fit;
    let fitted: Vec<f64> = x.iter().map(|xi| b0 + b1 * xi).collect();
    let ssr: f64 = (0..n).map(|i| (y[i] - fitted[i]).powi(2)).sum();
    let wssr: f64 = (0..n).map(|i| w[i] * (y[i] - fitted[i]).powi(2)).sum();
    let ymean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|v| (v - ymean).powi(2)).sum();
    let dof = (n - 2) as f64;
    // Parameter covariance: OLS scales by s^2 = SSR/(n-2); the weighted fit trusts the
    // stated a1 uncertainties (absolute weights).
    //
    // Lack of fit of the weighted fit: when the weighted residuals exceed the 99 %
    // point of chi-squared with n - 2 degrees of freedom, the runs scatter more than
    // their stated a1 errors allow (run-to-run drift, a mis-stated error); the covariance
    // is then scaled by the reduced chi-squared and the interval uses Student t, as OLS
    // does (Bevington & Robinson, *Data Reduction and Error Analysis*, 3rd ed., §6.5,
    // §11.1). Under correct errors this happens in 1 % of sweeps, so it leaves the
    // coverage of the weighted interval at its nominal value.
    let chi2_99 = ChiSquared::new(dof)
        .map_err(|e| Error::Numerical(e.to_string()))?
        .inverse_cdf(0.99);
    let lack_of_fit = opts.weight_by_a1_uncertainty && wssr > chi2_99;
    let s2 = if opts.weight_by_a1_uncertainty && !lack_of_fit {
        1.0
    } else {
        wssr / dof
    };
    let var_b1 = s2 / sxx;
    let var_b0 = s2 * (1.0 / sw + xm * xm / sxx);
    let cov_b0b1 = -s2 * xm / sxx;
    let q = if opts.weight_by_a1_uncertainty && !lack_of_fit {
        crate::model::RESOLVED_Z
    } else {
        StudentsT::new(0.0, 1.0, dof)
            .map_err(|e| Error::Numerical(e.to_string()))?
            .inverse_cdf(0.975)
    };
    let (b0_se, b1_se) = (var_b0.sqrt(), var_b1.sqrt());
    if ![b0, b1, b0_se, b1_se].iter().all(|v| v.is_finite()) {
        return Err(Error::Numerical(format!(
            "campaign {name:?}: the line's sums leave the range of floating point (b0 = {}, \
             b1 = {}); check the units of a1 and the intensities",
            crate::fmt::short(b0, 6),
            crate::fmt::short(b1, 6)
        )));
    }
    let mut warnings = Vec::new();
    for r in runs {
        if let Some(se) = r.a1_stderr {
            if r.a1 <= crate::model::RESOLVED_Z * se {
                warnings.push(format!(
                    "campaign {name:?}, current {} mA: the run's a1 ({:.4} ± {:.4}) is not resolved by its record; b0 and b1 from it are not meaningful",
                    r.current_ma, r.a1, r.a1_stderr.unwrap_or(f64::NAN)
                ));
            }
        }
    }
    if lack_of_fit {
        warnings.push(format!(
            "campaign {name:?}: the runs scatter about the line more than their a1 standard errors allow (weighted chi-squared {wssr:.2} on {dof} degrees of freedom, above its 99 % point {chi2_99:.2}); the intervals are scaled by the scatter and use Student t"
        ));
    }
    if b1 - q * b1_se <= 0.0 {
        warnings.push(format!(
            "campaign {name:?}: the quantum coefficient b1 is not resolved (95 % interval {:.4} .. {:.4} includes zero)",
            b1 - q * b1_se,
            b1 + q * b1_se
        ));
    }
    if b0 - q * b0_se <= 0.0 {
        warnings.push(format!(
            "campaign {name:?}: the non-quantum part b0 is not resolved (95 % interval {:.4} .. {:.4} includes zero)",
            b0 - q * b0_se,
            b0 + q * b0_se
        ));
    }
    let runs_out = runs
        .iter()
        .zip(&fitted)
        .zip(&x)
        .map(|((r, &f), &xi)| RunFit {
            current_ma: r.current_ma,
            intensity: r.intensity,
            a1: r.a1,
            a1_stderr: r.a1_stderr,
            a1_fit: f,
            b1_over_p: b1 * xi,
            quantum_share: b1 * xi / r.a1,
        })
        .collect();
    Ok(CampaignFit {
        name: name.to_string(),
        b0,
        b0_stderr: b0_se,
        b0_ci95: (b0 - q * b0_se, b0 + q * b0_se),
        b1,
        b1_stderr: b1_se,
        b1_ci95: (b1 - q * b1_se, b1 + q * b1_se),
        b0_b1_correlation: cov_b0b1 / (b0_se * b1_se),
        error: (ssr / n as f64).sqrt(),
        r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
        weighted: opts.weight_by_a1_uncertainty,
        runs: runs_out,
        warnings,
    })
}

/// The columns of a sweep table.
pub const CSV_HEADER: [&str; 4] = ["campaign", "current_ma", "intensity", "a1"];

/// Reads a sweep table: a CSV (RFC 4180, through the `csv` crate: a cell may be quoted,
/// `"exp, 2"`) with the header `campaign,current_ma,intensity,a1` (any order, any case,
/// extra columns ignored; an optional `a1_stderr` column is used), a1 in 1e-8 deg^2/h.
/// Lines whose first non-blank character is `#` are comments; blank lines are skipped;
/// cells are trimmed. A `#` after data on a line is part of the cell (so a trailing
/// comment in a number column is an error naming its line and column, never a silently
/// shortened row).
///
/// # Errors
/// [`Error::Io`]; [`Error::Manifest`] for a missing header column or a line that is not
/// CSV (naming the line); [`Error::NotANumber`] / [`Error::NonFinite`] /
/// [`Error::MissingColumn`] naming line and column; [`Error::Empty`] for a table without
/// runs.
pub fn read_sweep_csv(path: &Path) -> Result<Vec<SweepRun>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(&bytes[..]);
    let mut header: Option<Vec<String>> = None;
    let mut idx = [0usize; 4];
    let mut stderr_idx = None;
    let mut runs = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, e)),
        }
        // The csv reader places a record after skipped empty lines at the first of them:
        // step over those line ends to the record's own first byte and line.
        let (mut line_no, mut start) = record
            .position()
            .map_or((0, 0), |p| (p.line(), p.byte() as usize));
        while let Some(&b) = bytes.get(start).filter(|b| b.is_ascii_whitespace()) {
            line_no += u64::from(b == b'\n');
            start += 1;
        }
        let cells: Vec<&str> = record.iter().collect();
        // Comments are found here, not by the csv reader's own marker, which applies only
        // at a line's first byte and misplaces the position of the record after it. The
        // raw line, not the parsed cell, decides, so a quoted "#1" is a campaign name.
        let comment = bytes.get(start) == Some(&b'#');
        if cells.iter().all(|c| c.is_empty()) || comment {
            continue;
        }
        let Some(h) = &header else {
            let h: Vec<String> = cells.iter().map(|c| c.to_ascii_lowercase()).collect();
            for (j, want) in CSV_HEADER.iter().enumerate() {
                idx[j] = h
                    .iter()
                    .position(|c| c == want)
                    .ok_or_else(|| Error::Manifest {
                        file: path.to_path_buf(),
                        message: format!(
                            "line {line_no}: the header must name the columns {} (found: {})",
                            CSV_HEADER.join(","),
                            cells.join(",")
                        ),
                    })?;
            }
            stderr_idx = h.iter().position(|c| c == "a1_stderr");
            header = Some(h);
            continue;
        };
        let at = |col: usize| Location {
            file: path.to_path_buf(),
            line: line_no,
            column: col + 1,
        };
        let get = |j: usize| -> Result<&str> {
            cells.get(j).copied().ok_or_else(|| Error::MissingColumn {
                at: at(j),
                column: h[j].clone(),
                found: cells.len(),
            })
        };
        let num = |j: usize| -> Result<f64> {
            let c = get(j)?;
            let v: f64 = c.parse().map_err(|_| Error::NotANumber {
                at: at(j),
                cell: c.to_string(),
            })?;
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    at: at(j),
                    cell: c.to_string(),
                });
            }
            Ok(v)
        };
        let intensity = num(idx[2])?;
        if intensity <= 0.0 {
            return Err(Error::InvalidParameter {
                param: Param::Intensity,
                value: intensity.to_string(),
                reason: format!("{}: the intensity P must be positive", at(idx[2])),
            });
        }
        runs.push(SweepRun {
            campaign: get(idx[0])?.to_string(),
            current_ma: num(idx[1])?,
            intensity,
            a1: num(idx[3])?,
            a1_stderr: match stderr_idx {
                Some(j) if get(j).is_ok_and(|c| !c.is_empty()) => Some(num(j)?),
                _ => None,
            },
        });
    }
    if runs.is_empty() {
        return Err(Error::Empty {
            file: path.to_path_buf(),
        });
    }
    Ok(runs)
}

/// A `csv` reading error as the library's: I/O stays [`Error::Io`]; a line that is not
/// UTF-8 or not CSV is an [`Error::Manifest`] naming the line.
fn csv_error(path: &Path, e: csv::Error) -> Error {
    let line = e.position().map(|p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(source) => Error::Io {
            path: path.to_path_buf(),
            source,
        },
        kind => {
            let what = match kind {
                csv::ErrorKind::Utf8 { err, .. } => format!("not UTF-8 ({err})"),
                other => format!("not CSV ({other:?})"),
            };
            Error::Manifest {
                file: path.to_path_buf(),
                message: match line {
                    Some(l) => format!("line {l}: {what}"),
                    None => what,
                },
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/conventions.md §6 worked example: gyro 1, three campaigns.
    pub(crate) fn table1() -> Vec<SweepRun> {
        let rows: [(&str, f64, f64, f64); 15] = [
            ("1", 0.35, 0.2189, 31.5114),
            ("1", 0.5, 0.3601, 24.5193),
            ("1", 0.6, 0.4426, 22.4913),
            ("1", 0.8, 0.5717, 20.6525),
            ("1", 1.0, 0.6808, 19.9773),
            ("2", 0.4, 0.382, 27.3822),
            ("2", 0.6, 0.620, 21.6113),
            ("2", 0.8, 0.795, 20.2446),
            ("2", 1.0, 0.930, 18.8018),
            ("3", 0.45, 2.0876, 25.5197),
            ("3", 0.5, 2.3823, 24.5253),
            ("3", 0.6, 2.9688, 21.9221),
            ("3", 0.7, 3.4496, 20.9050),
            ("3", 0.8, 3.8629, 20.4602),
            ("3", 0.9, 4.2324, 19.9389),
        ];
        rows.iter()
            .map(|&(c, i, p, a)| SweepRun {
                campaign: c.into(),
                current_ma: i,
                intensity: p,
                a1: a,
                a1_stderr: None,
            })
            .collect()
    }

    /// `v` printed to `digits` decimals equals `published` within one unit of the last digit.
    fn printed(v: f64, published: f64, digits: i32) {
        let unit = 10f64.powi(-digits);
        let rounded = (v / unit).round() * unit;
        assert!(
            (rounded - published).abs() <= unit * 1.000001,
            "{v} prints as {rounded}, published {published}"
        );
    }

    #[test]
    fn reproduces_published_table2() {
        let fits = fit_sweep(&table1(), SweepOptions::default()).unwrap();
        let published: [(f64, &[f64], f64); 3] = [
            (
                14.1329,
                &[17.2744, 10.5009, 8.5435, 6.6143, 5.5543],
                0.17398,
            ),
            (13.0650, &[14.2697, 8.7920, 6.8567, 5.8613], 0.21355),
            (
                14.1519,
                &[11.4642, 10.0460, 8.0614, 6.9378, 6.1955, 5.6546],
                0.21040,
            ),
        ];
        assert_eq!(fits.len(), 3);
        for (f, (b0, q, err)) in fits.iter().zip(published) {
            printed(f.b0, b0, 4);
            for (r, &qp) in f.runs.iter().zip(q) {
                printed(r.b1_over_p, qp, 4);
            }
            printed(f.error, err, 5);
            assert!(f.r_squared > 0.98, "{}", f.r_squared);
            assert!(f.b0_ci95.0 < f.b0 && f.b0 < f.b0_ci95.1);
        }
    }

    #[test]
    fn too_few_runs_and_bad_intensity() {
        let mut t = table1();
        t.truncate(7); // campaign 2 has two runs
        let e = fit_sweep(&t, SweepOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"2\"") && e.contains("at least 3"), "{e}");
        let mut t = table1();
        t[3].intensity = 0.0;
        let e = fit_sweep(&t, SweepOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("intensity"), "{e}");
        let t = table1();
        let e = fit_sweep(
            &t,
            SweepOptions {
                weight_by_a1_uncertainty: true,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("a1 standard error"), "{e}");
    }

    #[test]
    fn weighted_fit_with_understated_errors_falls_back_to_the_scatter() {
        // The published runs scatter by about 0.2 (docs/conventions.md §6 Error); stating 0.01 fails
        // the lack-of-fit test, and the interval becomes the scatter-scaled t interval.
        let mut t = table1();
        for r in &mut t {
            r.a1_stderr = Some(0.01);
        }
        let w = fit_sweep(
            &t,
            SweepOptions {
                weight_by_a1_uncertainty: true,
            },
        )
        .unwrap();
        let o = fit_sweep(&table1(), SweepOptions::default()).unwrap();
        for (a, b) in w.iter().zip(&o) {
            assert!(a.warnings.iter().any(|m| m.contains("scatter")));
            // Nearly equal relative errors: close to OLS, and the same t quantile.
            assert!((a.b0_stderr / b.b0_stderr - 1.0).abs() < 0.1);
            let q = |f: &CampaignFit| (f.b0_ci95.1 - f.b0) / f.b0_stderr;
            assert!((q(a) - q(b)).abs() < crate::prec::TWO_ROUTES_ABS);
        }
        // Honest errors (0.2) pass it: normal interval from the stated errors.
        for r in &mut t {
            r.a1_stderr = Some(0.2);
        }
        let w = fit_sweep(
            &t,
            SweepOptions {
                weight_by_a1_uncertainty: true,
            },
        )
        .unwrap();
        assert!(w[0].warnings.iter().all(|m| !m.contains("scatter")));
    }

    #[test]
    fn weighted_equals_ols_for_equal_weights_on_the_line() {
        // Runs on the line with equal errors: the reweighted fit keeps equal weights.
        let t: Vec<SweepRun> = [0.2, 0.35, 0.5, 0.7]
            .iter()
            .map(|&p| SweepRun {
                campaign: "c".into(),
                current_ma: p,
                intensity: p,
                a1: 14.0 + 3.8 / p,
                a1_stderr: Some(0.5 * (14.0 + 3.8 / p)),
            })
            .collect();
        let a = fit_sweep(&t, SweepOptions::default()).unwrap();
        let b = fit_sweep(
            &t,
            SweepOptions {
                weight_by_a1_uncertainty: true,
            },
        )
        .unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x.b0 - y.b0).abs() < crate::prec::EQUAL_WEIGHTS_FIT_ABS
                    && (x.b1 - y.b1).abs() < crate::prec::EQUAL_WEIGHTS_FIT_ABS
            );
            assert!(y.weighted);
        }
    }

    /// Synthetic sweeps with a1 errors proportional to a1 (as the bootstrap's are, here
    /// a large 12 %) and each run's error computed from its own estimate: the weighted
    /// b0 interval covers at about the nominal rate (measured 94.1 % over these 4000
    /// sweeps; weighting by the runs' own errors without the reweighting gives 93.5 %).
    #[test]
    fn weighted_interval_covers_with_errors_proportional_to_a1() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (b0, b1, rel) = (14.0, 3.8, 0.12);
        let ps = [0.22, 0.36, 0.44, 0.57, 0.68];
        let sweeps = 4000;
        let mut inside = 0;
        for _ in 0..sweeps {
            let runs: Vec<SweepRun> = ps
                .iter()
                .map(|&p| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    let a1 = (b0 + b1 / p) * (1.0 + rel * z);
                    SweepRun {
                        campaign: "c".into(),
                        current_ma: p,
                        intensity: p,
                        a1,
                        a1_stderr: Some(rel * a1),
                    }
                })
                .collect();
            let f = &fit_sweep(
                &runs,
                SweepOptions {
                    weight_by_a1_uncertainty: true,
                },
            )
            .unwrap()[0];
            if f.b0_ci95.0 <= b0 && b0 <= f.b0_ci95.1 {
                inside += 1;
            }
        }
        let cov = inside as f64 / sweeps as f64;
        assert!((0.93..=0.965).contains(&cov), "coverage {cov}");
    }

    fn read_table(text: &str) -> Result<Vec<SweepRun>> {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.csv");
        std::fs::write(&p, text).unwrap();
        read_sweep_csv(&p)
    }

    #[test]
    fn sweep_table_reads_quoted_cells_comments_and_any_column_order() {
        let runs = read_table(
            "# a comment\n\n  # an indented comment\nA1, Intensity ,campaign,current_ma,a1_stderr,note\n\
             25,0.3,\"exp, \"\"2\"\"\",0.4,1.5,\"x # y\"\n21,0.5, e ,0.6,,\n20,0.7,\"#3\",0.8\n",
        )
        .unwrap();
        assert_eq!(runs.len(), 3);
        assert_eq!(runs[2].campaign, "#3");
        assert_eq!(runs[0].campaign, "exp, \"2\"");
        assert_eq!(
            (runs[0].current_ma, runs[0].intensity, runs[0].a1),
            (0.4, 0.3, 25.0)
        );
        assert_eq!(runs[0].a1_stderr, Some(1.5));
        assert_eq!(runs[1].campaign, "e");
        assert_eq!(runs[1].a1_stderr, None);
    }

    #[test]
    fn sweep_table_errors_name_file_line_and_column() {
        let e = read_table("campaign,current_ma,intensity,a1\n# c\nx,0.4,0.3,2x5\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("t.csv:3: column 4: not a number: \"2x5\""),
            "{e}"
        );
        // A trailing comment is part of the cell, so it is refused, not read as 25.
        let e = read_table("campaign,current_ma,intensity,a1\nx,0.4,0.3,25 # note\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2: column 4: not a number"), "{e}");
        let e = read_table("campaign,current_ma,intensity,a1\nx,0.4\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2: column 3: no column intensity"), "{e}");
        let e = read_table("campaign,current,intensity,a1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1: the header must name"), "{e}");
        let e = read_table("campaign,current_ma,intensity,a1\nx,0.4,inf,25\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2: column 3: non-finite"), "{e}");
        // An unclosed quote runs to the end of the file: one cell, so columns are missing.
        let e = read_table("campaign,current_ma,intensity,a1\n\"x,0.4,0.3,25\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2: column 3: no column intensity"), "{e}");
        // Lines are counted over blank lines and comments.
        let e = read_table("\n# c\n\ncampaign,current_ma,intensity,a1\n\n\n  # d\n\nx,0.4,0.3,y\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains(":9: column 4: not a number"), "{e}");
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.csv");
        std::fs::write(&p, b"campaign,current_ma,intensity,a1\nx\xff,0.4,0.3,25\n").unwrap();
        let e = read_sweep_csv(&p).unwrap_err().to_string();
        assert!(e.contains("line 2: not UTF-8"), "{e}");
        let e = read_table("# only\ncampaign,current_ma,intensity,a1\n").unwrap_err();
        assert!(matches!(e, Error::Empty { .. }), "{e}");
    }
}
