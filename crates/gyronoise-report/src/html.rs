//! The HTML renderer: one self-contained HTML5 document, inline CSS and SVG.

use crate::data::{CampaignOutcome, ReportData};
use crate::error::Error;
use crate::figures::{allan_figure, allan_sweep_figure, run_label, sweep_figure};
use crate::fmt::{esc, is_sci, num, opt, sci_forced_html, sci_html, short, short_html};
use crate::{ALLAN_FIGURE_SIZE, SWEEP_FIGURE_SIZE};
use gyronoise::manifest::RunAnalysis;
use gyronoise::model::{Coefficient, ModelFit, Term};
use gyronoise::read::{Format as FileFormat, InputKind, ReadOptions};
use gyronoise::sweep::CampaignFit;
use gyronoise::theory::{Arw, Cavity, Losses};
use gyronoise::units::{AngleUnit, RateUnit};
use gyronoise::{Curve, TauGrid};
use gyronoise_plot::{render_allan, render_sweep, Format};
use std::fmt::Write;

/// The style sheet, inline. System fonts only: nothing is fetched.
const CSS: &str = r#"
:root { --ink: #1b1f24; --muted: #57606a; --rule: #d0d7de; --bg-alt: #f6f8fa;
        --ok: #1a7f37; --bad: #b35900; --err: #cf222e; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: #fff;
       font: 15px/1.45 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", "Liberation Sans", sans-serif; }
main { max-width: 1080px; margin: 0 auto; padding: 24px 28px 48px; }
h1 { font-size: 1.7em; margin: 0 0 .2em; }
h2 { font-size: 1.3em; margin: 2em 0 .6em; padding-bottom: .2em; border-bottom: 2px solid var(--rule); }
h3 { font-size: 1.08em; margin: 1.8em 0 .4em; }
p { margin: .4em 0 .8em; }
.meta, .note, figcaption, p.tcap { color: var(--muted); }
.meta { margin: 0 0 1em; }
nav ol { margin: .3em 0 1em; padding-left: 1.4em; columns: 2; }
a { color: #0969da; text-decoration: none; }
a:hover { text-decoration: underline; }
.scroll { overflow-x: auto; margin: .5em 0 1em; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
p.tcap { margin: 1em 0 .3em; font-size: .92em; }
th, td { border: 1px solid var(--rule); padding: 3px 8px; vertical-align: top; }
th { background: var(--bg-alt); font-weight: 600; text-align: center; }
td.num { text-align: right; white-space: nowrap; }
td.text { text-align: left; }
td.hash, code { font-family: ui-monospace, "DejaVu Sans Mono", "Liberation Mono", monospace; font-size: .86em; }
td.hash { white-space: nowrap; font-size: .8em; }
td.mark { white-space: nowrap; }
tbody tr:nth-child(even) td { background: #fbfcfd; }
.ok { color: var(--ok); font-weight: 600; }
.bad { color: var(--bad); font-weight: 600; }
.na { color: var(--muted); }
.error { color: var(--err); }
ul.warnings { margin: .3em 0 1em; padding-left: 1.2em; }
ul.warnings li { color: var(--bad); }
figure.plot { margin: 1em 0 1.4em; }
figure.plot svg { display: block; width: 100%; max-width: 900px; height: auto; border: 1px solid var(--rule); }
figure.plot figcaption { font-size: .92em; max-width: 900px; margin-top: .3em; }
.figure-error { border: 1px dashed var(--err); padding: 1em; color: var(--err); max-width: 900px; }
dl.kv { display: grid; grid-template-columns: max-content 1fr; gap: 2px 16px; margin: .4em 0 1em; }
dl.kv dt { color: var(--muted); }
dl.kv dd { margin: 0; }
article.run { border-top: 1px solid var(--rule); margin-top: 1.6em; }
details { margin: .4em 0 1em; }
summary { cursor: pointer; color: #0969da; }
footer { margin-top: 3em; color: var(--muted); font-size: .9em; }
@media print {
  main { max-width: none; padding: 0; }
  figure.plot, table { break-inside: avoid; }
  article.run { break-before: page; }
  nav, summary { display: none; }
}
"#;

/// Renders the report as the bytes of one UTF-8 HTML5 document.
///
/// Figures that cannot be drawn (for example a run whose deviations are all zero) are
/// replaced by a box that says why; the rest of the report is still written.
///
/// # Errors
/// [`Error::Inconsistent`] when the data's runs and file digests do not match.
pub fn render_html(data: &ReportData) -> Result<Vec<u8>, Error> {
    if data.files.len() != data.analyses.len() {
        return Err(Error::Inconsistent(format!(
            "{} file digests for {} runs",
            data.files.len(),
            data.analyses.len()
        )));
    }
    let mut h = String::with_capacity(64 * 1024 * (2 + data.analyses.len()));
    let title = esc(&data.title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta name=\"generator\" content=\"gyronoise {}\">\n<title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n",
        esc(&data.provenance.version)
    );
    header(&mut h, data);
    runs_section(&mut h, data);
    sweep_section(&mut h, data);
    if data.manifest.cavity.is_some() {
        quantum_section(&mut h, data);
    }
    overlay_section(&mut h, data);
    details_section(&mut h, data);
    inputs_section(&mut h, data);
    if let Some(t) = &data.trend {
        let n = if data.manifest.cavity.is_some() { 7 } else { 6 };
        trend_section(&mut h, t, n);
    }
    let _ = write!(
        h,
        "<footer>Made by gyronoise {}. Units: a1, b0, b1/P in 1e-8 deg²/h; b1 in 1e-8 deg²/h·V; ARW N in deg/√h; \
         model coefficients with the rate in deg/h and τ in hours (docs/conventions.md §5).</footer>\n</main>\n</body>\n</html>\n",
        esc(&data.provenance.version)
    );
    Ok(h.into_bytes())
}

fn header(h: &mut String, data: &ReportData) {
    let _ = write!(
        h,
        "<header>\n<h1>{}</h1>\n<p class=\"meta\">",
        esc(&data.title)
    );
    let n_campaigns = data.campaigns.len();
    let _ = write!(
        h,
        "{} run{} in {} campaign{}; manifest <code>{}</code>; gyronoise {}",
        data.analyses.len(),
        plural(data.analyses.len()),
        n_campaigns,
        plural(n_campaigns),
        esc(&data.manifest.path.display().to_string()),
        esc(&data.provenance.version)
    );
    if let Some(t) = &data.provenance.generated {
        let _ = write!(h, "; generated {}", esc(t));
    }
    h.push_str("</p>\n</header>\n");
    h.push_str("<nav><strong>Contents</strong><ol>\n<li><a href=\"#runs\">Runs</a></li>\n<li><a href=\"#sweep\">Quantum and non-quantum ARW (a1 = b0 + b1/P)</a></li>\n");
    if data.manifest.cavity.is_some() {
        h.push_str("<li><a href=\"#quantum-limit\">Quantum limit</a></li>\n");
    }
    h.push_str("<li><a href=\"#allan\">Allan deviation of all runs</a></li>\n<li><a href=\"#run-details\">Runs in detail</a></li>\n<li><a href=\"#inputs\">Inputs and options</a></li>\n</ol></nav>\n");
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

fn td_num(s: impl AsRef<str>) -> String {
    format!("<td class=\"num\">{}</td>", s.as_ref())
}

fn td_text(s: impl AsRef<str>) -> String {
    format!("<td class=\"text\">{}</td>", s.as_ref())
}

/// `value ± stderr` in HTML (scientific with superscripts).
fn pm(value: f64, stderr: Option<f64>, sig: usize) -> String {
    match stderr {
        // The error in the value's notation, so that the two read together.
        Some(se) if se.is_finite() && is_sci(value) => {
            format!("{} ± {}", sci_html(value, sig), sci_forced_html(se, 2))
        }
        Some(se) if se.is_finite() => format!("{} ± {}", sci_html(value, sig), sci_html(se, 2)),
        _ => sci_html(value, sig),
    }
}

/// The resolved mark of a coefficient: (CSS class, text).
fn mark(c: &Coefficient) -> (&'static str, &'static str) {
    if c.value.is_none() {
        ("na", "not fitted")
    } else if c.fixed {
        ("na", "fixed (counting step)")
    } else if c.resolved {
        ("ok", "✓ resolved")
    } else if c.at_bound {
        ("bad", "✗ at bound (0)")
    } else {
        ("bad", "✗ not resolved")
    }
}

fn duration_h(a: &RunAnalysis) -> f64 {
    a.n_samples as f64 * a.curve.tau0_s / 3600.0
}

fn runs_section(h: &mut String, data: &ReportData) {
    h.push_str("<section id=\"runs\">\n<h2>1. Runs</h2>\n");
    h.push_str("<p class=\"tcap\">One record per run; a1 from the fit of the noise model (eq. 1) to its Allan variance, in 1e-8 deg²/h; ARW N = √a1.</p>\n<div class=\"scroll\"><table id=\"run-table\">\n");
    h.push_str("<thead><tr><th>#</th><th>campaign</th><th>I (mA)</th><th>P (V)</th><th>file</th><th>samples</th><th>τ0 (s)</th><th>length (h)</th><th>a1 (1e-8 deg²/h)</th><th>ARW N (deg/√h)</th><th>a1 status</th><th>fit warnings</th></tr></thead>\n<tbody>\n");
    for (k, a) in data.analyses.iter().enumerate() {
        let (a1, a1se) = a.fit.a1_paper_units();
        let (cls, txt) = mark(&a.fit.coefficients[1]);
        let n_w = a.fit.warnings.len();
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{}{}{}{}<td class=\"text mark {cls}\">{txt}</td>{}</tr>",
            td_num(format!("<a href=\"#run-{}\">{}</a>", k + 1, k + 1)),
            td_text(esc(&a.run.campaign)),
            td_num(short(a.run.current_ma, 6)),
            td_num(short(a.run.intensity, 6)),
            td_text(format!(
                "<code>{}</code>",
                esc(&a.run.file_as_written.display().to_string())
            )),
            td_num(a.n_samples.to_string()),
            td_num(short(a.curve.tau0_s, 6)),
            td_num(num(duration_h(a), 4)),
            td_num(pm(a1, Some(a1se), 5)),
            td_num(
                a.fit
                    .terms
                    .arw_deg_per_sqrt_h
                    .value
                    .map_or("–".into(), |v| sci_html(v, 4))
            ),
            td_num(if n_w == 0 {
                "none".to_string()
            } else {
                format!("<a href=\"#run-{}\" class=\"bad\">{n_w}</a>", k + 1)
            }),
        );
    }
    h.push_str("</tbody></table></div>\n</section>\n");
}

/// Distinct currents of the fitted campaigns, ascending.
fn currents(fits: &[&CampaignFit]) -> Vec<f64> {
    let mut cs: Vec<f64> = fits
        .iter()
        .flat_map(|c| c.runs.iter().map(|r| r.current_ma))
        .collect();
    cs.sort_by(f64::total_cmp);
    cs.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    cs
}

fn same_current(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

fn sweep_section(h: &mut String, data: &ReportData) {
    h.push_str("<section id=\"sweep\">\n<h2>2. Quantum and non-quantum ARW: a1 = b0 + b1/P</h2>\n");
    h.push_str("<p>Per campaign, the runs' a1 are fitted by least squares against the inverse detected intensity 1/P (eq. 10): b0 is the non-quantum part a1e, b1/P the quantum part a1q at each current. P and b1 compare only within a campaign (the detection gain changes between campaigns); b0 compares across campaigns. Error is the paper's fitting error √(Σ(a1<sub>fit</sub> − a1)²/n).</p>\n");
    let fits = data.fitted();
    for c in &data.campaigns {
        if let CampaignOutcome::Failed { name, error } = c {
            let _ = writeln!(
                h,
                "<p class=\"error\">Campaign <strong>{}</strong> could not be fitted: {}</p>",
                esc(name),
                esc(error)
            );
        }
    }
    if fits.is_empty() {
        h.push_str("<p class=\"error\">No campaign could be fitted.</p>\n</section>\n");
        return;
    }
    // Table 2 of the paper: b0, b1/P at each current, Error.
    let cs = currents(&fits);
    h.push_str("<p class=\"tcap\">Table 2 layout: the fit of a1 = b0 + b1/P per campaign; all values in 1e-8 deg²/h.</p>\n<div class=\"scroll\"><table id=\"table2\">\n<thead><tr><th rowspan=\"2\">campaign</th><th rowspan=\"2\">b0</th>");
    let _ = write!(
        h,
        "<th colspan=\"{}\">b1/P at discharge current I (mA)</th><th rowspan=\"2\">Error</th></tr>\n<tr>",
        cs.len()
    );
    for i in &cs {
        let _ = write!(h, "<th>{}</th>", short(*i, 6));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for c in &fits {
        let _ = write!(
            h,
            "<tr>{}{}",
            td_text(esc(&c.name)),
            td_num(format!("{:.4}", c.b0).replace('-', "−"))
        );
        for i in &cs {
            let vals: Vec<String> = c
                .runs
                .iter()
                .filter(|r| same_current(r.current_ma, *i))
                .map(|r| format!("{:.4}", r.b1_over_p).replace('-', "−"))
                .collect();
            h.push_str(&td_num(vals.join("<br>")));
        }
        let _ = writeln!(h, "{}</tr>", td_num(format!("{:.5}", c.error)));
    }
    h.push_str("</tbody></table></div>\n");

    // Parameters with uncertainties.
    let how = if fits.iter().any(|c| c.weighted) {
        "runs weighted by their a1 uncertainty; normal 95 % intervals"
    } else {
        "ordinary least squares; errors from the residual scatter, Student-t 95 % intervals"
    };
    let _ = write!(h, "<p class=\"tcap\">Fitted parameters with standard errors and 95 % intervals ({how}); b0 in 1e-8 deg²/h, b1 in 1e-8 deg²/h·V.</p>\n<div class=\"scroll\"><table id=\"sweep-params\">\n<thead><tr><th>campaign</th><th>runs</th><th>b0 ± s.e.</th><th>b0 95 % interval</th><th>b1 ± s.e.</th><th>b1 95 % interval</th><th>corr(b0, b1)</th><th>R²</th><th>Error</th></tr></thead>\n<tbody>\n");
    for c in &fits {
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{}{}{}</tr>",
            td_text(esc(&c.name)),
            td_num(c.runs.len().to_string()),
            td_num(pm(c.b0, Some(c.b0_stderr), 6)),
            td_num(format!(
                "{} … {}",
                sci_html(c.b0_ci95.0, 5),
                sci_html(c.b0_ci95.1, 5)
            )),
            td_num(pm(c.b1, Some(c.b1_stderr), 6)),
            td_num(format!(
                "{} … {}",
                sci_html(c.b1_ci95.0, 5),
                sci_html(c.b1_ci95.1, 5)
            )),
            td_num(sci_html(c.b0_b1_correlation, 3)),
            td_num(format!("{:.5}", c.r_squared)),
            td_num(format!("{:.5}", c.error)),
        );
    }
    h.push_str("</tbody></table></div>\n");

    // Per run: measured, fitted, quantum part and share.
    h.push_str("<p class=\"tcap\">Each run in its campaign's fit; a1, fitted a1 and b1/P in 1e-8 deg²/h; the quantum share is (b1/P)/a1.</p>\n<div class=\"scroll\"><table id=\"sweep-runs\">\n<thead><tr><th>campaign</th><th>I (mA)</th><th>P (V)</th><th>1/P (1/V)</th><th>a1 measured</th><th>a1 fitted</th><th>residual</th><th>b1/P (quantum)</th><th>quantum share</th></tr></thead>\n<tbody>\n");
    for c in &fits {
        for r in &c.runs {
            let _ = writeln!(
                h,
                "<tr>{}{}{}{}{}{}{}{}{}</tr>",
                td_text(esc(&c.name)),
                td_num(short(r.current_ma, 6)),
                td_num(short(r.intensity, 6)),
                td_num(num(1.0 / r.intensity, 5)),
                td_num(pm(r.a1, r.a1_stderr, 6)),
                td_num(format!("{:.4}", r.a1_fit)),
                td_num(format!("{:+.4}", r.a1 - r.a1_fit).replace('-', "−")),
                td_num(format!("{:.4}", r.b1_over_p).replace('-', "−")),
                td_num(format!("{:.1} %", 100.0 * r.quantum_share).replace('-', "−")),
            );
        }
    }
    h.push_str("</tbody></table></div>\n");
    // The library's sweep warnings name their campaign.
    let warnings: Vec<String> = fits
        .iter()
        .flat_map(|c| c.warnings.iter().map(|w| esc(w)))
        .collect();
    warning_list(h, &warnings);
    let owned: Vec<CampaignFit> = fits.iter().map(|c| (*c).clone()).collect();
    let fig = sweep_figure(&owned, Some("a1 versus 1/P with the fitted line".into()));
    let caption = "a1 against the inverse detected intensity 1/P, one panel per campaign, with the fitted line a1 = b0 + b1/P; the intercept at 1/P = 0 is b0, the non-quantum part.";
    figure_html(
        h,
        "fig-sweep",
        render_sweep(&fig.figure, Format::Svg, SWEEP_FIGURE_SIZE),
        &fig.notes,
        caption,
    );
    h.push_str("</section>\n");
}

fn warning_list(h: &mut String, warnings_html: &[String]) {
    if warnings_html.is_empty() {
        return;
    }
    h.push_str("<ul class=\"warnings\">\n");
    for w in warnings_html {
        let _ = writeln!(h, "<li>warning: {w}</li>");
    }
    h.push_str("</ul>\n");
}

/// A figure (inline SVG) or a box saying why it is missing.
fn figure_html(
    h: &mut String,
    id: &str,
    svg: Result<Vec<u8>, gyronoise_plot::PlotError>,
    notes: &[String],
    caption: &str,
) {
    match svg {
        Ok(bytes) => {
            let svg = String::from_utf8_lossy(&bytes);
            let _ = write!(
                h,
                "<figure class=\"plot\" id=\"{}\">\n{}",
                esc(id),
                svg.trim_end()
            );
            let _ = write!(h, "\n<figcaption>{caption}");
            for n in notes {
                let _ = write!(h, " <span class=\"bad\">Note: {}.</span>", esc(n));
            }
            h.push_str("</figcaption>\n</figure>\n");
        }
        Err(e) => {
            let _ = writeln!(
                h,
                "<div class=\"figure-error\" id=\"{}\">Figure not drawn: {}</div>",
                esc(id),
                esc(&e.to_string())
            );
        }
    }
}

fn losses_text(l: Losses) -> String {
    match l {
        Losses::Loss(g) => format!("round-trip loss Γ = {}", short(g, 6)),
        Losses::QFactor(q) => format!("quality factor Q = {}", short_html(q, 6)),
    }
}

fn cavity_list(h: &mut String, c: &Cavity) {
    let _ = writeln!(
        h,
        "<dl class=\"kv\"><dt>modes</dt><dd>{} ({})</dd><dt>scale factor K</dt><dd>{} pulses/rad</dd>\
         <dt>round-trip path L</dt><dd>{} m</dd><dt>losses</dt><dd>{}</dd><dt>power per mode P0</dt><dd>{} W</dd>\
         <dt>laser frequency ν</dt><dd>{} Hz (λ = {} nm)</dd></dl>",
        c.modes,
        if c.modes == 2 { "eq. 6" } else { "eqs. 8, 9" },
        short_html(c.scale_factor_per_rad, 6),
        short(c.path_length_m, 6),
        losses_text(c.losses),
        short(c.power_w, 6),
        short_html(c.frequency_hz, 6),
        short(gyronoise::units::SPEED_OF_LIGHT_M_PER_S / c.frequency_hz * 1e9, 6),
    );
}

fn quantum_section(h: &mut String, data: &ReportData) {
    h.push_str("<section id=\"quantum-limit\">\n<h2>3. Quantum limit</h2>\n");
    let Some(cavity) = &data.manifest.cavity else {
        return;
    };
    h.push_str("<p>The quantum-limited ARW from the cavity parameters of the manifest's <code>[cavity]</code> table (spontaneous emission, docs/conventions.md §7), against the quantum part b1/P measured at each current.</p>\n");
    cavity_list(h, cavity);
    let arw: &Arw = match &data.quantum_limit {
        Some(Ok(a)) => a,
        Some(Err(e)) => {
            let _ = writeln!(
                h,
                "<p class=\"error\">The quantum limit could not be computed: {}</p>\n</section>",
                esc(e)
            );
            return;
        }
        None => return,
    };
    let _ = writeln!(
        h,
        "<p id=\"quantum-theory\">Theory: √a1q = <strong>{} deg/√h</strong> ({} rad/√s), a1q = <strong>{}×10<sup>−8</sup> deg²/h</strong> at P0 = {} W.</p>",
        sci_html(arw.arw_deg_per_sqrt_h, 3),
        sci_html(arw.arw_rad_per_sqrt_s, 3),
        num(arw.a1_1e8_deg2_per_h, 4),
        short(cavity.power_w, 6)
    );
    let fits = data.fitted();
    if fits.is_empty() {
        h.push_str("<p class=\"error\">No campaign was fitted, so there is no measured quantum part to compare.</p>\n</section>\n");
        return;
    }
    h.push_str("<p class=\"tcap\">Measured quantum part b1/P (with the standard error of b1 carried to b1/P) against the theoretical a1q; 1e-8 deg²/h.</p>\n<div class=\"scroll\"><table id=\"quantum-table\">\n<thead><tr><th>campaign</th><th>I (mA)</th><th>P (V)</th><th>b1/P measured</th><th>a1q theory</th><th>measured / theory</th></tr></thead>\n<tbody>\n");
    for c in &fits {
        for r in &c.runs {
            let _ = writeln!(
                h,
                "<tr>{}{}{}{}{}{}</tr>",
                td_text(esc(&c.name)),
                td_num(short(r.current_ma, 6)),
                td_num(short(r.intensity, 6)),
                td_num(
                    format!("{:.4} ± {}", r.b1_over_p, num(c.b1_stderr / r.intensity, 2))
                        .replace('-', "−")
                ),
                td_num(num(arw.a1_1e8_deg2_per_h, 4)),
                td_num(format!("{:.2}", r.b1_over_p / arw.a1_1e8_deg2_per_h).replace('-', "−")),
            );
        }
    }
    h.push_str("</tbody></table></div>\n");
    let _ = writeln!(
        h,
        "<p class=\"note\">The theory is evaluated at the stated power per mode P0 = {} W. The manifest gives the detected intensity P in volts, which is not converted to P0, so the theory compares with the run whose current gives that power; the measured b1/P falls as 1/P across the currents.</p>",
        short(cavity.power_w, 6)
    );
    h.push_str("</section>\n");
}

fn overlay_section(h: &mut String, data: &ReportData) {
    let n = if data.manifest.cavity.is_some() { 4 } else { 3 };
    let _ = writeln!(
        h,
        "<section id=\"allan\">\n<h2>{n}. Allan deviation of all runs</h2>"
    );
    for (ci, c) in data.campaigns.iter().enumerate() {
        let name = c.name();
        let runs: Vec<&RunAnalysis> = data
            .analyses
            .iter()
            .filter(|a| a.run.campaign == name)
            .collect();
        let title = format!("Campaign {name}: Allan deviation of {} runs", runs.len());
        let id = format!("fig-allan-campaign-{}", ci + 1);
        match allan_sweep_figure(&runs, Some(title)) {
            Ok(fig) => {
                let est = runs.first().map_or("", |a| a.curve.estimator.name());
                let bars = if runs.iter().any(|a| has_intervals(&a.curve)) {
                    ", with confidence bars where known"
                } else {
                    " (the curves carry no confidence intervals)"
                };
                let caption = format!(
                    "Campaign {}: the {} deviation of each run against the averaging time τ{bars}. Lower curves at short τ mean less angle random walk.",
                    esc(name),
                    estimator_title(est)
                );
                figure_html(
                    h,
                    &id,
                    render_allan(&fig.figure, Format::Svg, ALLAN_FIGURE_SIZE),
                    &fig.notes,
                    &caption,
                );
            }
            Err(e) => {
                let _ = writeln!(
                    h,
                    "<div class=\"figure-error\" id=\"{id}\">Figure not drawn: {}</div>",
                    esc(&e.to_string())
                );
            }
        }
    }
    h.push_str("</section>\n");
}

fn estimator_title(name: &str) -> &'static str {
    match name {
        "oavar" => "overlapping Allan",
        "avar" => "non-overlapping Allan",
        "classical" => "classical (sample)",
        _ => "Allan",
    }
}

fn details_section(h: &mut String, data: &ReportData) {
    let n = if data.manifest.cavity.is_some() { 5 } else { 4 };
    let _ = writeln!(
        h,
        "<section id=\"run-details\">\n<h2>{n}. Runs in detail</h2>"
    );
    h.push_str("<p>For each run: the Allan deviation with the fitted noise model σ²(τ) = a0 + a1/τ + a2/τ² + a3·τ + a4·τ² (rate in deg/h, τ in hours), each term's asymptote and the fit's τ range shaded; the coefficients with standard errors. A coefficient is <span class=\"ok\">resolved</span> when it is off the non-negativity bound and its 95 % interval excludes zero.</p>\n");
    for (k, a) in data.analyses.iter().enumerate() {
        run_article(h, k, a, data.respell);
    }
    h.push_str("</section>\n");
}

fn run_article(h: &mut String, k: usize, a: &RunAnalysis, respell: fn(&str) -> String) {
    let label = run_label(a);
    let _ = writeln!(
        h,
        "<article class=\"run\" id=\"run-{}\">\n<h3>Run {}: {}, P = {} V</h3>",
        k + 1,
        k + 1,
        esc(&label),
        short(a.run.intensity, 6)
    );
    let _ = writeln!(
        h,
        "<p class=\"meta\"><code>{}</code>: {} samples at τ0 = {} s ({} h); {} deviation, rate in {}.</p>",
        esc(&a.run.file_as_written.display().to_string()),
        a.n_samples,
        short(a.curve.tau0_s, 6),
        num(duration_h(a), 4),
        estimator_title(a.curve.estimator.name()),
        esc(a.curve.unit.rate_label())
    );
    let fig = allan_figure(
        &label,
        &a.curve,
        Some(&a.fit),
        Some(format!("Run {}: {label}", k + 1)),
    );
    let caption = format!(
        "Run {}: {} deviation{} with the fitted model (τ range of the fit shaded, {} … {} s).",
        k + 1,
        estimator_title(a.curve.estimator.name()),
        if has_intervals(&a.curve) {
            " and its confidence intervals"
        } else {
            ""
        },
        short(a.fit.tau_range_s.0, 6),
        short(a.fit.tau_range_s.1, 6)
    );
    figure_html(
        h,
        &format!("fig-run-{}", k + 1),
        render_allan(&fig.figure, Format::Svg, ALLAN_FIGURE_SIZE),
        &fig.notes,
        &caption,
    );
    fit_tables(h, &a.fit, k + 1);
    let warnings: Vec<String> = a
        .fit
        .warnings
        .iter()
        .map(|w| esc(&respell(&w.to_string())))
        .collect();
    warning_list(h, &warnings);
    curve_details(h, &a.curve);
    h.push_str("</article>\n");
}

fn fit_tables(h: &mut String, f: &ModelFit, run: usize) {
    // With the non-negativity constraint a coefficient cannot be below zero, so its
    // interval starts at zero at the lowest.
    let floor = if f.nonneg { 0.0 } else { f64::NEG_INFINITY };
    let _ = writeln!(
        h,
        "<p>Fit over τ = {} … {} s ({} points), weighting {}, {}, reduced χ² = {}.</p>",
        short(f.tau_range_s.0, 6),
        short(f.tau_range_s.1, 6),
        f.n_points,
        f.weighting.description(),
        if f.nonneg {
            "coefficients constrained non-negative"
        } else {
            "unconstrained"
        },
        num(f.reduced_chi2, 3)
    );
    let _ = writeln!(
        h,
        "<p class=\"tcap\">Coefficients of eq. 1 (rate in deg/h, τ in hours).</p>\n<div class=\"scroll\"><table class=\"fit\" id=\"fit-run-{run}\">\n<thead><tr><th>coefficient</th><th>term</th><th>value ± s.e.</th><th>unit</th><th>95 % interval</th><th>resolved</th></tr></thead>\n<tbody>"
    );
    for term in Term::ALL {
        let c = f.coefficients[term.index()];
        let (cls, txt) = mark(&c);
        let (value, interval) = match c.value {
            Some(v) => (
                pm(v, c.stderr, 5),
                c.stderr.filter(|s| s.is_finite()).map_or("–".into(), |s| {
                    let z = gyronoise::model::RESOLVED_Z;
                    format!(
                        "{} … {}",
                        sci_html((v - z * s).max(floor), 3),
                        sci_html(v + z * s, 3)
                    )
                }),
            ),
            None => ("–".to_string(), "–".to_string()),
        };
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}<td class=\"text mark {cls}\">{txt}</td></tr>",
            td_text(term.coefficient_name()),
            td_text(esc(term.meaning())),
            td_num(value),
            td_text(unit_html(term.coefficient_unit())),
            td_num(interval),
        );
    }
    h.push_str("</tbody></table></div>\n");
    extra_terms_table(h, f, run);
    match f.adequacy {
        Some(a) => {
            let _ = writeln!(
                h,
                "<p class=\"adequacy\">Model adequacy: χ² = {} on {} degrees of freedom, p = {} ({} reference): <span class=\"mark {}\">{}</span> at the {} % level{}.</p>",
                num(a.statistic, 4),
                a.dof,
                num(a.p_value, 3),
                a.reference.name(),
                if a.verdict == gyronoise::model::Verdict::Adequate { "ok" } else { "bad" },
                a.verdict.name(),
                100.0 * gyronoise::model::ADEQUACY_LEVEL,
                if a.verdict == gyronoise::model::Verdict::Rejected {
                    ": no coefficient is resolved"
                } else {
                    ""
                },
            );
        }
        None => h.push_str("<p class=\"adequacy\">Model adequacy: not tested (overlapping Allan variance only).</p>\n"),
    }
    let t = &f.terms;
    let rows = [
        ("N", "angle random walk", t.arw_deg_per_sqrt_h, "deg/√h"),
        (
            "B",
            "bias instability",
            t.bias_instability_deg_per_h,
            "deg/h",
        ),
        ("Q", "quantization", t.quantization_deg, "deg"),
        (
            "K",
            "rate random walk",
            t.rate_random_walk_deg_per_h_per_sqrt_h,
            "deg/h/√h",
        ),
        ("R", "rate ramp", t.rate_ramp_deg_per_h2, "deg/h²"),
    ];
    let _ = writeln!(
        h,
        "<p class=\"tcap\">IEEE noise terms implied by the coefficients (docs/conventions.md §5).</p>\n<div class=\"scroll\"><table class=\"terms\" id=\"terms-run-{run}\">\n<thead><tr><th>term</th><th>value ± s.e.</th><th>unit</th></tr></thead>\n<tbody>"
    );
    for (sym, name, term, unit) in rows {
        let v = match term.value {
            Some(v) => pm(v, term.stderr, 4),
            None => "–".into(),
        };
        let _ = writeln!(
            h,
            "<tr>{}{}{}</tr>",
            td_text(format!("{sym} ({name})")),
            td_num(v),
            td_text(unit)
        );
    }
    h.push_str("</tbody></table></div>\n");
}

/// docs/conventions.md §5 unit text with superscripts: "(deg/h)^2/h^2" -> "(deg/h)²/h²".
fn unit_html(u: &str) -> String {
    esc(u).replace("^2", "²")
}

/// Whether any point of the curve carries a confidence bound.
fn has_intervals(c: &Curve) -> bool {
    c.points
        .iter()
        .any(|p| p.ci_low.is_some() || p.ci_high.is_some())
}

fn curve_details(h: &mut String, c: &Curve) {
    let has_ci = has_intervals(c) || c.points.iter().any(|p| p.edf.is_some());
    let unit = esc(c.unit.rate_label());
    let _ = write!(
        h,
        "<details><summary>The {} points of the curve</summary>\n<div class=\"scroll\"><table class=\"curve\">\n<thead><tr><th>m</th><th>τ (s)</th><th>deviation ({unit})</th><th>terms</th>",
        c.points.len()
    );
    if has_ci {
        let _ = write!(
            h,
            "<th>edf</th><th>noise α</th><th>interval low ({unit})</th><th>interval high ({unit})</th>"
        );
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for p in &c.points {
        let _ = write!(
            h,
            "<tr>{}{}{}{}",
            td_num(p.m.to_string()),
            td_num(short(p.tau_s, 6)),
            td_num(sci_html(p.deviation, 5)),
            td_num(p.n_terms.to_string())
        );
        if has_ci {
            let _ = write!(
                h,
                "{}{}{}{}",
                td_num(opt(p.edf, 4)),
                td_num(
                    p.alpha
                        .map_or("–".into(), |a| a.to_string().replace('-', "−"))
                ),
                td_num(p.ci_low.map_or("–".into(), |v| sci_html(v, 4))),
                td_num(p.ci_high.map_or("–".into(), |v| sci_html(v, 4))),
            );
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table></div></details>\n");
}

fn grid_text(g: &TauGrid) -> String {
    match g {
        TauGrid::Octave => "octave (m = 1, 2, 4, 8, …)".into(),
        TauGrid::Decade => "decade (m = 1, 2, 4, 10, 20, 40, …)".into(),
        TauGrid::PerDecade(n) => format!("{n} points per decade"),
        TauGrid::All => "every m".into(),
        TauGrid::List(v) => format!(
            "τ = {} s",
            v.iter().map(|t| num(*t, 6)).collect::<Vec<_>>().join(", ")
        ),
    }
}

fn rate_unit_text(u: RateUnit) -> &'static str {
    match u {
        RateUnit::DegPerHour => "deg/h",
        RateUnit::DegPerSecond => "deg/s",
        RateUnit::RadPerSecond => "rad/s",
        RateUnit::ArcsecPerSecond => "arcsec/s",
        RateUnit::MilliradPerSecond => "mrad/s",
        RateUnit::Rpm => "rpm",
        RateUnit::None => "none",
    }
}

fn angle_unit_text(u: AngleUnit) -> &'static str {
    match u {
        AngleUnit::Deg => "deg",
        AngleUnit::Rad => "rad",
        AngleUnit::Arcsec => "arcsec",
        AngleUnit::None => "none",
    }
}

fn input_text(k: InputKind) -> String {
    match k {
        InputKind::Counts {
            scale_factor_per_rad,
        } => format!("counts, K = {} pulses/rad", short(scale_factor_per_rad, 6)),
        InputKind::Rate(u) => format!("rate in {}", rate_unit_text(u)),
        InputKind::Angle(u) => format!("angle in {}", angle_unit_text(u)),
    }
}

fn format_text(f: FileFormat) -> &'static str {
    match f {
        FileFormat::Text => "text",
        FileFormat::F64 => "f64 (little-endian)",
        FileFormat::F32 => "f32 (little-endian)",
        FileFormat::I32 => "i32 (little-endian)",
        FileFormat::I64 => "i64 (little-endian)",
    }
}

fn read_text(r: &ReadOptions) -> String {
    let mut s = format!(
        "{}; {}; τ0 = {} s",
        format_text(r.format),
        input_text(r.input),
        short(r.tau0_s, 6)
    );
    if r.format == FileFormat::Text {
        let _ = write!(s, "; column {}", r.column);
        if r.decimal_comma {
            s.push_str("; decimal comma");
        }
    }
    s
}

fn inputs_section(h: &mut String, data: &ReportData) {
    let n = if data.manifest.cavity.is_some() { 6 } else { 5 };
    let _ = writeln!(
        h,
        "<section id=\"inputs\">\n<h2>{n}. Inputs and options</h2>"
    );
    h.push_str("<p>What this report was made from, so that it can be traced and repeated.</p>\n");
    let m = &data.manifest_file;
    let _ = writeln!(
        h,
        "<dl class=\"kv\"><dt>manifest</dt><dd><code>{}</code>, {} bytes, SHA-256 <code>{}</code></dd></dl>",
        esc(&data.manifest.path.display().to_string()),
        m.size_bytes,
        esc(&m.sha256_hex)
    );
    h.push_str("<p class=\"tcap\">Data files, as named in the manifest (relative to its folder).</p>\n<div class=\"scroll\"><table id=\"input-files\">\n<thead><tr><th>#</th><th>file</th><th>bytes</th><th>SHA-256</th><th>samples</th><th>read as</th></tr></thead>\n<tbody>\n");
    for (k, (a, d)) in data.analyses.iter().zip(&data.files).enumerate() {
        let _ = writeln!(
            h,
            "<tr>{}{}{}<td class=\"hash\">{}</td>{}{}</tr>",
            td_num((k + 1).to_string()),
            td_text(format!(
                "<code>{}</code>",
                esc(&a.run.file_as_written.display().to_string())
            )),
            td_num(d.size_bytes.to_string()),
            esc(&d.sha256_hex),
            td_num(a.n_samples.to_string()),
            td_text(esc(&read_text(&a.run.read))),
        );
    }
    h.push_str("</tbody></table></div>\n");
    let o = &data.options;
    let f = &o.fit;
    let mut terms: Vec<&str> = f.terms.names();
    if f.terms.auto {
        terms.push("(Gauss–Markov and sine added when needed)");
    }
    let _ = writeln!(
        h,
        "<h3>Analysis options</h3>\n<dl class=\"kv\" id=\"analysis-options\"><dt>estimator</dt><dd>{} ({})</dd><dt>τ grid</dt><dd>{}</dd>\
         <dt>fitted terms</dt><dd>{}</dd><dt>fit weighting</dt><dd>{}</dd><dt>non-negative</dt><dd>{}</dd>\
         <dt>fit τ range</dt><dd>{} … {}</dd><dt>sweep fit</dt><dd>{}</dd></dl>",
        esc(o.estimator.name()),
        estimator_title(o.estimator.name()),
        esc(&grid_text(&o.grid)),
        terms.join(", "),
        f.weighting.name(),
        if f.nonneg { "yes" } else { "no" },
        f.tau_min_s.map_or("smallest τ of the grid".into(), |t| format!("{} s", num(t, 6))),
        f.tau_max_s.map_or("largest τ with m ≤ N/8".into(), |t| format!("{} s", num(t, 6))),
        if data.sweep_options.weight_by_a1_uncertainty {
            "weighted by each run's a1 uncertainty"
        } else {
            "ordinary least squares"
        },
    );
    let p = &data.provenance;
    let _ = write!(
        h,
        "<h3>Program</h3>\n<dl class=\"kv\" id=\"program\"><dt>gyronoise</dt><dd>{}</dd>",
        esc(&p.version)
    );
    if let Some(c) = &p.command_line {
        let _ = write!(h, "<dt>command line</dt><dd><code>{}</code></dd>", esc(c));
    }
    if let Some(t) = &p.generated {
        let _ = write!(h, "<dt>generated</dt><dd>{}</dd>", esc(t));
    }
    h.push_str("</dl>\n</section>\n");
}

/// The gyro's campaigns from the results store: b0 and b1 with standard errors by date,
/// and the trend figure.
fn trend_section(h: &mut String, t: &gyronoise_store::Trend, n: usize) {
    let _ = writeln!(
        h,
        "<section id=\"trend\">\n<h2>{n}. Trend of gyro {} across campaigns</h2>",
        esc(&t.gyro)
    );
    h.push_str("<p>Every campaign of this gyro in the results store (its latest analysis), by date: b0, the non-quantum ARW, compares across campaigns; b1 compares only where the detection gain is unchanged. ± is one standard error.</p>\n");
    if t.campaigns.is_empty() {
        h.push_str("<p class=\"error\">The store has no campaign of this gyro.</p>\n</section>\n");
        return;
    }
    h.push_str("<div class=\"scroll\"><table>\n<thead><tr><th>date</th><th>campaign</th><th>b0 (1e-8 deg²/h)</th><th>b1 (1e-8 deg²/h·V)</th><th>N</th><th>Error</th><th>R²</th></tr></thead>\n<tbody>\n");
    let or_dash = |v: Option<f64>| v.map_or_else(|| "–".to_string(), |v| num(v, 4));
    for c in &t.campaigns {
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}{}{}{}</tr>",
            td_text(esc(&c.date)),
            td_text(esc(&c.campaign)),
            td_num(c.b0.map_or_else(|| "–".into(), |v| pm(v, c.b0_stderr, 4))),
            td_num(c.b1.map_or_else(|| "–".into(), |v| pm(v, c.b1_stderr, 4))),
            td_num(c.n_runs.to_string()),
            td_num(or_dash(c.error)),
            td_num(or_dash(c.r_squared)),
        );
    }
    h.push_str("</tbody></table></div>\n");
    let fig = crate::figures::trend_figure(t, None);
    figure_html(
        h,
        "trend-figure",
        gyronoise_plot::render_trend(&fig, gyronoise_plot::Format::Svg, crate::SWEEP_FIGURE_SIZE),
        &[],
        &format!(
            "b0 and b1 of gyro {} against the campaign date, with one-standard-error bars.",
            esc(&t.gyro)
        ),
    );
    h.push_str("</section>\n");
}

/// One row of the extra terms' table: term, parameter, value, stderr, unit, resolved.
type ExtraRow = (String, &'static str, f64, Option<f64>, &'static str, bool);

/// The fitted Markov and sinusoidal terms (IEEE Std 952-1997 Annex C.6, C.7), when any.
fn extra_terms_table(h: &mut String, f: &ModelFit, run: usize) {
    if f.markov.is_none() && f.sinusoid.is_none() {
        return;
    }
    let _ = writeln!(
        h,
        "<p class=\"tcap\">Terms beside eq. 1 (N and B above stay the white and flicker levels of a1 and a0).</p>\n<div class=\"scroll\"><table class=\"fit\" id=\"extra-run-{run}\">\n<thead><tr><th>term</th><th>parameter</th><th>value ± s.e.</th><th>unit</th><th>resolved</th></tr></thead>\n<tbody>"
    );
    let mark = |resolved: bool| {
        if resolved {
            ("ok", "yes")
        } else {
            ("bad", "no")
        }
    };
    let mut rows: Vec<ExtraRow> = Vec::new();
    if let Some(k) = f.markov {
        let name = format!(
            "Gauss–Markov{}",
            if k.added {
                " (added by the model choice)"
            } else {
                ""
            }
        );
        rows.push((
            name.clone(),
            "q<sub>c</sub>",
            k.q_c_deg_per_h_per_sqrt_h,
            k.q_c_stderr,
            "deg/h/√h",
            k.resolved,
        ));
        rows.push((
            name,
            "T<sub>c</sub>",
            k.t_c_s,
            k.t_c_s_stderr,
            "s",
            k.resolved,
        ));
    }
    if let Some(s) = f.sinusoid {
        let name = format!(
            "sinusoid{}",
            if s.added {
                " (added by the model choice)"
            } else {
                ""
            }
        );
        rows.push((
            name.clone(),
            "Ω<sub>0</sub>",
            s.amplitude_deg_per_h,
            s.amplitude_stderr,
            "deg/h",
            s.resolved,
        ));
        rows.push((
            name,
            "f<sub>0</sub>",
            s.f_hz,
            s.f_hz_stderr,
            "Hz",
            s.resolved,
        ));
    }
    for (name, param, v, se, unit, resolved) in rows {
        let (cls, txt) = mark(resolved);
        let _ = writeln!(
            h,
            "<tr>{}{}{}{}<td class=\"text mark {cls}\">{txt}</td></tr>",
            td_text(esc(&name)),
            td_text(param),
            td_num(pm(v, se, 4)),
            td_text(unit),
        );
    }
    h.push_str("</tbody></table></div>\n");
}
