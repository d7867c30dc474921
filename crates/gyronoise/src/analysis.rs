//! The whole analysis in one call: from a sweep manifest to every run's Allan curve and
//! model fit, and each campaign's `a1 = b0 + b1/P` (eq. 10, docs/conventions.md §6);
//! or from one run's file to its curve and fit.
//!
//! The stages stay callable one by one ([`crate::read`], [`crate::variance`],
//! [`crate::confidence`], [`crate::fit`](mod@crate::fit), [`crate::sweep`]); this module only chains them
//! as the `gyronoise sweep` and `gyronoise fit` commands do.

use crate::error::Result;
use crate::manifest::{analyze, sweep_runs, AnalysisOptions, Manifest, RunAnalysis};
use crate::model::FitOptions;
use crate::read::ReadOptions;
use crate::sweep::{fit_sweep, CampaignFit, SweepOptions};
use crate::{Curve, Estimator, TauGrid};
use std::path::Path;

impl Default for AnalysisOptions {
    /// The commands' defaults: overlapping Allan variance on the octave grid, the default
    /// model fit.
    fn default() -> Self {
        AnalysisOptions {
            estimator: Estimator::Oavar,
            grid: TauGrid::Octave,
            fit: FitOptions::new(),
        }
    }
}

/// A manifest's analysis: its runs, each analysed, and each campaign's sweep fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAnalysis {
    /// The manifest as read.
    pub manifest: Manifest,
    /// Every run's curve and fit, in the manifest's order.
    pub runs: Vec<RunAnalysis>,
    /// Each campaign's b0 and b1 with their errors and intervals, in first-seen order.
    pub campaigns: Vec<CampaignFit>,
}

/// Reads the manifest at `path`, analyses every run with `opts` and fits each campaign's
/// sweep with `sweep`.
///
/// # Errors
/// The manifest's, the first failing run's (named), or the sweep fit's error.
pub fn analyze_manifest(
    path: &Path,
    opts: &AnalysisOptions,
    sweep: SweepOptions,
) -> Result<SweepAnalysis> {
    let manifest = Manifest::load(path)?;
    let runs = analyze(&manifest, opts)?;
    let campaigns = fit_sweep(&sweep_runs(&runs), sweep)?;
    Ok(SweepAnalysis {
        manifest,
        runs,
        campaigns,
    })
}

/// One run's file read with `read`, its curve with intervals, and its model fit: what
/// `gyronoise fit FILE` computes.
///
/// # Errors
/// The reader's (with file, line and column), the estimator's or the fit's error.
pub fn analyze_file(
    path: &Path,
    read: &ReadOptions,
    opts: &AnalysisOptions,
) -> Result<(Curve, crate::model::ModelFit)> {
    let run = crate::manifest::ManifestRun {
        campaign: String::new(),
        current_ma: f64::NAN,
        intensity: f64::NAN,
        file: path.to_path_buf(),
        file_as_written: path.to_path_buf(),
        read: read.clone(),
    };
    let a = crate::manifest::analyze_run(&run, opts)?;
    Ok((a.curve, a.fit))
}
