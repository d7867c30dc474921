//! Figure tests: SVG snapshots, PNG sizes, determinism and the refused inputs.

mod common;

use std::path::Path;

use gyronoise_plot::{
    render_allan, render_sweep, AllanFigure, CampaignData, CurveData, Format, ModelOverlay,
    PlotError, PlotPoint, SweepFigure, DEFAULT_SIZE,
};

fn svg(bytes: Vec<u8>) -> String {
    String::from_utf8(bytes).expect("SVG output is UTF-8")
}

/// Width and height of a PNG, decoded with an independent decoder.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("PNG header decodes");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG image data decodes");
    // Not blank: a figure has many non-white pixels.
    let dark = buf[..info.buffer_size()]
        .chunks(3)
        .filter(|px| px.iter().any(|&c| c < 128))
        .count();
    assert!(dark > 1000, "PNG looks blank: {dark} dark pixels");
    (info.width, info.height)
}

// ---------------------------------------------------------------- snapshots

#[test]
fn allan_with_model_svg_snapshot() {
    let out = svg(render_allan(&common::allan_single(), Format::Svg, DEFAULT_SIZE).unwrap());
    insta::assert_snapshot!("allan_with_model", out);
}

#[test]
fn allan_sweep_overlay_svg_snapshot() {
    let out = svg(render_allan(&common::allan_sweep(), Format::Svg, DEFAULT_SIZE).unwrap());
    insta::assert_snapshot!("allan_sweep_overlay", out);
}

#[test]
fn sweep_three_campaigns_svg_snapshot() {
    let out = svg(render_sweep(&common::sweep_spec(), Format::Svg, DEFAULT_SIZE).unwrap());
    insta::assert_snapshot!("sweep_three_campaigns", out);
}

// ---------------------------------------------------------------- content

#[test]
fn allan_svg_has_labels_ticks_and_terms_as_text() {
    let out = svg(render_allan(&common::allan_single(), Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.starts_with("<svg"));
    assert!(out.contains(r#"width="1200" height="800""#));
    for text in [
        "τ (s)",
        "Allan deviation (deg/h)",
        "10⁻³",
        "10⁰",
        "10⁴",
        "Q (quantization), slope −1",
        "N (ARW), slope −1/2",
        "B (bias instability), flat",
        "K (RRW), slope +1/2",
        "N = 4.47×10⁻⁴ deg/√h",
        "τ range of the fit",
        "1 s to 4096 s",
        "gyro 1, I = 0.8 mA",
    ] {
        assert!(out.contains(text), "missing text {text:?}");
    }
    // The term letters on the asymptotes.
    for letter in ["Q", "N", "B", "K"] {
        assert!(
            out.contains(&format!(">\n{letter}\n</text>")),
            "no tag {letter}"
        );
    }
    assert!(out.contains("<text"), "text is SVG text, not paths");
}

#[test]
fn sweep_svg_has_fit_and_intercepts() {
    let out = svg(render_sweep(&common::sweep_spec(), Format::Svg, DEFAULT_SIZE).unwrap());
    for text in [
        "1/P (1/V)",
        "a1 (10⁻⁸ deg²/h)",
        "experiment 1 (2008-04)",
        "experiment 3 (2010-02)",
        // docs/conventions.md §6's published b0, to the printed digits.
        "b0 = 14.13",
        "b0 = 13.07",
        "b0 = 14.15",
    ] {
        assert!(out.contains(text), "missing text {text:?}");
    }
}

#[test]
fn test_sweep_reproduces_spec_b0() {
    let fig = common::sweep_spec();
    let b0: Vec<f64> = fig.campaigns.iter().map(|c| c.b0).collect();
    for (got, want) in b0.iter().zip([14.1329, 13.0650, 14.1519]) {
        assert!((got - want).abs() < 2e-3, "b0 {got} vs published {want}");
    }
    // b1/P at the first current of campaign 1 is 17.2744 in the paper.
    let c = &fig.campaigns[0];
    assert!((c.b1 * c.points[0].0 - 17.2744).abs() < 2e-3);
}

#[test]
fn negative_coefficient_gets_no_asymptote_and_says_so() {
    let mut fig = common::allan_single();
    if let Some(m) = fig.model.as_mut() {
        m.a[3] = Some(-1e-9);
    }
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("a3 = -1×10⁻⁹ ≤ 0: no asymptote"));
    assert!(!out.contains(">\nK\n</text>"));
}

#[test]
fn unresolved_term_gets_no_asymptote_and_says_so() {
    let resolved = svg(render_allan(&common::allan_single(), Format::Svg, DEFAULT_SIZE).unwrap());
    let mut fig = common::allan_single();
    if let Some(m) = fig.model.as_mut() {
        m.unresolved[1] = true;
    }
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("N (ARW), not resolved"), "{out}");
    assert!(out.contains("deg/√h, no asymptote"), "{out}");
    assert!(!resolved.contains("not resolved"));
    // The ARW line's tag is gone with its line.
    assert!(resolved.contains(">\nN\n</text>"));
    assert!(!out.contains(">\nN\n</text>"));
}

#[test]
fn asymptote_outside_the_range_is_noted() {
    let mut fig = common::allan_single();
    if let Some(m) = fig.model.as_mut() {
        m.a[4] = Some(1e-16); // rate ramp far below the data
    }
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("R (rate ramp), slope +1"));
    assert!(out.contains("below the plotted range"));
}

