//! Hostile input: large offsets, extreme integers, and text that is easy to misread.
//! One test per defect class.

use gyronoise::read::{read_series, Column, Format, InputKind, ReadOptions};
use gyronoise::{compute, AngleUnit, Error, Estimator, RateUnit, Series, SeriesUnit, TauGrid};

fn opts(input: InputKind, format: Format) -> ReadOptions {
    ReadOptions {
        format,
        input,
        tau0_s: 1.0,
        column: Column::Index(1),
        allow_gaps: false,
        decimal_comma: false,
    }
}

fn rate_opts() -> ReadOptions {
    opts(InputKind::Rate(RateUnit::None), Format::Text)
}

/// Deterministic noise (xorshift), uniform in [-1, 1).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// Overlapping Allan variance at m of rate samples `y` (tau0 = 1), naively from the
/// cluster averages, in f64 on values of noise size.
fn naive_oavar(y: &[f64], m: usize) -> f64 {
    let n = y.len();
    let mut acc = 0.0;
    let mut terms = 0;
    for i in 0..=n - 2 * m {
        let a: f64 = y[i..i + m].iter().sum::<f64>() / m as f64;
        let b: f64 = y[i + m..i + 2 * m].iter().sum::<f64>() / m as f64;
        acc += (b - a) * (b - a);
        terms += 1;
    }
    acc / (2.0 * terms as f64)
}

fn write(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn a_large_constant_rate_keeps_the_noise_precision() {
    let d = tempfile::tempdir().unwrap();
    let z = noise(4000, 3);
    for offset in [0.0, 1e8, 1e12, 1e15] {
        // The input as the file holds it: offset + noise, rounded to f64 once.
        let v: Vec<f64> = z.iter().map(|z| offset + z).collect();
        let text: String = v.iter().map(|v| format!("{v:?}\n")).collect();
        let p = write(&d, "big.txt", text.as_bytes());
        let s = read_series(&p, &rate_opts()).unwrap();
        assert_eq!(s.rate_offset(), v[0]);
        // Reference: the residuals v - v[0] are exact (Sterbenz), so the naive sum on
        // them is as good as long double on the input.
        let r: Vec<f64> = v.iter().map(|x| x - v[0]).collect();
        let curve = compute(
            &s,
            Estimator::Oavar,
            &TauGrid::List(vec![1.0, 10.0, 100.0, 1000.0]),
        )
        .unwrap();
        for p in &curve.points {
            let want = naive_oavar(&r, p.m);
            let rel = (p.variance - want).abs() / want;
            assert!(
                rel < 1e-9,
                "offset {offset:e} m {}: {} vs {want} ({rel:e})",
                p.m,
                p.variance
            );
        }
    }
}

#[test]
fn constant_i32_max_counts_give_exactly_zero() {
    let d = tempfile::tempdir().unwrap();
    let bytes: Vec<u8> = (0..1000).flat_map(|_| i32::MAX.to_le_bytes()).collect();
    let p = write(&d, "c.i32", &bytes);
    let o = opts(
        InputKind::Counts {
            scale_factor_per_rad: 1.38e5,
        },
        Format::I32,
    );
    let s = read_series(&p, &o).unwrap();
    let curve = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
    assert!(curve.points.iter().all(|p| p.variance == 0.0));
    assert!(
        (s.mean_rate() - f64::from(i32::MAX) * 180.0 / std::f64::consts::PI * 3600.0 / 1.38e5)
            .abs()
            < 1e-6 * s.mean_rate()
    );
}

#[test]
fn i64_angles_above_2_pow_53_are_differenced_exactly() {
    let d = tempfile::tempdir().unwrap();
    // Nanosecond-like timestamps as an angle: 2^60 + 1000 k + small integer noise.
    let z = noise(3001, 9);
    let jitter: Vec<i64> = z.iter().map(|z| (z * 40.0).round() as i64).collect();
    let a: Vec<i64> = (0..3001)
        .map(|k| (1i64 << 60) + 1000 * k as i64 + jitter[k])
        .collect();
    let bytes: Vec<u8> = a.iter().flat_map(|v| v.to_le_bytes()).collect();
    let p = write(&d, "t.i64", &bytes);
    let s = read_series(&p, &opts(InputKind::Angle(AngleUnit::None), Format::I64)).unwrap();
    let y: Vec<f64> = a.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    let curve = compute(&s, Estimator::Oavar, &TauGrid::List(vec![1.0, 8.0, 64.0])).unwrap();
    for p in &curve.points {
        let want = naive_oavar(&y, p.m);
        assert!(want > 0.0);
        assert!(
            (p.variance - want).abs() < 1e-9 * want,
            "m {}: {} vs {want}",
            p.m,
            p.variance
        );
    }
}

#[test]
fn mtie_and_tie_see_the_phase_as_given() {
    let d = tempfile::tempdir().unwrap();
    let y: Vec<f64> = noise(500, 4).iter().map(|z| 5.0 + z).collect();
    let text: String = y.iter().map(|v| format!("{v:?}\n")).collect();
    let p = write(&d, "r.txt", text.as_bytes());
    let s = read_series(&p, &rate_opts()).unwrap();
    assert!(s.rate_offset() != 0.0);
    let plain = Series::from_rate(&y, 1.0, SeriesUnit::None).unwrap();
    for e in [Estimator::Mtie, Estimator::Tierms] {
        let a = compute(&s, e, &TauGrid::Octave).unwrap();
        let b = compute(&plain, e, &TauGrid::Octave).unwrap();
        for (p, q) in a.points.iter().zip(&b.points) {
            assert!(
                (p.deviation - q.deviation).abs() < 1e-9 * q.deviation,
                "{e:?}"
            );
        }
    }
    // The invariant estimators do not change with the offset.
    let a = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
    let b = compute(&plain, Estimator::Oavar, &TauGrid::Octave).unwrap();
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!((p.variance - q.variance).abs() < 1e-9 * q.variance);
    }
}

