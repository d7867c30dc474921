//! # gyronoise
//!
//! Gyro noise analysis: the Allan variance family with confidence intervals, the
//! least-squares fit of the IEEE noise model, and the split of a ring laser gyro's angle
//! random walk into a quantum part (falling as 1/P with laser intensity P) and a
//! non-quantum part, `a1 = b0 + b1/P`.
//!
//! ## Conventions
//!
//! - A run is a [`Series`]: rate samples `y_k` at interval `tau0_s`, stored as the
//!   integrated angle `x` (`N + 1` points). Gyro rates are in **deg/h**; angles in
//!   deg/h·s. Counts convert as `omega = n / (K tau0)` rad/s with K in pulses/rad.
//! - tau is `m * tau0`, in seconds, for the estimators ([`variance`]).
//! - The model fit ([`model`]) follows docs/conventions.md §5: `sigma^2(tau) = a0 + a1/tau + a2/tau^2
//!   + a3 tau + a4 tau^2` with rate in deg/h and **tau in hours**, so a1 is in deg^2/h,
//!   a2 in deg^2, a0 in (deg/h)^2, a3 in (deg/h)^2/h, a4 in (deg/h)^2/h^2. The sweep
//!   ([`sweep`]) and the paper quote a1 in 1e-8 deg^2/h.
//!
//! Data flow: bytes -> [`read`] -> [`Series`] -> [`variance`] ([`Curve`]) -> [`model`]
//! (least squares) -> [`fit`](mod@fit) (with the [`uncertainty`] bootstrap) -> [`sweep`]. No stage
//! reaches back. [`analysis`] chains them in one call.
//!
//! ## Example: from a sweep manifest to b0 and b1
//!
//! ```
//! use gyronoise::{analyze_manifest, AnalysisOptions, SweepOptions};
//!
//! let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/sweep/manifest.toml");
//! let sweep = analyze_manifest(manifest.as_ref(), &AnalysisOptions::default(), SweepOptions::default())?;
//! for c in &sweep.campaigns {
//!     // b0 and b1 in 1e-8 deg^2/h (b1 times volts), with standard errors.
//!     println!("{}: b0 = {:.3} ± {:.3}, b1 = {:.3} ± {:.3}", c.name, c.b0, c.b0_stderr, c.b1, c.b1_stderr);
//!     assert!(c.b0 > 0.0 && c.b1 > 0.0);
//! }
//! # Ok::<(), gyronoise::Error>(())
//! ```
#![deny(missing_docs)]

pub mod analysis;
pub mod axes;
pub mod confidence;
pub mod covariance;
pub mod davar;
pub mod error;
pub mod fit;
pub mod fmt;
pub mod json;
pub mod manifest;
pub mod model;
pub mod outliers;
pub mod output;
pub mod plan;
pub mod prec;
pub mod psd;
pub mod read;
pub mod series;
pub mod sim;
pub mod stream;
pub(crate) mod sum;
pub mod sweep;
pub mod tau;
pub mod theory;
pub mod timebase;
pub mod uncertainty;
pub mod units;
pub mod variance;

#[cfg(test)]
pub(crate) mod testutil;

pub use error::{Error, Location, Param, Result};
pub use series::{PhaseBuilder, Series};
pub use tau::TauGrid;
pub use units::{AngleUnit, RateUnit, SeriesUnit};
pub use variance::{compute, Curve, CurvePoint, Estimator};

// The pipeline's stages, in data-flow order, at the root.
pub use analysis::{analyze_file, analyze_manifest, SweepAnalysis};
pub use confidence::{annotate, EdfKind};
pub use fit::fit;
pub use manifest::{AnalysisOptions, Manifest};
pub use model::{FitOptions, ModelFit, NoiseModel, Term};
pub use read::{read_series, InputKind, ReadOptions};
pub use sim::{GyroParams, Simulator};
pub use sweep::{fit_sweep, CampaignFit, SweepOptions, SweepRun};
