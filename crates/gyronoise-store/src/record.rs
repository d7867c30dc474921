//! What one import stores, built from the library's results: the campaign records of a
//! manifest (analysed runs) or of a sweep table, with their content keys.

use crate::error::{Error, Result};
use gyronoise::manifest::{AnalysisOptions, CalendarDate, CampaignInfo, Manifest, RunAnalysis};
use gyronoise::model::{ModelFit, Term};
use gyronoise::read::{InputKind, ReadOptions};
use gyronoise::sweep::{CampaignFit, RunFit, SweepOptions, SweepRun};
use gyronoise::{Curve, TauGrid};
use serde_json::{json, Value};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The version of gyronoise that computed what is stored (part of every content key: a
/// new version's analysis of the same data is a new analysis).
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// An input file as it was read: path, size and SHA-256.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct InputFile {
    /// The path (absolute when it could be made so: `store check` re-reads it).
    pub path: PathBuf,
    /// Size in bytes.
    pub size_bytes: u64,
    /// SHA-256, 64 lower-case hex digits.
    pub sha256: String,
}

/// Reads `path` once, streaming, and returns its size and SHA-256.
///
/// # Errors
/// [`Error::Io`] naming the file.
pub fn digest_file(path: &Path) -> Result<InputFile> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut f = std::fs::File::open(path).map_err(io)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut size = 0u64;
    loop {
        let n = match f.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        size += n as u64;
        hasher.update(&buf[..n]);
    }
    Ok(InputFile {
        path: std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
        size_bytes: size,
        sha256: hex(&hasher.finalize()),
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a JSON document's text. serde_json writes a `Value` with its object keys
/// sorted and every number in its shortest round-trip form, so equal documents hash
/// equal.
fn key_of(doc: &Value) -> String {
    hex(&Sha256::digest(doc.to_string().as_bytes()))
}

/// A `--date` flag: one date for every campaign that lacks one, or `CAMPAIGN=DATE`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DateFlag {
    /// `--date YYYY-MM-DD`.
    All(CalendarDate),
    /// `--date CAMPAIGN=YYYY-MM-DD`.
    Campaign(String, CalendarDate),
}

impl std::str::FromStr for DateFlag {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = |reason: String| Error::Invalid {
            name: "--date".into(),
            value: s.into(),
            reason,
        };
        match s.rsplit_once('=') {
            Some((name, d)) if !name.trim().is_empty() => Ok(DateFlag::Campaign(
                name.trim().to_string(),
                d.trim().parse().map_err(bad)?,
            )),
            Some(_) => Err(bad("give CAMPAIGN=YYYY-MM-DD or YYYY-MM-DD".into())),
            None => Ok(DateFlag::All(s.trim().parse().map_err(bad)?)),
        }
    }
}

/// What the command line adds to an input: the flags supply what the input lacks.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MetaFlags {
    /// `--gyro SERIAL`.
    pub gyro: Option<String>,
    /// The `--date` flags.
    pub dates: Vec<DateFlag>,
    /// `--note TEXT`.
    pub note: Option<String>,
}

impl MetaFlags {
    /// Refuses flags that name a campaign the input does not have, or that repeat.
    fn check(&self, campaigns: &[&str]) -> Result<()> {
        if let Some(g) = &self.gyro {
            if g.trim().is_empty() {
                return Err(Error::Invalid {
                    name: "--gyro".into(),
                    value: g.clone(),
                    reason: "the serial is empty".into(),
                });
            }
        }
        let mut seen: Vec<Option<&str>> = Vec::new();
        for d in &self.dates {
            let who = match d {
                DateFlag::All(_) => None,
                DateFlag::Campaign(c, _) => Some(c.as_str()),
            };
            if seen.contains(&who) {
                return Err(Error::Invalid {
                    name: "--date".into(),
                    value: who.unwrap_or("YYYY-MM-DD").into(),
                    reason: "given twice".into(),
                });
            }
            if let Some(c) = who {
                if !campaigns.contains(&c) {
                    return Err(Error::Invalid {
                        name: "--date".into(),
                        value: format!("{c}=..."),
                        reason: format!(
                            "the input has no campaign {c:?} (it has {})",
                            campaigns.join(", ")
                        ),
                    });
                }
            }
            seen.push(who);
        }
        Ok(())
    }

    fn date_for(&self, campaign: &str) -> Option<CalendarDate> {
        self.dates
            .iter()
            .find_map(|d| match d {
                DateFlag::Campaign(c, d) if c == campaign => Some(*d),
                _ => None,
            })
            .or_else(|| {
                self.dates.iter().find_map(|d| match d {
                    DateFlag::All(d) => Some(*d),
                    _ => None,
                })
            })
    }
}