#[test]
fn rendering_is_deterministic() {
    let fig = common::allan_single();
    for format in [Format::Svg, Format::Png] {
        let a = render_allan(&fig, format, DEFAULT_SIZE).unwrap();
        let b = render_allan(&fig, format, DEFAULT_SIZE).unwrap();
        assert_eq!(a, b, "{format:?} output differs between runs");
    }
}

#[test]
fn one_point_curve_and_missing_bars_render() {
    let fig = AllanFigure {
        title: None,
        rate_unit: "deg/s".into(),
        curves: vec![CurveData {
            label: "single".into(),
            points: vec![PlotPoint {
                tau_s: 10.0,
                deviation: 1e-3,
                ci_low: Some(0.0),
                ci_high: None,
            }],
        }],
        model: None,
    };
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("Allan deviation (deg/s)"));
}

// ---------------------------------------------------------------- PNG

#[test]
fn png_decodes_at_default_size() {
    let allan = render_allan(&common::allan_single(), Format::Png, DEFAULT_SIZE).unwrap();
    assert_eq!(png_size(&allan), (1200, 800));
    let sweep = render_sweep(&common::sweep_spec(), Format::Png, DEFAULT_SIZE).unwrap();
    assert_eq!(png_size(&sweep), (1200, 800));
}

#[test]
fn png_decodes_at_other_sizes() {
    for size in [(800, 600), (1600, 900), (300, 300)] {
        let allan = render_allan(&common::allan_sweep(), Format::Png, size).unwrap();
        assert_eq!(png_size(&allan), size);
        let sweep = render_sweep(&common::sweep_spec(), Format::Png, size).unwrap();
        assert_eq!(png_size(&sweep), size);
    }
}

// ---------------------------------------------------------------- errors

#[test]
fn format_from_extension() {
    assert_eq!(Format::from_path(Path::new("a.svg")).unwrap(), Format::Svg);
    assert_eq!(
        Format::from_path(Path::new("dir.x/a.PNG")).unwrap(),
        Format::Png
    );
    for bad in ["a.pdf", "a", "svg", "a.svg.txt", ""] {
        let err = Format::from_path(Path::new(bad)).unwrap_err();
        assert!(
            matches!(err, PlotError::UnknownFormat { .. }),
            "{bad}: {err}"
        );
        assert!(err.to_string().contains(".svg or .png"));
    }
}

#[test]
fn bad_sizes_are_refused() {
    let fig = common::allan_single();
    for size in [(0, 800), (1200, 10), (9000, 800)] {
        let err = render_allan(&fig, Format::Png, size).unwrap_err();
        assert!(
            matches!(err, PlotError::InvalidSize { .. }),
            "{size:?}: {err}"
        );
    }
}