#[test]
fn a_bom_is_stripped() {
    let d = tempfile::tempdir().unwrap();
    let p = write(&d, "bom.txt", "\u{feff}1\n2\n3\n".as_bytes());
    assert_eq!(read_series(&p, &rate_opts()).unwrap().n_samples(), 3);
    let p = write(&d, "bomh.csv", "\u{feff}t,rate\n0,1\n1,2\n".as_bytes());
    let mut o = rate_opts();
    o.column = Column::Name("t".into());
    assert_eq!(read_series(&p, &o).unwrap().n_samples(), 2);
}

#[test]
fn a_typo_in_the_first_line_is_an_error_not_a_header() {
    let d = tempfile::tempdir().unwrap();
    for (name, text, col) in [
        ("a.txt", "1.5x\n2\n3\n", 1),
        ("b.csv", "0,1.5x\n1,2\n2,3\n", 2),
    ] {
        let p = write(&d, name, text.as_bytes());
        let mut o = rate_opts();
        o.column = Column::Index(col);
        let e = read_series(&p, &o).unwrap_err().to_string();
        assert!(e.contains(&format!("{name}:1: column {col}")), "{e}");
        assert!(e.contains("1.5x"), "{e}");
    }
    // A real header still is one.
    let p = write(&d, "h.txt", b"rate\n1\n2\n");
    assert_eq!(read_series(&p, &rate_opts()).unwrap().n_samples(), 2);
}

#[test]
fn decimal_commas_are_refused_or_read_right() {
    let d = tempfile::tempdir().unwrap();
    for (name, text, col, want) in [
        ("one.txt", "1,5\n2,25\n", 1, vec![1.5, 2.25]),
        ("semi.csv", "0;1,5\n1;2,25\n", 2, vec![1.5, 2.25]),
        ("tab.tsv", "0\t-1,5\n1\t2,25\n", 2, vec![-1.5, 2.25]),
        ("space.txt", "0 1,5\n1 2,25\n", 2, vec![1.5, 2.25]),
    ] {
        let p = write(&d, name, text.as_bytes());
        let mut o = rate_opts();
        o.column = Column::Index(col);
        let e = read_series(&p, &o).unwrap_err();
        assert!(matches!(e, Error::DecimalComma { .. }), "{name}: {e}");
        // The library names the remedy by its parameter; the CLI says it as its flag.
        assert!(
            e.to_string()
                .contains(&gyronoise::Param::DecimalComma.mention()),
            "{e}"
        );
        o.decimal_comma = true;
        let s = read_series(&p, &o).unwrap();
        assert_eq!(s.rates().collect::<Vec<_>>(), want, "{name}");
    }
    // A comma CSV with decimal points is untouched.
    let p = write(&d, "ok.csv", b"0,1.5\n1,2.5\n");
    let mut o = rate_opts();
    o.column = Column::Index(2);
    assert_eq!(
        read_series(&p, &o).unwrap().rates().collect::<Vec<_>>(),
        vec![1.5, 2.5]
    );
}

#[test]
fn ragged_rows_are_errors() {
    let d = tempfile::tempdir().unwrap();
    for text in ["1.0,2\n3,4,5\n", "1.0,2\n3\n", "1 2\n3 4 5\n"] {
        let p = write(&d, "r.csv", text.as_bytes());
        let e = read_series(&p, &rate_opts()).unwrap_err();
        assert!(matches!(e, Error::RaggedRow { .. }), "{text:?}: {e}");
        assert!(e.to_string().contains("r.csv:2"), "{e}");
    }
}