/// A campaign's gyro, date and note, after the input and the flags.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CampaignMeta {
    /// The gyro's serial.
    pub gyro: String,
    /// The campaign's date.
    pub date: CalendarDate,
    /// A note.
    pub note: Option<String>,
}

/// Resolves gyro, date and note: the input's value, else the flag's; both present and
/// different is a conflict; neither is [`Error::MissingMeta`].
fn resolve_meta(
    campaign: &str,
    input: Option<&CampaignInfo>,
    flags: &MetaFlags,
    table: bool,
) -> Result<CampaignMeta> {
    let from_input = input.and_then(|c| c.gyro.clone());
    let gyro = match (from_input, flags.gyro.clone()) {
        (Some(a), Some(b)) if a != b.trim() => {
            return Err(Error::Conflict(format!(
                "campaign {campaign:?}: the manifest says gyro = {a:?}, --gyro says {b:?}"
            )))
        }
        (Some(a), _) => a,
        (None, Some(b)) => b.trim().to_string(),
        (None, None) => {
            return Err(Error::MissingMeta {
                campaign: campaign.into(),
                what: "gyro",
                hint: if table {
                    "a table does not name its gyro: give --gyro SERIAL".into()
                } else {
                    format!("give gyro = \"SERIAL\" in the manifest's [campaign.{campaign}] table, or --gyro SERIAL")
                },
            })
        }
    };
    let input_date = input.and_then(|c| c.date);
    let date = match (input_date, flags.date_for(campaign)) {
        (Some(a), Some(b)) if a != b => {
            return Err(Error::Conflict(format!(
                "campaign {campaign:?}: the manifest says date = {a}, --date says {b}"
            )))
        }
        (Some(a), _) | (None, Some(a)) => a,
        (None, None) => {
            return Err(Error::MissingMeta {
                campaign: campaign.into(),
                what: "date",
                hint: if table {
                    format!("a table does not date its campaigns: give --date YYYY-MM-DD or --date {campaign}=YYYY-MM-DD")
                } else {
                    format!("give date = \"YYYY-MM-DD\" in the manifest's [campaign.{campaign}] table, or --date YYYY-MM-DD")
                },
            })
        }
    };
    let note = input
        .and_then(|c| c.note.clone())
        .or_else(|| flags.note.clone());
    Ok(CampaignMeta { gyro, date, note })
}

/// One run of a stored campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// The run's place in the campaign's sweep fit (current, intensity, a1, fitted a1,
    /// quantum part and share).
    pub sweep: RunFit,
    /// The data file (manifest runs; a table has none).
    pub input: Option<InputFile>,
    /// How it was read, as JSON (manifest runs).
    pub read_options: Option<Value>,
    /// Rate samples read.
    pub n_samples: Option<usize>,
    /// The stability curve.
    pub curve: Option<Curve>,
    /// The model fit.
    pub fit: Option<ModelFit>,
}

/// One campaign of an import.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignRecord {
    /// Campaign name.
    pub name: String,
    /// Gyro, date, note.
    pub meta: CampaignMeta,
    /// The fit of `a1 = b0 + b1/P`.
    pub sweep: CampaignFit,
    /// The runs, in the sweep's order.
    pub runs: Vec<RunRecord>,
    /// SHA-256 of what determines the analysis: the tool version, the options, and per
    /// run the data file's SHA-256 with its read options (manifests) or the table's
    /// values (tables). Not the gyro, date or note: the same analysis under another
    /// label is refused, not stored twice.
    pub content_key: String,
}

/// Where an import came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// A TOML manifest whose runs were analysed.
    Manifest,
    /// A sweep CSV table (a1 per run, as in the paper's Tables 1 and 3).
    Table,
}

impl SourceKind {
    /// The name in the `source_kind` column.
    pub fn name(self) -> &'static str {
        match self {
            SourceKind::Manifest => "manifest",
            SourceKind::Table => "table",
        }
    }
}

/// Everything one `store add` writes, in one transaction.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    /// Manifest or table.
    pub kind: SourceKind,
    /// The manifest or table file.
    pub source: InputFile,
    /// [`TOOL_VERSION`].
    pub tool_version: String,
    /// The analysis options, as JSON.
    pub options: Value,
    /// The campaigns, in input order.
    pub campaigns: Vec<CampaignRecord>,
}

fn grid_json(g: &TauGrid) -> Value {
    match g {
        TauGrid::Octave => json!("octave"),
        TauGrid::Decade => json!("decade"),
        TauGrid::PerDecade(n) => json!(format!("per-decade:{n}")),
        TauGrid::All => json!("all"),
        TauGrid::List(v) => json!(v),
    }
}