#[test]
fn empty_inputs_are_refused() {
    let empty = AllanFigure {
        rate_unit: "deg/h".into(),
        ..AllanFigure::default()
    };
    let err = render_allan(&empty, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert_eq!(
        err.to_string(),
        "nothing to plot: the Allan figure has no curves"
    );

    let mut no_points = common::allan_single();
    no_points.curves.push(CurveData {
        label: "run 2".into(),
        points: vec![],
    });
    let err = render_allan(&no_points, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert_eq!(
        err.to_string(),
        r#"nothing to plot: curve "run 2" has no points"#
    );

    let err = render_sweep(&SweepFigure::default(), Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }));

    let mut no_runs = common::sweep_spec();
    no_runs.campaigns[1].points.clear();
    let err = render_sweep(&no_runs, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert_eq!(
        err.to_string(),
        r#"nothing to plot: campaign "experiment 2 (2009-02)" has no points"#
    );

    let mut no_coeff = common::allan_single();
    if let Some(m) = no_coeff.model.as_mut() {
        m.a = [None; 5];
    }
    let err = render_allan(&no_coeff, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }), "{err}");
}

#[test]
fn values_a_log_axis_cannot_show_are_refused_with_their_place() {
    type Spoil = fn(&mut PlotPoint);
    let cases: [(usize, Spoil, &str); 5] = [
        (
            3,
            |p| p.deviation = 0.0,
            "point 3: deviation = 0 cannot be drawn on a log axis",
        ),
        (
            0,
            |p| p.tau_s = -1.0,
            "point 0: tau_s = -1 cannot be drawn on a log axis",
        ),
        (5, |p| p.deviation = f64::NAN, "point 5: deviation = NaN"),
        (
            2,
            |p| p.ci_low = Some(-0.1),
            "point 2: ci_low = -0.1 must be finite and between 0",
        ),
        (
            4,
            |p| p.ci_high = Some(0.0),
            "point 4: ci_high = 0 must be finite and not below",
        ),
    ];
    for (index, spoil, message) in cases {
        let mut fig = common::allan_single();
        spoil(&mut fig.curves[0].points[index]);
        let err = render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap_err();
        assert!(matches!(err, PlotError::InvalidValue { .. }));
        let text = err.to_string();
        assert!(
            text.starts_with(r#"curve "gyro 1, I = 0.8 mA", "#),
            "{text}"
        );
        assert!(text.contains(message), "{text}");
    }
}

#[test]
fn retain_plottable_drops_what_log_axes_cannot_show() {
    let mut fig = common::allan_sweep();
    let c = &mut fig.curves[1];
    c.points[0].deviation = 0.0;
    c.points[7].tau_s = f64::INFINITY;
    c.points[9].ci_low = Some(f64::NAN);
    assert_eq!(c.retain_plottable(), 2);
    assert_eq!(c.points.len(), 13);
    assert!(c.points.iter().all(PlotPoint::is_plottable));
    assert!(render_allan(&fig, Format::Svg, DEFAULT_SIZE).is_ok());
}

#[test]
fn bad_model_parameters_are_refused() {
    let mut fig = common::allan_single();
    fig.rate_unit = "deg/s".into();
    let err = render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert!(matches!(err, PlotError::UnitMismatch { .. }), "{err}");
    assert!(err.to_string().contains(r#""deg/s""#));

    for unit in ["°/h", "deg / h", "DEG/H"] {
        let mut fig = common::allan_single();
        fig.rate_unit = unit.into();
        assert!(
            render_allan(&fig, Format::Svg, DEFAULT_SIZE).is_ok(),
            "{unit}"
        );
    }

    let model = |a: [Option<f64>; 5], fit_range_s| {
        let mut fig = common::allan_single();
        fig.model = Some(ModelOverlay {
            a,
            fit_range_s,
            unresolved: [false; 5],
            adequacy: None,
            ..Default::default()
        });
        render_allan(&fig, Format::Svg, DEFAULT_SIZE)
            .unwrap_err()
            .to_string()
    };
    let good = common::rlg_coefficients(20e-8);
    let mut inf = good;
    inf[2] = Some(f64::INFINITY);
    assert_eq!(
        model(inf, (1.0, 10.0)),
        "model coefficient a2 = inf is not finite"
    );
    assert_eq!(
        model(good, (0.0, 10.0)),
        "fit range start (s) = 0 must be finite and > 0"
    );
    assert_eq!(
        model(good, (10.0, 1.0)),
        "fit range end (s) = 1 must be finite and not below the start"
    );
}

#[test]
fn bad_sweep_values_are_refused() {
    let mut fig = common::sweep_spec();
    fig.campaigns[2].points[1].0 = 0.0;
    let err = render_sweep(&fig, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert_eq!(
        err.to_string(),
        r#"campaign "experiment 3 (2010-02)", point 1: 1/P = 0 must be finite and > 0"#
    );

    let mut fig = common::sweep_spec();
    fig.campaigns[0].points[4].1 = f64::NAN;
    let err = render_sweep(&fig, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert!(
        err.to_string().contains("point 4: a1 = NaN must be finite"),
        "{err}"
    );

    let fig = SweepFigure {
        title: None,
        campaigns: vec![CampaignData {
            name: "c".into(),
            points: vec![(1.0, 20.0)],
            b0: f64::NAN,
            b1: 1.0,
        }],
    };
    let err = render_sweep(&fig, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert_eq!(err.to_string(), r#"campaign "c": b0 = NaN is not finite"#);
}

#[test]
fn many_campaigns_go_in_a_grid() {
    let base = common::sweep_spec();
    let campaigns: Vec<CampaignData> = (0..5)
        .map(|i| {
            let mut c = base.campaigns[i % 3].clone();
            c.name = format!("campaign {i}");
            c
        })
        .collect();
    let fig = SweepFigure {
        title: None,
        campaigns,
    };
    let png = render_sweep(&fig, Format::Png, DEFAULT_SIZE).unwrap();
    assert_eq!(png_size(&png), DEFAULT_SIZE);
}

#[test]
fn legend_that_does_not_fit_says_how_many_are_missing() {
    let mut fig = common::allan_sweep();
    let a = common::rlg_coefficients(20e-8);
    for i in 0..40 {
        fig.curves
            .push(common::rlg_curve(&format!("run {i}"), &a, f64::from(i)));
    }
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("more not shown"), "no overflow note");
}

#[test]
fn long_texts_are_shortened_to_fit() {
    let mut fig = common::allan_single();
    let long = "a very long title ".repeat(20);
    fig.title = Some(long.clone());
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(!out.contains(long.trim()), "title not shortened");
    assert!(out.contains("a very long title a very long title"));
    assert!(out.contains('…'));
}

#[test]
fn labels_are_escaped_in_svg() {
    let mut fig = common::allan_sweep();
    fig.curves[0].label = "run <1> & \"2\"".into();
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    assert!(out.contains("run &lt;1&gt; &amp;"), "label not escaped");
    assert!(!out.contains("<1>"));
}

#[test]
fn extreme_ranges_render_with_thinned_decades() {
    let points = [1e-6, 1.0, 1e6, 1e12]
        .iter()
        .map(|&tau_s| PlotPoint {
            tau_s,
            deviation: 1e3 / tau_s,
            ci_low: None,
            ci_high: None,
        })
        .collect();
    let fig = AllanFigure {
        title: None,
        rate_unit: "deg/h".into(),
        curves: vec![CurveData {
            label: "wide".into(),
            points,
        }],
        model: None,
    };
    let out = svg(render_allan(&fig, Format::Svg, DEFAULT_SIZE).unwrap());
    // 18 x decades, labelled every 2nd; 18 y decades likewise.
    assert!(out.contains("10⁻⁶") && out.contains("10¹²"));
    assert!(!out.contains("10⁻⁵"), "odd decades should not be labelled");

    let huge = SweepFigure {
        title: None,
        campaigns: vec![CampaignData {
            name: "huge".into(),
            points: vec![(1.0, 1e308), (2.0, -1e308)],
            b0: 0.0,
            b1: 0.0,
        }],
    };
    let err = render_sweep(&huge, Format::Svg, DEFAULT_SIZE).unwrap_err();
    assert!(matches!(err, PlotError::InvalidParameter { .. }), "{err}");
}