#[test]
fn a_huge_bad_cell_is_quoted_short() {
    let d = tempfile::tempdir().unwrap();
    let mut text = "x".repeat(10 << 20);
    text.insert(0, '1');
    text.push_str("\n2\n");
    let p = write(&d, "huge.txt", text.as_bytes());
    let e = read_series(&p, &rate_opts()).unwrap_err().to_string();
    assert!(e.len() < 400, "{} bytes", e.len());
    assert!(e.contains("bytes in all"), "{e}");
}

#[cfg(unix)]
#[test]
fn pipes_read_as_files_text_and_binary() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("fifo");
    for (format, bytes) in [
        (Format::Text, b"1\n2\n4\n".to_vec()),
        (
            Format::F64,
            [1.0f64, 2.0, 4.0]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect(),
        ),
        (
            Format::I32,
            [1i32, 2, 4].iter().flat_map(|v| v.to_le_bytes()).collect(),
        ),
    ] {
        let _ = std::fs::remove_file(&fifo);
        let status = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(status.success());
        let writer = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::write(fifo, bytes).unwrap())
        };
        let s = read_series(&fifo, &opts(InputKind::Rate(RateUnit::None), format)).unwrap();
        writer.join().unwrap();
        assert_eq!(
            s.rates().collect::<Vec<_>>(),
            vec![1.0, 2.0, 4.0],
            "{format:?}"
        );
    }
}

fn line_name(k: usize) -> String {
    format!("line {}", k + 2)
}

/// Stamps with heavy jitter (10 ms +- 4 ms, uniform) are jitter, not gaps: the clock is
/// 10 ms with no gap (it was 1392 gaps and tau0 = 9.551 ms); real gaps in the same
/// jitter are still found with their sizes.
#[test]
fn stamp_jitter_is_told_from_gaps() {
    use gyronoise::timebase::TimeBase;
    let u = noise(20_000, 3);
    let t: Vec<f64> = (0..20_000)
        .map(|k| k as f64 * 0.01 + 0.004 * u[k])
        .collect();
    let tb = TimeBase::from_times(&t, "j.csv", &line_name).unwrap();
    assert!(tb.gaps.is_empty(), "{} gaps", tb.gaps.len());
    assert!((tb.tau0_s / 0.01 - 1.0).abs() < 1e-5, "{}", tb.tau0_s);
    // The steps' spread: the difference of two uniform +-4 ms, sd 4 ms * sqrt(2/3).
    assert!((tb.jitter_s / (0.004 * (2.0f64 / 3.0).sqrt()) - 1.0).abs() < 0.1);
    // Drop 5 samples at 1000 and 1 at 15000: two gaps, 5 and 1 missing.
    let mut g = t.clone();
    g.remove(15_000);
    g.drain(1000..1005);
    let tb = TimeBase::from_times(&g, "j.csv", &line_name).unwrap();
    let found: Vec<(usize, u64)> = tb.gaps.iter().map(|x| (x.index, x.missing)).collect();
    assert_eq!(found, vec![(1000, 5), (14_995, 1)]);
    assert!((tb.tau0_s / 0.01 - 1.0).abs() < 1e-5, "{}", tb.tau0_s);
    // A clean clock with quantised stamps keeps its rate (399.97 Hz, 1 us stamps).
    let q: Vec<f64> = (0..50_000)
        .map(|k| (k as f64 / 399.97 * 1e6).round() * 1e-6)
        .collect();
    let tb = TimeBase::from_times(&q, "q.csv", &line_name).unwrap();
    assert!(tb.gaps.is_empty());
    assert!((tb.rate_hz() - 399.97).abs() < 1e-4, "{}", tb.rate_hz());
}

/// A rate that changes within a record is refused naming the first sample at the
/// other rate, whichever rate comes first, never averaged (one tau0 of 7.5 ms).
#[test]
fn rate_changes_are_refused() {
    use gyronoise::timebase::TimeBase;
    let mut up: Vec<f64> = (0..3000).map(|k| k as f64 * 0.01).collect();
    let end = *up.last().unwrap();
    up.extend((1..=3000).map(|k| end + k as f64 * 0.005));
    let mut down: Vec<f64> = (0..3000).map(|k| k as f64 * 0.005).collect();
    let end = *down.last().unwrap();
    down.extend((1..=3000).map(|k| end + k as f64 * 0.01));
    // 100 Hz to 110 Hz: a 10 % change is still a change.
    let mut small: Vec<f64> = (0..3000).map(|k| k as f64 * 0.01).collect();
    let end = *small.last().unwrap();
    small.extend((1..=3000).map(|k| end + k as f64 / 110.0));
    for t in [&up, &down, &small] {
        match TimeBase::from_times(t, "r.csv", &line_name) {
            Err(Error::RateChange {
                rate_here_hz,
                rate_hz,
                ..
            }) => assert!((rate_here_hz / rate_hz - 1.0).abs() > 0.05),
            other => panic!("{other:?}"),
        }
    }
    // Jitter and occasional gaps are no rate change.
    let u = noise(6000, 9);
    let mut j: Vec<f64> = (0..6000).map(|k| k as f64 * 0.01 + 0.003 * u[k]).collect();
    for k in (100..5900).rev().step_by(8) {
        j.remove(k);
    }
    let tb = TimeBase::from_times(&j, "r.csv", &line_name).unwrap();
    assert!(tb.gaps.len() > 600 && (tb.tau0_s / 0.01 - 1.0).abs() < 1e-4);
}

