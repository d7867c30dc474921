//! The gyronoise HTML report: one self-contained file that a gyro engineer can hand on.
//!
//! [`ReportData::collect`] gathers what the report shows from an analysed manifest (the
//! runs' Allan curves and model fits, the per-campaign fit of eq. 10, the SHA-256 of every
//! input file); [`render_html`] turns it into the bytes of one HTML5 document with inline
//! CSS and inline SVG figures. Nothing is fetched from the network (no external fonts,
//! scripts, style sheets or images) and nothing here prints.
//!
//! The report's sections, in order:
//!
//! 1. **Runs**: one row per run (campaign, current, intensity, file, samples, duration,
//!    a1 with its standard error, ARW, whether the fit resolves a1).
//! 2. **Sweep**: the fit of `a1 = b0 + b1/P` per campaign laid out as the paper's
//!    Table 2 (b0, b1/P at each current, Error), then b0 and b1 with standard errors and
//!    95 % intervals, R², and each run's quantum share; the a1-versus-1/P figure.
//! 3. **Quantum limit** (when the manifest has a `[cavity]` table): the theoretical
//!    quantum-limited a1q of eqs. 6/8 against the measured b1/P at each current.
//! 4. **Allan deviation** of all runs, overlaid per campaign.
//! 5. **Runs in detail**: each run's Allan figure with the fitted model, the coefficient
//!    table with uncertainties and resolved/unresolved marks, the noise terms, the fit's
//!    warnings and the curve's points.
//! 6. **Inputs**: the manifest and each data file with size and SHA-256, the sample count,
//!    the read options, the analysis options, the gyronoise version and the command line.
//!
//! # Units
//!
//! As everywhere in gyronoise (docs/conventions.md §8): a1, b0, b1/P in 1e-8 deg²/h; b1 in
//! 1e-8 deg²/h · V; ARW in deg/√h; model coefficients in docs/conventions.md §5 units (rate in deg/h,
//! tau in hours); tau in seconds in tables and figures.
//!
//! # Figures
//!
//! [`figures`] holds the conversions from library results to the plot crate's inputs,
//! one function per figure; the CLI's `plot` command and `--plot` flags use the same ones.
//!
//! # Examples
//!
//! ```no_run
//! use gyronoise::manifest::{analyze, AnalysisOptions, Manifest};
//! use gyronoise::model::FitOptions;
//! use gyronoise::sweep::SweepOptions;
//! use gyronoise::{Estimator, TauGrid};
//! use gyronoise_report::{render_html, Provenance, ReportData};
//!
//! let manifest = Manifest::load("examples/sweep/manifest.toml".as_ref())?;
//! let options = AnalysisOptions {
//!     estimator: Estimator::Oavar,
//!     grid: TauGrid::Octave,
//!     fit: FitOptions::new(),
//! };
//! let analyses = analyze(&manifest, &options)?;
//! let provenance = Provenance::new(env!("CARGO_PKG_VERSION"));
//! let data = ReportData::collect(manifest, analyses, options, SweepOptions::default(), provenance)?;
//! let html: Vec<u8> = render_html(&data)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod data;
mod error;
pub mod figures;
mod fmt;
mod html;
mod inputs;

pub use data::{CampaignOutcome, Provenance, ReportData};
pub use error::Error;
pub use fmt::{num, push_sci, sci};
pub use html::render_html;
pub use inputs::{digest_file, FileDigest};

/// Size of the run and campaign Allan figures in the report, pixels (width, height);
/// shown at most 900 CSS pixels wide, so their text reads at about its print size.
pub const ALLAN_FIGURE_SIZE: (u32, u32) = (900, 600);

/// Size of the a1-versus-1/P figure in the report, pixels (width, height).
pub const SWEEP_FIGURE_SIZE: (u32, u32) = (900, 580);
