//! `gyronoise store …`: the results store (arguments checked by [`crate::hiargs`], then
//! library calls, then output).

pub mod args;

use crate::args_shared::OutputArgs;
use crate::output::{emit, style};
use anyhow::{Context, Result};
use args::StoreArgs;
use args::{AddArgs, StoreCommand};
use gyronoise::manifest::{analyze, sweep_runs, Manifest};
use gyronoise::sweep::{fit_sweep, read_sweep_csv};
use gyronoise_store::{CheckReport, FileState, Import, OpenMode, Store, Trend};
use render_store::{cell, csv_row};
use std::fmt::Write as _;
use std::path::Path;

/// A store error the user can fix exits with 2; a failure of SQLite with 1. A failed
/// `store check` exits with 1.
pub fn exit_code(e: &anyhow::Error) -> Option<u8> {
    for cause in e.chain() {
        if let Some(s) = cause.downcast_ref::<gyronoise_store::Error>() {
            return Some(if s.is_user_error() { 2 } else { 1 });
        }
        if cause.downcast_ref::<CheckFailed>().is_some() {
            return Some(1);
        }
    }
    None
}

/// `store check` found the database unsound or an input file changed.
#[derive(Debug, thiserror::Error)]
#[error("store check failed: {0}")]
pub struct CheckFailed(String);

fn open(path: &Path, mode: OpenMode) -> Result<Store> {
    if mode == OpenMode::Create {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("creating the store's folder {}", dir.display()))?;
        }
    }
    Ok(Store::open(path, mode)?)
}

/// `gyronoise store …`.
pub fn run(a: StoreArgs) -> Result<()> {
    let path = crate::hiargs::store_path(a.store)?;
    match a.command {
        StoreCommand::Add(x) => add(&path, &x, crate::hiargs::store_add(&x)?),
        StoreCommand::List(x) => {
            crate::hiargs::store_output(x.out.output.as_deref(), &path)?;
            let store = open(&path, OpenMode::Read)?;
            let rows = store.list(x.gyro.as_deref())?;
            let text = match style(&x.out) {
                crate::render::Style::Json => json_text("campaigns", &rows)?,
                crate::render::Style::Csv => {
                    let mut s = String::from(
                        "gyro,campaign,date,b0,b0_stderr,b1,b1_stderr,n_runs,n_analyses,analysis_id,source_kind,note\n",
                    );
                    for r in &rows {
                        s += &csv_row(&[
                            r.gyro.clone(),
                            r.campaign.clone(),
                            r.date.clone(),
                            cell(r.b0),
                            cell(r.b0_stderr),
                            cell(r.b1),
                            cell(r.b1_stderr),
                            r.n_runs.to_string(),
                            r.n_analyses.to_string(),
                            r.analysis_id.to_string(),
                            r.source_kind.clone(),
                            r.note.clone().unwrap_or_default(),
                        ]);
                    }
                    s
                }
                crate::render::Style::Table => render_store::list_table(&rows),
            };
            emit(&x.out, &text)
        }
        StoreCommand::Show(x) => {
            crate::hiargs::store_output(x.output.as_deref(), &path)?;
            let store = open(&path, OpenMode::Read)?;
            let d = store.show(&x.campaign, x.gyro.as_deref())?;
            let text = if x.json {
                json_text("campaign", &d)?
            } else {
                render_store::show_text(&d)
            };
            emit(
                &OutputArgs {
                    json: x.json,
                    csv: false,
                    output: x.output,
                },
                &text,
            )
        }
        StoreCommand::Trend(x) => {
            let plot = crate::hiargs::store_trend(&x, &path)?;
            let store = open(&path, OpenMode::Read)?;
            let t = store.trend(&x.gyro)?;
            if let Some(target) = &plot {
                let fig = gyronoise_report::figures::trend_figure(&t, None);
                let bytes = gyronoise_plot::render_trend(&fig, target.format, target.size)
                    .with_context(|| format!("drawing {}", target.path.display()))?;
                crate::output::write_atomic(&target.path, &bytes)?;
            }
            let text = match style(&x.out) {
                crate::render::Style::Json => json_text("trend", &t)?,
                crate::render::Style::Csv => render_store::trend_csv(&t),
                crate::render::Style::Table => render_store::trend_table(&t),
            };
            emit(&x.out, &text)
        }
        StoreCommand::Export(x) => {
            crate::hiargs::store_output(x.output.as_deref(), &path)?;
            let store = open(&path, OpenMode::Read)?;
            let all = store.export()?;
            let text = if x.json {
                json_text(
                    "export",
                    &serde_json::json!({
                        "store_schema_version": store.schema_version()?,
                        "tool_version": gyronoise_store::record::TOOL_VERSION,
                        "campaigns": all,
                    }),
                )?
            } else {
                render_store::export_csv(&all)
            };
            emit(
                &OutputArgs {
                    json: x.json,
                    csv: x.csv,
                    output: x.output,
                },
                &text,
            )
        }
        StoreCommand::Check(x) => {
            let store = open(&path, OpenMode::Read)?;
            let r = store.check()?;
            let text = if x.json {
                json_text("check", &r)?
            } else {
                render_store::check_text(&r, &path)
            };
            emit(&OutputArgs::default(), &text)?;
            check_verdict(&r)
        }
    }
}