/// The sweep refuses intensities and currents outside what a detector and a discharge
/// give, naming them in exponent notation, and never prints a NaN standard error.
#[test]
fn absurd_sweep_values_are_refused() {
    use gyronoise::sweep::{fit_sweep, SweepOptions, SweepRun};
    let run = |i: f64, p: f64| SweepRun {
        campaign: "c".into(),
        current_ma: i,
        intensity: p,
        a1: 14.0 + 3.8 / p.clamp(1e-3, 1e3),
        a1_stderr: None,
    };
    for (bad, param) in [
        (run(0.4, 1e-160), "intensity"),
        (run(0.4, 1e-200), "intensity"),
        (run(0.4, 1e40), "intensity"),
        (run(1e300, 0.3), "current_ma"),
        (run(-0.4, 0.3), "current_ma"),
        (run(0.0, 0.3), "current_ma"),
    ] {
        let e = fit_sweep(
            &[bad, run(0.6, 0.5), run(0.8, 0.7)],
            SweepOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(param) && !e.contains("000000000"), "{e}");
    }
    let ok = fit_sweep(
        &[run(0.4, 0.3), run(0.6, 0.5), run(0.8, 0.7)],
        SweepOptions::default(),
    )
    .unwrap();
    assert!(ok[0].b0_stderr.is_finite());
}

/// Confidence levels outside the usable range are refused; inside it the interval is
/// a real one at both ends.
#[test]
fn confidence_levels_at_the_edges() {
    use gyronoise::confidence::{check_confidence, chi2_bounds, CONFIDENCE_RANGE};
    for c in [
        0.9999999999999999,
        1.0 - 1e-10,
        0.001,
        0.49,
        0.0,
        1.0,
        f64::NAN,
    ] {
        assert!(check_confidence(c).is_err(), "{c}");
    }
    let (lo, hi) = CONFIDENCE_RANGE;
    for c in [lo, 0.683, 0.95, hi] {
        let (a, b) = chi2_bounds(1.0, 20.0, c).unwrap();
        assert!(
            a > 0.0 && a < 1.0 && b > 1.0 && b.is_finite(),
            "{c}: {a} {b}"
        );
    }
}

/// The one sample rule: a value every reader refuses is refused by the array reader
/// (the Python package's) and by the time-stamped table, too.
#[test]
fn one_rule_for_sample_values_in_every_reader() {
    use gyronoise::read::{check_samples, sample_allowed, series_from_samples};
    let d = tempfile::tempdir().unwrap();
    for v in [f64::NAN, f64::INFINITY, -1e151] {
        assert!(!sample_allowed(v));
        let text = format!("1\n2\n{v:e}\n4\n5\n");
        let p = write(&d, "v.txt", text.as_bytes());
        assert!(read_series(&p, &rate_opts()).is_err(), "{v}");
        let mut b = Vec::new();
        for x in [1.0, 2.0, v, 4.0] {
            b.extend(f64::to_le_bytes(x));
        }
        let p = write(&d, "v.f64", &b);
        assert!(
            read_series(&p, &opts(InputKind::Rate(RateUnit::None), Format::F64)).is_err(),
            "{v}"
        );
        assert!(series_from_samples(&[1.0, 2.0, v, 4.0], &rate_opts()).is_err());
        let e = check_samples(&[1.0, v], "b.mcap", "angular_velocity.x", &|k| {
            format!("message {}", k + 1)
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("b.mcap: message 2, angular_velocity.x: non-finite"),
            "{e}"
        );
        let tb = gyronoise::timebase::TimeBase::from_times(&[0.0, 1.0, 2.0, 3.0], "t", &line_name)
            .unwrap();
        assert!(tb
            .series(&[1.0, v, 1.0, 1.0], 1.0, SeriesUnit::None)
            .is_err());
    }
    assert!(sample_allowed(1e150) && sample_allowed(-1e150) && sample_allowed(5e-324));
}
