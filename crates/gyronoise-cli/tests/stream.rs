//! `allan --taus all` streams its curve (src/stream.rs); an explicit list of the same
//! taus takes the path that computes the whole curve and renders it at once. Both must
//! print the same bytes, in every style, to standard output and to a file.

mod common;

use assert_cmd::Command;
use std::path::Path;

/// A rate record of `n` samples (text, one per line) with one outlier.
fn rate_file(dir: &Path, n: usize) -> std::path::PathBuf {
    let mut text = String::new();
    for (k, z) in common::normals(n, 17).into_iter().enumerate() {
        let v = if k == 700 { z + 60.0 } else { z };
        text.push_str(&format!("{v}\n"));
    }
    let p = dir.join("rate.txt");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(args: &[&str]) -> (Vec<u8>, String) {
    let out = Command::cargo_bin("gyronoise")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (out.stdout, String::from_utf8(out.stderr).unwrap())
}

#[test]
fn all_grid_prints_what_the_full_list_prints() {
    let d = tempfile::tempdir().unwrap();
    // Long enough for OAVAR's all-at-once sums (and so for the bands of src/stream.rs).
    let n = 5000;
    let f = rate_file(d.path(), n);
    let f = f.to_str().unwrap();
    let list: Vec<String> = (1..=n / 2).map(|m| (0.5 * m as f64).to_string()).collect();
    let list = list.join(",");
    for style in [&[][..], &["--csv"], &["--json"]] {
        for extra in [&[][..], &["--estimator", "totdev", "--bias-correction"]] {
            let base = [&["allan", f, "--tau0", "0.5"][..], style, extra].concat();
            let all = [&base[..], &["--taus", "all"]].concat();
            let listed = [&base[..], &["--taus", &list]].concat();
            let (a, a_err) = run(&all);
            let (l, l_err) = run(&listed);
            assert!(a == l, "{style:?} {extra:?}: the streamed output differs");
            assert_eq!(a_err, l_err, "{style:?} {extra:?}: stderr differs");
            assert!(a_err.contains("outlier"), "{a_err}");
            // Through a file: the same bytes, and no temporary file left behind.
            let o = d.path().join("out.txt");
            let o_s = o.to_str().unwrap();
            run(&[&all[..], &["-o", o_s]].concat());
            assert!(std::fs::read(&o).unwrap() == a);
            let left: Vec<_> = std::fs::read_dir(d.path())
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .filter(|n| n.to_string_lossy().ends_with(".tmp"))
                .collect();
            assert!(left.is_empty(), "{left:?}");
        }
    }
}

#[test]
fn all_grid_draws_its_figure() {
    let d = tempfile::tempdir().unwrap();
    let f = rate_file(d.path(), 5000);
    let svg = d.path().join("fig.svg");
    run(&[
        "allan",
        f.to_str().unwrap(),
        "--taus",
        "all",
        "--csv",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") || text.contains("<svg"),
        "not an SVG"
    );
}

/// `plot allan --taus all` holds and draws only the points a figure shows: fewer than
/// the same taus given as a list (every point drawn).
#[test]
fn plot_allan_all_grid_is_decimated() {
    let d = tempfile::tempdir().unwrap();
    let n = 5000;
    let f = rate_file(d.path(), n);
    let (all, list) = (d.path().join("all.svg"), d.path().join("list.svg"));
    let taus: Vec<String> = (1..=n / 2).map(|m| m.to_string()).collect();
    let taus = taus.join(",");
    for (grid, svg) in [("all", &all), (taus.as_str(), &list)] {
        run(&[
            "plot",
            "allan",
            f.to_str().unwrap(),
            "--tau0",
            "1",
            "--taus",
            grid,
            "-o",
            svg.to_str().unwrap(),
        ]);
    }
    let (a, l) = (
        std::fs::read_to_string(&all).unwrap(),
        std::fs::read_to_string(&list).unwrap(),
    );
    assert!(a.contains("<svg") && l.contains("<svg"));
    assert!(
        a.len() * 2 < l.len(),
        "decimated {} bytes, every point {} bytes",
        a.len(),
        l.len()
    );
}

/// A failing run writes nothing: not the table's first lines to standard output, not
/// the output file.
#[test]
fn all_grid_fails_before_writing() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("short.txt");
    std::fs::write(&f, "1\n2\nnan\n4\n5\n6\n").unwrap();
    let o = d.path().join("out.txt");
    let out = Command::cargo_bin("gyronoise")
        .unwrap()
        .args([
            "allan",
            f.to_str().unwrap(),
            "--estimator",
            "mdev",
            "--taus",
            "all",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let out = Command::cargo_bin("gyronoise")
        .unwrap()
        .args([
            "allan",
            f.to_str().unwrap(),
            "--estimator",
            "mdev",
            "--taus",
            "all",
            "-o",
            o.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(!o.exists());
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
}

/// `plot allan --taus all` and `allan --taus all --plot` draw one figure from one
/// streamed analysis: the same bytes under every outlier policy (before, `plot allan`
/// screened nothing, so `--outliers remove` drew the record as recorded), and both say
/// the outliers on stderr.
#[test]
fn plot_allan_all_grid_is_the_allan_figure() {
    let d = tempfile::tempdir().unwrap();
    let f = rate_file(d.path(), 5000);
    let f = f.to_str().unwrap();
    for policy in ["flag", "remove", "keep"] {
        let a = d.path().join(format!("a-{policy}.svg"));
        let b = d.path().join(format!("b-{policy}.svg"));
        let common = ["--tau0", "0.1", "--taus", "all", "--outliers", policy];
        let mut args = vec!["plot", "allan", f, "-o", a.to_str().unwrap()];
        args.extend(common);
        let (_, plot_err) = run(&args);
        let mut args = vec!["allan", f, "--plot", b.to_str().unwrap()];
        args.extend(common);
        let (_, allan_err) = run(&args);
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "--outliers {policy}: the two figures differ"
        );
        assert_eq!(
            plot_err.contains("outlier run"),
            policy != "keep",
            "{policy}: {plot_err}"
        );
        assert_eq!(
            plot_err.contains("outlier run"),
            allan_err.contains("outlier run"),
            "{policy}"
        );
    }
}