/// The options of a manifest analysis as JSON: what `store show` prints, and (with the
/// options' full debug form, which names every field the library has, so a new option
/// changes the key without this function knowing it) part of the content key.
pub fn analysis_options_json(a: &AnalysisOptions, s: SweepOptions) -> Value {
    let f = &a.fit;
    json!({
        "estimator": a.estimator.name(),
        "taus": grid_json(&a.grid),
        "fit": {
            "weighting": f.weighting.name(),
            "nonneg": f.nonneg,
            "terms": f.terms.names(),
            "tau_min_s": f.tau_min_s,
            "tau_max_s": f.tau_max_s,
            "uncertainty": f.uncertainty.name(),
            "bootstrap_replicates": f.bootstrap.replicates,
            "bootstrap_seed": f.bootstrap.seed,
            "bootstrap_max_work": f.bootstrap.max_work,
            "quantization": f.quantization.name(),
        },
        "weight_by_a1": s.weight_by_a1_uncertainty,
    })
}

/// A run's read options as JSON.
pub fn read_options_json(r: &ReadOptions) -> Value {
    let input = match r.input {
        InputKind::Counts {
            scale_factor_per_rad,
        } => json!({"kind": "counts", "scale_factor_per_rad": scale_factor_per_rad}),
        InputKind::Rate(u) => json!({"kind": "rate", "unit": u}),
        InputKind::Angle(u) => json!({"kind": "angle", "unit": u}),
    };
    json!({
        "format": r.format,
        "input": input,
        "tau0_s": r.tau0_s,
        "column": r.column,
        "allow_gaps": r.allow_gaps,
        "decimal_comma": r.decimal_comma,
    })
}

fn campaign_names(fits: &[CampaignFit]) -> Vec<&str> {
    fits.iter().map(|c| c.name.as_str()).collect()
}

impl Import {
    /// The import of an analysed manifest: `analyses` from
    /// [`gyronoise::manifest::analyze`], `fits` from [`gyronoise::sweep::fit_sweep`] of
    /// their sweep runs.
    ///
    /// # Errors
    /// [`Error::Io`] reading a file for its hash; [`Error::MissingMeta`],
    /// [`Error::Conflict`] or [`Error::Invalid`] for gyro and date.
    pub fn from_manifest(
        manifest: &Manifest,
        analyses: &[RunAnalysis],
        fits: &[CampaignFit],
        options: &AnalysisOptions,
        sweep: SweepOptions,
        flags: &MetaFlags,
    ) -> Result<Import> {
        flags.check(&campaign_names(fits))?;
        let options_json = analysis_options_json(options, sweep);
        let fingerprint = format!("{options:?} {sweep:?}");
        let mut campaigns = Vec::with_capacity(fits.len());
        for c in fits {
            let meta = resolve_meta(&c.name, manifest.campaign_info(&c.name), flags, false)?;
            let ours: Vec<&RunAnalysis> = analyses
                .iter()
                .filter(|a| a.run.campaign == c.name)
                .collect();
            if ours.len() != c.runs.len() {
                return Err(Error::Conflict(format!(
                    "campaign {:?}: {} analysed runs for {} fitted ones",
                    c.name,
                    ours.len(),
                    c.runs.len()
                )));
            }
            let mut runs = Vec::with_capacity(ours.len());
            let mut identity = Vec::with_capacity(ours.len());
            for (a, rf) in ours.iter().zip(&c.runs) {
                let input = digest_file(&a.run.file)?;
                let read = read_options_json(&a.run.read);
                identity.push(json!({
                    "current_ma": a.run.current_ma,
                    "intensity": a.run.intensity,
                    "sha256": input.sha256,
                    "size_bytes": input.size_bytes,
                    "read": read,
                    "read_debug": format!("{:?}", a.run.read),
                }));
                runs.push(RunRecord {
                    sweep: rf.clone(),
                    input: Some(input),
                    read_options: Some(read),
                    n_samples: Some(a.n_samples),
                    curve: Some(a.curve.clone()),
                    fit: Some(a.fit.clone()),
                });
            }
            let content_key = key_of(&json!({
                "kind": "manifest",
                "tool_version": TOOL_VERSION,
                "options": options_json,
                "options_debug": fingerprint,
                "runs": identity,
            }));
            campaigns.push(CampaignRecord {
                name: c.name.clone(),
                meta,
                sweep: c.clone(),
                runs,
                content_key,
            });
        }
        Ok(Import {
            kind: SourceKind::Manifest,
            source: digest_file(&manifest.path)?,
            tool_version: TOOL_VERSION.into(),
            options: options_json,
            campaigns,
        })
    }

