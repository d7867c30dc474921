//! `gyronoise psd`: the one-sided Welch spectrum of the rate, its white level as a noise
//! density and its spectral lines ([`gyronoise::psd`]); table, CSV or JSON.

use crate::args_shared::{OutputArgs, ReadArgs};
use crate::output::{check_outputs, emit, style};
use crate::render::{self, num, Style};
use anyhow::Result;
use clap::Args;
use gyronoise::psd::{welch, Psd, PsdOptions};
use serde_json::{json, Value};
use std::fmt::Write;

/// `gyronoise psd`.
#[derive(Debug, Args)]
pub struct PsdArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Samples per Welch segment (at least 16; default: the largest power of two with 16
    /// non-overlapping segments in the record, at most 2^20). Longer segments give finer
    /// bins and wider bands.
    #[arg(long)]
    pub segment: Option<usize>,
    /// Confidence level of the bands and of the white level's interval (two-sided).
    #[arg(long, default_value_t = gyronoise::confidence::DEFAULT_CONFIDENCE, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Runs `gyronoise psd`.
pub fn run(a: &PsdArgs) -> Result<()> {
    crate::axes_cmd::warn_assumed_tau0(&a.read);
    let opts = PsdOptions {
        segment_len: a.segment,
        confidence: a.confidence,
    };
    gyronoise::confidence::check_confidence(a.confidence)?;
    if a.segment
        .is_some_and(|l| l < gyronoise::psd::MIN_SEGMENT_LEN)
    {
        return Err(gyronoise::Error::invalid(
            gyronoise::Param::Named("--segment"),
            a.segment.unwrap_or_default(),
            &format!(
                "a segment needs at least {} samples",
                gyronoise::psd::MIN_SEGMENT_LEN
            ),
        )
        .into());
    }
    check_outputs(&a.out, None, &[&a.read.file])?;
    let read = a.read.options(false)?;
    let src = a.read.file.display().to_string();
    let axes: Vec<(String, gyronoise::Series)> = match a.read.axes()? {
        None => {
            let mut v = gyronoise::read::read_columns(
                &a.read.file,
                &read,
                std::slice::from_ref(&read.column),
                None,
            )?;
            vec![(String::new(), v.pop().expect("one column"))]
        }
        Some(ax) => crate::axes_cmd::read(
            &a.read.file,
            &read,
            &ax,
            &a.read.column,
            "The Welch spectrum",
            a.out.json,
        )?
        .axes
        .into_iter()
        .map(|x| (x.name, x.series))
        .collect(),
    };
    let spectra = axes
        .iter()
        .map(|(name, s)| Ok((name.as_str(), welch(s, &opts)?)))
        .collect::<Result<Vec<_>>>()?;
    emit(&a.out, &render_psd(&spectra, &src, style(&a.out)))
}

/// The spectra (one per axis; the axis name empty for a one-column read).
fn render_psd(spectra: &[(&str, Psd)], source: &str, style: Style) -> String {
    let several = spectra.len() > 1 || spectra.iter().any(|(n, _)| !n.is_empty());
    match style {
        Style::Json => {
            let v = if several {
                json!({
                    "schema_version": render::JSON_SCHEMA_VERSION,
                    "source": source,
                    "axes": spectra.iter().map(|(n, p)| {
                        let mut v = psd_json(p);
                        v["axis"] = json!(n);
                        v
                    }).collect::<Vec<_>>(),
                })
            } else {
                let mut v = psd_json(&spectra[0].1);
                v["source"] = json!(source);
                v
            };
            let mut s = serde_json::to_string_pretty(&v).expect("JSON values serialise");
            s.push('\n');
            s
        }
        Style::Csv => {
            let mut rows = Vec::new();
            for (name, p) in spectra {
                for (i, density) in p.noise_density().enumerate() {
                    let mut r = if several {
                        vec![name.to_string()]
                    } else {
                        Vec::new()
                    };
                    r.extend([
                        format!("{}", p.frequency_hz[i]),
                        format!("{}", p.psd[i]),
                        format!("{}", p.psd_low[i]),
                        format!("{}", p.psd_high[i]),
                        format!("{density}"),
                    ]);
                    rows.push(r);
                }
            }
            let mut headers = vec![
                "frequency_hz",
                "psd",
                "psd_low",
                "psd_high",
                "noise_density",
            ];
            if several {
                headers.insert(0, "axis");
            }
            render::csv(&headers, &rows)
        }
        Style::Table => {
            let mut s = String::new();
            for (name, p) in spectra {
                if several {
                    let _ = writeln!(s, "## axis {}", render::clean(name));
                }
                s.push_str(&psd_table(p, source));
            }
            s
        }
    }
}

/// The rate unit's label in the densities' units.
fn rate(p: &Psd) -> &'static str {
    p.unit.rate_label()
}

/// One spectrum as JSON: the library's document ([`gyronoise::json::psd`]).
fn psd_json(p: &Psd) -> Value {
    gyronoise::json::psd(p)
}

/// The text view: the white level and the lines (the bins themselves are in CSV / JSON).
fn psd_table(p: &Psd, source: &str) -> String {
    let u = rate(p);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# one-sided Welch PSD of the rate of {}: {} segments of {} samples (Hann, 50 % overlap), {} bins of {} Hz, {} dof per bin, bands at {} %",
        render::clean(source),
        p.n_segments,
        p.segment_len,
        p.psd.len(),
        num(1.0 / (p.segment_len as f64 * p.tau0_s), 4),
        num(p.dof, 3),
        100.0 * p.confidence,
    );
    match &p.white {
        Some(w) => {
            let _ = writeln!(
                s,
                "white level {} ({} .. {}) ({u})^2/Hz over {} .. {} Hz ({} bins, {} dof)",
                num(w.psd.value, 4),
                num(w.psd.low, 4),
                num(w.psd.high, 4),
                num(w.f_low_hz, 3),
                num(w.f_high_hz, 3),
                w.n_bins,
                num(w.dof, 4),
            );
            let _ = writeln!(
                s,
                "noise density {} ({} .. {}) {u}/sqrt(Hz)",
                num(w.density.value, 4),
                num(w.density.low, 4),
                num(w.density.high, 4),
            );
            if let Some(n) = w.arw_deg_per_sqrt_h {
                let _ = writeln!(
                    s,
                    "  = N {} ({} .. {}) deg/sqrt(h)",
                    num(n.value, 4),
                    num(n.low, 4),
                    num(n.high, 4),
                );
            }
        }
        None => {
            let _ = writeln!(
                s,
                "white level: none (no two adjacent octaves of the spectrum agree within their bands)"
            );
        }
    }
    if p.lines.is_empty() {
        let _ = writeln!(s, "lines: none above the local background");
    } else {
        let rows: Vec<Vec<String>> = p
            .lines
            .iter()
            .map(|l| vec![num(l.frequency_hz, 5), num(l.amplitude, 4), num(l.ratio, 3)])
            .collect();
        s.push_str(&render::table(
            &[
                "line frequency_hz",
                &format!("amplitude {u}"),
                "peak / background",
            ],
            &rows,
        ));
    }
    s
}
