//! How the standard errors of a fit are obtained: the options and the record of what
//! was done. The bootstrap itself is [`crate::uncertainty`], above the fit.

use crate::error::{Error, Param, Result};
use crate::series::Series;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Default number of bootstrap replicates: the relative error of a standard deviation
/// from `B` replicates is about `1 / sqrt(2 B)`, 7 % at B = 100.
pub const DEFAULT_REPLICATES: usize = 100;

/// Fewest replicates the bootstrap is run with (13 % error on the standard error).
pub const MIN_REPLICATES: usize = 30;

/// Default work limit, in sample-operations `B * N * (n_points + 2)`: 2^31, i.e. 100
/// replicates of a 2^20-sample record on an octave grid (measured: one replicate of
/// 2^17 samples with 15 points takes about 6 ms in release mode, so the limit is about
/// six seconds of one core; a 2^22-sample record gets 30 replicates, longer records
/// fall back with a warning).
pub const DEFAULT_MAX_WORK: u64 = 1 << 31;

/// Default bootstrap seed.
pub const DEFAULT_SEED: u64 = 0x6779_726f;

/// How the standard errors of the fit are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum UncertaintyMethod {
    /// Parametric bootstrap of the whole estimator (the default; calibrated), where its
    /// work limit allows; above it, [`UncertaintyMethod::Analytic`].
    #[default]
    Bootstrap,
    /// The sandwich covariance of the fit with the analytic covariance of the Allan
    /// points at the fitted model, every term included ([`crate::uncertainty::analytic`]):
    /// no record simulated, cost independent of the record length.
    Analytic,
    /// The least-squares covariance of the fit (fast): with GLS weighting it includes the
    /// white-noise covariance of the Allan points; with the `uncertainty` weighting it
    /// treats them as independent and understates the error of overlapping estimates.
    Independent,
}

impl UncertaintyMethod {
    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            UncertaintyMethod::Bootstrap => "bootstrap",
            UncertaintyMethod::Analytic => "analytic",
            UncertaintyMethod::Independent => "independent",
        }
    }
}

impl FromStr for UncertaintyMethod {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "bootstrap" => Ok(UncertaintyMethod::Bootstrap),
            "analytic" => Ok(UncertaintyMethod::Analytic),
            "independent" => Ok(UncertaintyMethod::Independent),
            _ => Err(Error::invalid(
                crate::error::Param::Uncertainty,
                s,
                "methods are bootstrap, analytic and independent",
            )),
        }
    }
}

/// The counting readout of a run read from counts: what the bootstrap needs to simulate
/// the real quantization.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Counting {
    /// Counts per radian of the input (the reader's scale factor), counts/rad.
    pub counts_per_rad: f64,
    /// The run's mean rate, deg/h (it sets the counting pattern, e.g. Earth rate).
    pub mean_rate_deg_per_h: f64,
}

impl Counting {
    /// The counting of `series` when it was read as `input` counts, else `None`.
    pub fn of_input(input: crate::read::InputKind, series: &Series) -> Option<Counting> {
        match input {
            crate::read::InputKind::Counts {
                scale_factor_per_rad,
            } => Some(Counting::of_series(series, scale_factor_per_rad)),
            _ => None,
        }
    }

    /// The counting of `series`, read from counts at `counts_per_rad`.
    pub fn of_series(series: &Series, counts_per_rad: f64) -> Counting {
        Counting {
            counts_per_rad,
            mean_rate_deg_per_h: series.mean_rate(),
        }
    }
}

/// Options of the bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BootstrapOptions {
    /// Replicates `B`.
    pub replicates: usize,
    /// Seed of the replicates.
    pub seed: u64,
    /// Work limit `B * N * (n_points + 2)` (see the module docs).
    pub max_work: u64,
}

impl BootstrapOptions {
    /// Refuses fewer than [`MIN_REPLICATES`] replicates: the standard error of a standard error from `B` replicates is
    /// about `1 / sqrt(2 B)`, and 2 replicates moved a1 by 1.8 sigma through the
    /// bootstrap's bias correction.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::BootstrapReplicates`] below the minimum.
    pub fn check_replicates(replicates: usize) -> Result<()> {
        if replicates < MIN_REPLICATES {
            return Err(Error::invalid(
                Param::BootstrapReplicates,
                replicates,
                &format!(
                    "use at least {MIN_REPLICATES}: the standard error of a standard error from B replicates is about 1/sqrt(2 B), {:.0} % at {MIN_REPLICATES}",
                    100.0 / (2.0 * MIN_REPLICATES as f64).sqrt()
                ),
            ));
        }
        Ok(())
    }
}

impl Default for BootstrapOptions {
    fn default() -> Self {
        BootstrapOptions {
            replicates: DEFAULT_REPLICATES,
            seed: DEFAULT_SEED,
            max_work: DEFAULT_MAX_WORK,
        }
    }
}

/// How the reported uncertainty was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyInfo {
    /// The method actually used.
    pub method: UncertaintyMethod,
    /// Replicates run (0 without bootstrap).
    pub replicates: usize,
    /// Replicates whose fit failed and were left out.
    pub failed_replicates: usize,
    /// The bootstrap seed.
    pub seed: u64,
    /// Whether the replicates simulated the counting readout.
    pub counting_simulated: bool,
    /// Mean of the replicate values of a0..a4 (`None` for terms not fitted): its
    /// difference from the fitted value estimates the bias of the estimator.
    pub replicate_mean: [Option<f64>; 5],
    /// Factor applied to the bootstrap covariance for lack of fit: 1, or the data's
    /// reduced chi-squared over the replicates' mean one when the data's exceeds the
    /// replicates' 95th percentile (the model then does not describe the data as well
    /// as it describes records simulated from it).
    pub chi2_inflation: f64,
}