    /// The import of a sweep table (`runs` from [`gyronoise::sweep::read_sweep_csv`],
    /// `fits` their [`gyronoise::sweep::fit_sweep`]): a table names neither gyro nor
    /// date, so `flags` must.
    ///
    /// # Errors
    /// As [`Import::from_manifest`].
    pub fn from_table(
        path: &Path,
        runs: &[SweepRun],
        fits: &[CampaignFit],
        sweep: SweepOptions,
        flags: &MetaFlags,
    ) -> Result<Import> {
        flags.check(&campaign_names(fits))?;
        let options_json = json!({"weight_by_a1": sweep.weight_by_a1_uncertainty});
        let mut campaigns = Vec::with_capacity(fits.len());
        for c in fits {
            let meta = resolve_meta(&c.name, None, flags, true)?;
            let identity: Vec<Value> = runs
                .iter()
                .filter(|r| r.campaign == c.name)
                .map(|r| {
                    json!({"current_ma": r.current_ma, "intensity": r.intensity,
                           "a1": r.a1, "a1_stderr": r.a1_stderr})
                })
                .collect();
            let content_key = key_of(&json!({
                "kind": "table",
                "tool_version": TOOL_VERSION,
                "options": options_json,
                "options_debug": format!("{sweep:?}"),
                "runs": identity,
            }));
            campaigns.push(CampaignRecord {
                name: c.name.clone(),
                meta,
                sweep: c.clone(),
                runs: c
                    .runs
                    .iter()
                    .map(|rf| RunRecord {
                        sweep: rf.clone(),
                        input: None,
                        read_options: None,
                        n_samples: None,
                        curve: None,
                        fit: None,
                    })
                    .collect(),
                content_key,
            });
        }
        Ok(Import {
            kind: SourceKind::Table,
            source: digest_file(path)?,
            tool_version: TOOL_VERSION.into(),
            options: options_json,
            campaigns,
        })
    }
}

/// One fitted term of a run, as stored in the `term` table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TermRow {
    /// `a0`..`a4` for coefficients; the noise term's JSON name (unit in the name) else.
    pub name: String,
    /// `coefficient` or `noise_term`.
    pub kind: String,
    /// The value (`None`: not fitted).
    pub value: Option<f64>,
    /// Its standard error.
    pub stderr: Option<f64>,
    /// Resolved by the data (coefficients).
    pub resolved: Option<bool>,
    /// At the non-negativity bound (coefficients).
    pub at_bound: Option<bool>,
    /// Held at a known value (coefficients).
    pub fixed: Option<bool>,
    /// The unit (coefficients; a noise term's unit is in its name).
    pub unit: Option<String>,
}

/// The rows of the `term` table for one fit, from the typed fit: the coefficients
/// `a0..a4` with their flags, then each IEEE noise term that has a value (by its JSON
/// key, in that key's alphabetical order), `resolved` being the term's one verdict
/// ([`ModelFit::verdict`]), as `fit --json`'s `terms.*.resolved` gives it.
pub fn term_rows(f: &ModelFit) -> Vec<TermRow> {
    let mut rows: Vec<TermRow> = Term::ALL
        .iter()
        .map(|&t| {
            let c = f.coefficients[t.index()];
            TermRow {
                name: t.coefficient_name().to_string(),
                kind: "coefficient".into(),
                value: c.value,
                stderr: c.stderr,
                resolved: Some(c.resolved),
                at_bound: Some(c.at_bound),
                fixed: Some(c.fixed),
                unit: Some(t.coefficient_unit().to_string()),
            }
        })
        .collect();
    let mut terms: Vec<Term> = Term::ALL.to_vec();
    terms.sort_by_key(|t| t.ieee_key());
    for t in terms {
        let n = f.terms.get(t);
        if n.value.is_none() {
            continue;
        }
        rows.push(TermRow {
            name: t.ieee_key().to_string(),
            kind: "noise_term".into(),
            value: n.value,
            stderr: n.stderr,
            resolved: Some(f.verdict(t).is_resolved()),
            at_bound: None,
            fixed: None,
            unit: None,
        });
    }
    rows
}

/// The model-adequacy columns of a fit, read from its JSON member `model_adequacy` when
/// the fit has one: the whole member, its `adequate` flag and its `p_value` (each NULL
/// when absent).
pub fn adequacy_columns(fit_json: &Value) -> (Option<String>, Option<bool>, Option<f64>) {
    match fit_json.get("model_adequacy") {
        None | Some(Value::Null) => (None, None, None),
        Some(a) => (
            Some(a.to_string()),
            a.get("adequate").and_then(Value::as_bool),
            a.get("p_value").and_then(Value::as_f64),
        ),
    }
}