/// A gyro's trend from the store at `path`, for the report.
pub fn trend_of(path: &Path, gyro: &str) -> Result<Trend> {
    Ok(open(path, OpenMode::Read)?.trend(gyro)?)
}

fn check_verdict(r: &CheckReport) -> Result<()> {
    let changed = r
        .files
        .iter()
        .filter(|f| f.state == FileState::Changed)
        .count();
    if !r.database_ok() {
        return Err(CheckFailed("the database is not sound (see above)".into()).into());
    }
    if changed > 0 {
        return Err(CheckFailed(format!(
            "{changed} input file(s) changed since they were stored"
        ))
        .into());
    }
    Ok(())
}

/// A JSON document of the store commands: an object with the output's `schema_version`
/// ([`crate::render::JSON_SCHEMA_VERSION`], as every JSON output carries) beside the
/// value's own members; a value that is not an object (a list) goes under `key`.
fn json_text<T: serde::Serialize>(key: &str, v: &T) -> Result<String> {
    let doc = match serde_json::to_value(v)? {
        serde_json::Value::Object(mut m) => {
            m.insert(
                "schema_version".into(),
                crate::render::JSON_SCHEMA_VERSION.into(),
            );
            serde_json::Value::Object(m)
        }
        other => serde_json::json!({
            "schema_version": crate::render::JSON_SCHEMA_VERSION,
            key: other,
        }),
    };
    let mut s = serde_json::to_string_pretty(&doc)?;
    s.push('\n');
    Ok(s)
}

fn add(path: &Path, x: &AddArgs, o: crate::hiargs::StoreAdd) -> Result<()> {
    let (flags, sopts) = (o.meta, o.sweep);
    // An existing file is checked (a foreign or damaged one refused) before the
    // analysis, so a wrong --store costs nothing; a new store is created only once the
    // import is complete, so a refused import leaves no empty store behind.
    if path.exists() {
        drop(open(path, OpenMode::Existing)?);
    }
    let import = if let Some(aopts) = o.analysis {
        let manifest = Manifest::load(&x.input)?;
        let analyses = analyze(&manifest, &aopts)?;
        let fits = fit_sweep(&sweep_runs(&analyses), sopts)?;
        Import::from_manifest(&manifest, &analyses, &fits, &aopts, sopts, &flags)?
    } else {
        let runs = read_sweep_csv(&x.input)?;
        let fits = fit_sweep(&runs, sopts)?;
        Import::from_table(&x.input, &runs, &fits, sopts, &flags)?
    };
    let mut store = open(path, OpenMode::Create)?;
    let outcome = store.add(&import)?;
    let text = if x.json {
        json_text(
            "add",
            &serde_json::json!({
                "store": store.path(),
                "added": outcome.added.iter().map(|(g, c, id)| serde_json::json!({"gyro": g, "campaign": c, "analysis_id": id})).collect::<Vec<_>>(),
                "unchanged": outcome.unchanged.iter().map(|(g, c, id)| serde_json::json!({"gyro": g, "campaign": c, "analysis_id": id})).collect::<Vec<_>>(),
            }),
        )?
    } else {
        let mut s = String::new();
        for (g, c, id) in &outcome.added {
            let _ = writeln!(s, "stored: gyro {g}, campaign {c} (analysis {id})");
        }
        for (g, c, id) in &outcome.unchanged {
            let _ = writeln!(
                s,
                "already stored, nothing changed: gyro {g}, campaign {c} (analysis {id})"
            );
        }
        let _ = writeln!(s, "store: {}", store.path().display());
        s
    };
    emit(&OutputArgs::default(), &text)
}

/// Text and CSV renderings of the store's results.
mod render_store {
    use super::*;
    use gyronoise_store::{CampaignDetail, CampaignSummary};

    /// A number for a table or CSV cell: empty when absent.
    pub fn cell(x: Option<f64>) -> String {
        x.map_or_else(String::new, |v| format!("{v}"))
    }

    fn fixed(x: Option<f64>, digits: usize) -> String {
        x.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"))
    }

