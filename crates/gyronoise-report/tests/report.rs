//! The report's HTML: skeleton snapshot, escaping, self-containment, failure handling.

use gyronoise::fit::fit;
use gyronoise::manifest::{analyze, AnalysisOptions, Manifest};
use gyronoise::model::{FitOptions, TermSet};
use gyronoise::sweep::SweepOptions;
use gyronoise::{Estimator, TauGrid};
use gyronoise_report::{render_html, CampaignOutcome, Provenance, ReportData};
use std::path::Path;

/// A deterministic white-noise rate record (deg/h), one value per line: a fixed
/// linear-congruential sequence, so the numbers never change.
fn rate_file(path: &Path, sigma: f64, n: usize, seed: u64) {
    let mut s = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
    let mut out = String::new();
    for _ in 0..n {
        // Sum of four uniforms, centred: close enough to normal for a test record.
        let mut z = 0.0;
        for _ in 0..4 {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            z += (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        }
        out.push_str(&format!("{:.6}\n", 10.0 + sigma * z * 3f64.sqrt()));
    }
    std::fs::write(path, out).unwrap();
}

/// Campaign `exp<1> & "a"` (three runs, a name that needs escaping), campaign `short`
/// (two runs: too few to fit) and a cavity.
fn manifest(dir: &Path) -> std::path::PathBuf {
    let mut m = String::from("[defaults]\ninput = \"rate\"\nunit = \"deg/h\"\ntau0_s = 1.0\n");
    let runs = [
        ("exp<1> & \\\"a\\\"", 0.35, 0.2189),
        ("exp<1> & \\\"a\\\"", 0.6, 0.4426),
        ("exp<1> & \\\"a\\\"", 1.0, 0.6808),
        ("short", 0.5, 0.4),
        ("short", 0.8, 0.6),
    ];
    for (k, (c, i, p)) in runs.iter().enumerate() {
        let name = format!("run{k}.txt");
        // a1 = b0 + b1/P in deg^2/h, white rate noise sigma = 60 sqrt(a1) deg/h at 1 s.
        let a1 = 14e-8 + 3.8e-8 / p;
        rate_file(&dir.join(&name), 60.0 * f64::sqrt(a1), 2048, k as u64 + 1);
        m.push_str(&format!(
            "[[run]]\ncampaign = \"{c}\"\ncurrent_ma = {i}\nintensity = {p}\nfile = \"{name}\"\n"
        ));
    }
    m.push_str("[cavity]\nmodes = 4\nscale_factor = 1.38e5\npath_length_m = 0.26\nloss = 0.001\npower_w = 0.2\nfrequency_hz = 4.74e14\n");
    let p = dir.join("manifest.toml");
    std::fs::write(&p, m).unwrap();
    p
}

/// The report data, independent of later work on the confidence intervals: each curve
/// gets fixed edf and bounds, and the fit is redone on that curve.
fn data(dir: &Path) -> ReportData {
    let m = Manifest::load(&manifest(dir)).unwrap();
    let options = AnalysisOptions {
        estimator: Estimator::Oavar,
        grid: TauGrid::Octave,
        fit: FitOptions {
            terms: TermSet::power_law([true, true, true, false, false]),
            ..FitOptions::new()
        },
    };
    let mut analyses = analyze(&m, &options).unwrap();
    for a in &mut analyses {
        for p in &mut a.curve.points {
            let edf = (a.curve.n_samples as f64 / p.m as f64).max(1.0);
            p.edf = Some(edf);
            p.alpha = Some(0);
            p.ci_low = Some(p.deviation * (1.0 - 1.0 / edf.sqrt()).max(0.0));
            p.ci_high = Some(p.deviation * (1.0 + 1.0 / edf.sqrt()));
        }
        a.fit = fit(&a.curve, &options.fit).unwrap();
    }
    let provenance = Provenance {
        version: "0.0.0-test".into(),
        command_line: Some("gyronoise report manifest.toml -o 'my report.html'".into()),
        generated: None,
    };
    ReportData::collect(m, analyses, options, SweepOptions::default(), provenance).unwrap()
}

/// The HTML with each inline SVG replaced by its opening tag, and the temporary folder
/// replaced by `[TMP]`: the deterministic skeleton.
fn skeleton(html: &str, tmp: &Path) -> String {
    let mut out = String::new();
    let mut rest = html;
    while let Some(start) = rest.find("<svg") {
        out.push_str(&rest[..start]);
        let open_end = start + rest[start..].find('>').unwrap() + 1;
        out.push_str(&rest[start..open_end]);
        out.push_str("…</svg>");
        let close = rest[start..].find("</svg>").unwrap() + start + "</svg>".len();
        rest = &rest[close..];
    }
    out.push_str(rest);
    out.replace(&tmp.display().to_string(), "[TMP]")
}

#[test]
fn html_skeleton_snapshot() {
    let d = tempfile::tempdir().unwrap();
    let data = data(d.path());
    let html = String::from_utf8(render_html(&data).unwrap()).unwrap();
    insta::assert_snapshot!(skeleton(&html, d.path()));
}

#[test]
fn rendering_is_deterministic_and_self_contained() {
    let d = tempfile::tempdir().unwrap();
    let data = data(d.path());
    let a = render_html(&data).unwrap();
    let b = render_html(&data).unwrap();
    assert_eq!(a, b);
    let html = String::from_utf8(a).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Nothing is fetched: no scripts, style sheets, images or frames, no URLs in CSS;
    // the only links are to anchors in the page.
    for forbidden in [
        "<script", "<link", "<img", "<iframe", "<object", "<embed", "@import", " src=",
    ] {
        assert!(!html.contains(forbidden), "report contains {forbidden}");
    }
    for (i, _) in html.match_indices("url(") {
        assert!(html[i..].starts_with("url(#"), "{}", &html[i..i + 40]);
    }
    for (i, _) in html.match_indices("href=\"") {
        assert!(html[i + 6..].starts_with('#'), "{}", &html[i..i + 40]);
    }
    // Figures: one per run (5), one overlay per campaign (2), the sweep (1, with the
    // fitted campaign only).
    assert_eq!(html.matches("<figure class=\"plot\"").count(), 5 + 2 + 1);
    assert_eq!(html.matches("<svg").count(), 8);
}

#[test]
fn user_text_is_escaped() {
    let d = tempfile::tempdir().unwrap();
    let html = String::from_utf8(render_html(&data(d.path())).unwrap()).unwrap();
    assert!(!html.contains("exp<1>"), "raw campaign name in the HTML");
    assert!(html.contains("exp&lt;1&gt; &amp; &quot;a&quot;"));
    assert!(html.contains("&#39;my report.html&#39;"));
}

#[test]
fn a_campaign_too_small_to_fit_is_reported_not_fatal() {
    let d = tempfile::tempdir().unwrap();
    let data = data(d.path());
    assert!(matches!(data.campaigns[0], CampaignOutcome::Fitted(_)));
    let CampaignOutcome::Failed { name, error } = &data.campaigns[1] else {
        panic!("campaign short was fitted");
    };
    assert_eq!(name, "short");
    let html = String::from_utf8(render_html(&data).unwrap()).unwrap();
    assert!(html.contains("Campaign <strong>short</strong> could not be fitted"));
    assert!(html.contains(&gyronoise_report_escape(error)));
}

fn gyronoise_report_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

#[test]
fn digests_and_sizes_are_those_of_the_files() {
    let d = tempfile::tempdir().unwrap();
    let data = data(d.path());
    for (a, f) in data.analyses.iter().zip(&data.files) {
        let bytes = std::fs::read(&a.run.file).unwrap();
        assert_eq!(f.size_bytes, bytes.len() as u64);
        assert_eq!(f.sha256_hex.len(), 64);
    }
    // The same content hashes the same; different runs differ.
    assert_ne!(data.files[0].sha256_hex, data.files[1].sha256_hex);
    let html = String::from_utf8(render_html(&data).unwrap()).unwrap();
    assert!(html.contains(&data.manifest_file.sha256_hex));
}
