//! What a report shows, gathered before rendering.

use crate::error::Error;
use crate::inputs::{digest_file, FileDigest};
use gyronoise::manifest::{sweep_runs, AnalysisOptions, Manifest, RunAnalysis};
use gyronoise::sweep::{fit_sweep, CampaignFit, SweepOptions};
use gyronoise::theory::{quantum_arw, Arw};

/// Where the report came from: the program version, the command line, the time.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// The gyronoise version that made the report (the CLI's `CARGO_PKG_VERSION`).
    pub version: String,
    /// The command line, as one shell-quoted string, when known.
    pub command_line: Option<String>,
    /// When the report was made, as text (e.g. "2026-12-13 21:40:00 UTC"); `None` leaves
    /// the time out, so that the same inputs give byte-identical reports.
    pub generated: Option<String>,
}

impl Provenance {
    /// A provenance with the version only.
    pub fn new(version: &str) -> Self {
        Provenance {
            version: version.to_string(),
            command_line: None,
            generated: None,
        }
    }
}

/// The fit of eq. 10 for one campaign, or why it could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignOutcome {
    /// The campaign was fitted.
    Fitted(CampaignFit),
    /// The campaign could not be fitted (too few runs, equal intensities, …).
    Failed {
        /// Campaign name.
        name: String,
        /// The error message.
        error: String,
    },
}

impl CampaignOutcome {
    /// The campaign's name.
    pub fn name(&self) -> &str {
        match self {
            CampaignOutcome::Fitted(c) => &c.name,
            CampaignOutcome::Failed { name, .. } => name,
        }
    }
}

/// Everything a report shows. Build it with [`ReportData::collect`]; render it with
/// [`crate::render_html`].
#[derive(Debug, Clone)]
pub struct ReportData {
    /// The report's title.
    pub title: String,
    /// The manifest.
    pub manifest: Manifest,
    /// The manifest file's digest.
    pub manifest_file: FileDigest,
    /// The analysed runs, in manifest order.
    pub analyses: Vec<RunAnalysis>,
    /// The data files' digests, parallel to `analyses`.
    pub files: Vec<FileDigest>,
    /// The fit of eq. 10 per campaign, campaigns in order of first appearance.
    pub campaigns: Vec<CampaignOutcome>,
    /// How the runs were analysed.
    pub options: AnalysisOptions,
    /// How the sweep was fitted.
    pub sweep_options: SweepOptions,
    /// The quantum-limited ARW of the manifest's `[cavity]`, or why it could not be
    /// computed; `None` without a cavity.
    pub quantum_limit: Option<Result<Arw, String>>,
    /// Version, command line, time.
    pub provenance: Provenance,
    /// A gyro's trend across campaigns from the results store, shown as the last
    /// section when set (`report --store FILE --gyro SERIAL`); [`ReportData::collect`]
    /// leaves it `None`.
    pub trend: Option<gyronoise_store::Trend>,
    /// How the fit warnings spell the parameters they mention ([`gyronoise::Param::mention`]):
    /// [`ReportData::collect`] keeps the library's neutral names; a front end sets its own
    /// (the CLI: flags, as the user typed them).
    pub respell: fn(&str) -> String,
}

impl ReportData {
    /// Gathers the report: digests the manifest and every data file (reading each once),
    /// fits eq. 10 to each campaign on its own (so one campaign with too few runs does not
    /// hide the others; its error is shown instead), and evaluates the quantum limit of
    /// the manifest's cavity.
    ///
    /// # Errors
    /// [`Error::Io`] when a file cannot be read; [`Error::Inconsistent`] when `analyses`
    /// do not match the manifest's runs.
    pub fn collect(
        manifest: Manifest,
        analyses: Vec<RunAnalysis>,
        options: AnalysisOptions,
        sweep_options: SweepOptions,
        provenance: Provenance,
    ) -> Result<ReportData, Error> {
        if analyses.len() != manifest.runs.len() {
            return Err(Error::Inconsistent(format!(
                "{} analyses for {} runs",
                analyses.len(),
                manifest.runs.len()
            )));
        }
        let manifest_file = digest_file(&manifest.path)?;
        let files = analyses
            .iter()
            .map(|a| digest_file(&a.run.file))
            .collect::<Result<Vec<_>, _>>()?;
        let runs = sweep_runs(&analyses);
        let mut names: Vec<&str> = Vec::new();
        for r in &runs {
            if !names.contains(&r.campaign.as_str()) {
                names.push(&r.campaign);
            }
        }
        let campaigns = names
            .iter()
            .map(|name| {
                let subset: Vec<_> = runs
                    .iter()
                    .filter(|r| r.campaign == *name)
                    .cloned()
                    .collect();
                match fit_sweep(&subset, sweep_options) {
                    Ok(mut v) if v.len() == 1 => CampaignOutcome::Fitted(v.remove(0)),
                    Ok(_) => CampaignOutcome::Failed {
                        name: name.to_string(),
                        error: "unexpected number of campaign fits".into(),
                    },
                    Err(e) => CampaignOutcome::Failed {
                        name: name.to_string(),
                        error: e.to_string(),
                    },
                }
            })
            .collect();
        let quantum_limit = manifest
            .cavity
            .as_ref()
            .map(|c| quantum_arw(c).map_err(|e| e.to_string()));
        let title = format!(
            "gyronoise report: {}",
            manifest.path.file_name().map_or_else(
                || manifest.path.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            )
        );
        Ok(ReportData {
            title,
            manifest,
            manifest_file,
            analyses,
            files,
            campaigns,
            options,
            sweep_options,
            quantum_limit,
            provenance,
            trend: None,
            respell: str::to_string,
        })
    }

    /// The campaigns that were fitted.
    pub fn fitted(&self) -> Vec<&CampaignFit> {
        self.campaigns
            .iter()
            .filter_map(|c| match c {
                CampaignOutcome::Fitted(f) => Some(f),
                CampaignOutcome::Failed { .. } => None,
            })
            .collect()
    }
}