    /// One CSV line, through the one CSV writer ([`crate::render::csv`]).
    pub fn csv_row(cells: &[String]) -> String {
        crate::render::csv_records([cells.to_vec()])
    }

    /// A text table; the cells' control characters escaped ([`crate::render::clean`]):
    /// names and notes are the user's text, shown on a terminal.
    fn table(head: &[&str], rows: &[Vec<String>]) -> String {
        let rows: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| crate::render::clean(c).into_owned())
                    .collect()
            })
            .collect();
        let rows = &rows[..];
        let mut w: Vec<usize> = head.iter().map(|h| h.chars().count()).collect();
        for r in rows {
            for (j, c) in r.iter().enumerate() {
                w[j] = w[j].max(c.chars().count());
            }
        }
        let line = |cells: Vec<String>| {
            let mut s = cells
                .iter()
                .enumerate()
                .map(|(j, c)| format!("{c:<width$}", width = w[j]))
                .collect::<Vec<_>>()
                .join("  ");
            s.truncate(s.trim_end().len());
            s.push('\n');
            s
        };
        let mut s = line(head.iter().map(|h| h.to_string()).collect());
        for r in rows {
            s += &line(r.clone());
        }
        s
    }

    pub fn list_table(rows: &[CampaignSummary]) -> String {
        if rows.is_empty() {
            return "no campaigns stored\n".into();
        }
        let body: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                vec![
                    r.gyro.clone(),
                    r.campaign.clone(),
                    r.date.clone(),
                    pm(r.b0, r.b0_stderr),
                    pm(r.b1, r.b1_stderr),
                    r.n_runs.to_string(),
                    r.n_analyses.to_string(),
                    r.source_kind.clone(),
                ]
            })
            .collect();
        table(
            &[
                "gyro",
                "campaign",
                "date",
                "b0 (1e-8 deg^2/h)",
                "b1 (1e-8 deg^2/h V)",
                "N",
                "analyses",
                "from",
            ],
            &body,
        )
    }

    fn pm(v: Option<f64>, se: Option<f64>) -> String {
        match (v, se) {
            (Some(v), Some(s)) => format!("{v:.4} ± {s:.4}"),
            (Some(v), None) => format!("{v:.4}"),
            _ => "-".into(),
        }
    }

    pub fn trend_table(t: &Trend) -> String {
        let mut s = format!(
            "gyro {}: b0 and b1 per campaign (latest analysis), by date\n",
            t.gyro
        );
        let body: Vec<Vec<String>> = t
            .campaigns
            .iter()
            .map(|c| {
                vec![
                    c.date.clone(),
                    c.campaign.clone(),
                    pm(c.b0, c.b0_stderr),
                    pm(c.b1, c.b1_stderr),
                    c.n_runs.to_string(),
                    fixed(c.error, 4),
                    fixed(c.r_squared, 4),
                ]
            })
            .collect();
        s += &table(
            &[
                "date",
                "campaign",
                "b0 (1e-8 deg^2/h)",
                "b1 (1e-8 deg^2/h V)",
                "N",
                "Error",
                "R^2",
            ],
            &body,
        );
        s
    }

    pub fn trend_csv(t: &Trend) -> String {
        let mut s = String::from(
            "gyro,campaign,date,b0,b0_stderr,b1,b1_stderr,n_runs,b0_ci95_low,b0_ci95_high,b1_ci95_low,b1_ci95_high,error,r_squared,analysis_id\n",
        );
        for c in &t.campaigns {
            s += &csv_row(&[
                t.gyro.clone(),
                c.campaign.clone(),
                c.date.clone(),
                cell(c.b0),
                cell(c.b0_stderr),
                cell(c.b1),
                cell(c.b1_stderr),
                c.n_runs.to_string(),
                cell(c.b0_ci95[0]),
                cell(c.b0_ci95[1]),
                cell(c.b1_ci95[0]),
                cell(c.b1_ci95[1]),
                cell(c.error),
                cell(c.r_squared),
                c.analysis_id.to_string(),
            ]);
        }
        s
    }

    pub fn show_text(d: &CampaignDetail) -> String {
        let mut s = format!("gyro {}, campaign {}, {}\n", d.gyro, d.campaign, d.date);
        if let Some(n) = &d.note {
            let _ = writeln!(s, "note: {}", crate::render::clean(n));
        }
        for a in &d.analyses {
            let f = |k: &str| a.sweep.get(k).and_then(serde_json::Value::as_f64);
            let _ = writeln!(
                s,
                "\nanalysis {} ({}, gyronoise {}), from the {} {} (sha256 {})",
                a.id,
                a.added_at,
                a.tool_version,
                a.source_kind,
                a.source.path.display(),
                a.source.sha256
            );
            let _ = writeln!(s, "options: {}", a.options);
            let _ = writeln!(
                s,
                "b0 = {}, b1 = {}, Error = {}, R^2 = {}",
                pm(f("b0"), f("b0_stderr")),
                pm(f("b1"), f("b1_stderr")),
                fixed(f("error"), 4),
                fixed(f("r_squared"), 4)
            );
            let body: Vec<Vec<String>> = a
                .runs
                .iter()
                .map(|r| {
                    let unresolved: Vec<&str> = r
                        .terms
                        .iter()
                        .filter(|t| {
                            t.kind == "coefficient"
                                && t.value.is_some()
                                && t.resolved == Some(false)
                                && t.fixed != Some(true)
                        })
                        .map(|t| t.name.as_str())
                        .collect();
                    vec![
                        format!("{}", r.current_ma),
                        format!("{}", r.intensity),
                        pm(r.a1, r.a1_stderr),
                        fixed(r.quantum_share, 3),
                        r.file
                            .as_ref()
                            .map_or("-".into(), |f| f.path.display().to_string()),
                        if r.terms.is_empty() {
                            "-".into()
                        } else if unresolved.is_empty() {
                            "all resolved".into()
                        } else {
                            format!("unresolved: {}", unresolved.join(" "))
                        },
                    ]
                })
                .collect();
            s += &table(
                &[
                    "I (mA)",
                    "P (V)",
                    "a1 (1e-8 deg^2/h)",
                    "quantum share",
                    "file",
                    "fit terms",
                ],
                &body,
            );
            if let Some(w) = a.sweep.get("warnings").and_then(|w| w.as_array()) {
                for w in w.iter().filter_map(|w| w.as_str()) {
                    let _ = writeln!(s, "warning: {w}");
                }
            }
        }
        s
    }

    pub fn export_csv(all: &[CampaignDetail]) -> String {
        let mut s = String::from(
            "gyro,campaign,date,analysis_id,added_at,tool_version,source_kind,b0,b0_stderr,b1,b1_stderr,error,r_squared,ordinal,current_ma,intensity,a1,a1_stderr,a1_fit,b1_over_p,quantum_share,file,file_sha256\n",
        );
        for c in all {
            for a in &c.analyses {
                let f = |k: &str| a.sweep.get(k).and_then(serde_json::Value::as_f64);
                for r in &a.runs {
                    s += &csv_row(&[
                        c.gyro.clone(),
                        c.campaign.clone(),
                        c.date.clone(),
                        a.id.to_string(),
                        a.added_at.clone(),
                        a.tool_version.clone(),
                        a.source_kind.clone(),
                        cell(f("b0")),
                        cell(f("b0_stderr")),
                        cell(f("b1")),
                        cell(f("b1_stderr")),
                        cell(f("error")),
                        cell(f("r_squared")),
                        r.ordinal.to_string(),
                        format!("{}", r.current_ma),
                        format!("{}", r.intensity),
                        cell(r.a1),
                        cell(r.a1_stderr),
                        cell(r.a1_fit),
                        cell(r.b1_over_p),
                        cell(r.quantum_share),
                        r.file
                            .as_ref()
                            .map_or(String::new(), |f| f.path.display().to_string()),
                        r.file.as_ref().map_or(String::new(), |f| f.sha256.clone()),
                    ]);
                }
            }
        }
        s
    }

    pub fn check_text(r: &CheckReport, path: &std::path::Path) -> String {
        let mut s = format!(
            "store {} (schema version {})\n",
            path.display(),
            r.schema_version
        );
        let _ = writeln!(s, "integrity check: {}", r.integrity.join("; "));
        let _ = writeln!(s, "foreign key violations: {}", r.foreign_key_violations);
        if r.incomplete.is_empty() {
            let _ = writeln!(s, "every analysis and run complete");
        }
        for i in &r.incomplete {
            let _ = writeln!(s, "incomplete: {i}");
        }
        let count = |st: FileState| r.files.iter().filter(|f| f.state == st).count();
        let _ = writeln!(
            s,
            "input files: {} unchanged, {} changed, {} missing",
            count(FileState::Ok),
            count(FileState::Changed),
            count(FileState::Missing)
        );
        for f in r.files.iter().filter(|f| f.state != FileState::Ok) {
            let what = if f.state == FileState::Changed {
                "changed"
            } else {
                "missing"
            };
            let ids: Vec<String> = f.analyses.iter().map(|i| i.to_string()).collect();
            let _ = writeln!(
                s,
                "{what}: {} (analysis {})",
                f.path.display(),
                ids.join(", ")
            );
        }
        s
    }
}
