//! Arguments of `gyronoise store …`, checked by [`crate::hiargs`] before the store is
//! opened.

use crate::args_shared::{OutputArgs, PlotFlags, SweepFlags};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `gyronoise store`.
#[derive(Debug, Args)]
pub struct StoreArgs {
    /// The store file. Default: $GYRONOISE_STORE, else $XDG_DATA_HOME/gyronoise/store.sqlite
    /// (~/.local/share/gyronoise/store.sqlite): one file per user wherever you run.
    #[arg(long, global = true, value_name = "FILE")]
    pub store: Option<PathBuf>,
    /// The store command.
    #[command(subcommand)]
    pub command: StoreCommand,
}

/// The store commands.
#[derive(Debug, Subcommand)]
pub enum StoreCommand {
    /// Analyse a manifest (or read a sweep table) and store its campaigns, in one
    /// transaction. The same inputs with the same options again change nothing.
    Add(Box<AddArgs>),
    /// The stored campaigns: gyro, campaign, date, b0, b1, runs.
    List(ListArgs),
    /// One campaign with every analysis stored: options, inputs, sweep, runs and terms.
    Show(ShowArgs),
    /// A gyro's b0, b1 and N per campaign, in date order.
    Trend(TrendArgs),
    /// Everything stored (JSON: every analysis, run, term and curve point; CSV: one row per run).
    Export(ExportArgs),
    /// Integrity check of the database and re-hash of every input file still present
    /// (exit 1 when the database is unsound or a file changed).
    Check(CheckArgs),
}

/// `gyronoise store add`.
#[derive(Debug, Args)]
pub struct AddArgs {
    /// A TOML manifest (by extension .toml) or a sweep CSV table (campaign,current_ma,intensity,a1 and optionally a1_stderr).
    pub input: PathBuf,
    /// The gyro's serial, for campaigns whose input does not name it (a table never does).
    #[arg(long, value_name = "SERIAL")]
    pub gyro: Option<String>,
    /// The campaign date, YYYY-MM-DD, for campaigns whose input lacks it; or
    /// CAMPAIGN=YYYY-MM-DD for one campaign (repeatable).
    #[arg(long, value_name = "DATE")]
    pub date: Vec<String>,
    /// A note kept with new campaigns that have none (operator, conditions).
    #[arg(long)]
    pub note: Option<String>,
    /// The sweep fit and, for a manifest, the per-run analysis.
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// Print what was stored as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `gyronoise store list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// Only this gyro's campaigns.
    #[arg(long, value_name = "SERIAL")]
    pub gyro: Option<String>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// `gyronoise store show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// The campaign's name.
    pub campaign: String,
    /// The gyro, when several gyros have a campaign of that name.
    #[arg(long, value_name = "SERIAL")]
    pub gyro: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write to this file instead of standard output (atomically).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

/// `gyronoise store trend`.
#[derive(Debug, Args)]
pub struct TrendArgs {
    /// The gyro's serial.
    #[arg(long, value_name = "SERIAL")]
    pub gyro: String,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure: b0 and b1 against the campaign date, with 1-sigma error bars.
    #[command(flatten)]
    pub plot: PlotFlags,
}

/// `gyronoise store export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// JSON: everything, nested by campaign.
    #[arg(long, conflicts_with = "csv", required_unless_present = "csv")]
    pub json: bool,
    /// CSV: one row per stored run.
    #[arg(long)]
    pub csv: bool,
    /// Write to this file instead of standard output (atomically).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

/// `gyronoise store check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}
