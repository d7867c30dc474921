//! Stable property tests of the core parsers (the text and binary sample reader, the
//! table reader, the manifest, the sweep table, timestamps): the committed fuzz corpus
//! and a few thousand random mutations of it never panic; every refusal is a typed
//! [`gyronoise::Error`] with a message. The same harnesses drive the cargo-fuzz targets
//! (fuzz/README.md), which need a nightly feature; these run in the normal suite.

#[path = "../../../fuzz/harness/core.rs"]
mod harness;
#[path = "../../../fuzz/harness/mutate.rs"]
mod mutate;

use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the corpus of `target` and `n` mutations; on a panic, names the input.
fn never_panics(target: &str, n: usize, seed: u64, f: fn(&std::path::Path, &[u8]) -> Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let seeds = mutate::corpus(target);
    let (mut refused, mut total) = (0usize, 0usize);
    for (k, input) in mutate::cases(&seeds, n, seed).iter().enumerate() {
        let r = catch_unwind(AssertUnwindSafe(|| f(dir.path(), input)));
        match r {
            Ok(errors) => {
                total += 1;
                refused += usize::from(!errors.is_empty());
                assert!(
                    errors.iter().all(|e| !e.is_empty()),
                    "an empty error message"
                );
            }
            Err(p) => {
                let out = std::env::temp_dir().join(format!("{target}-crash-{k}"));
                let _ = std::fs::write(&out, input);
                panic!(
                    "{target}: case {k} panicked (input saved to {}, {} bytes: {:?}): {}",
                    out.display(),
                    input.len(),
                    String::from_utf8_lossy(&input[..input.len().min(120)]),
                    p.downcast_ref::<String>()
                        .map(String::as_str)
                        .or_else(|| p.downcast_ref::<&str>().copied())
                        .unwrap_or("(no message)")
                );
            }
        }
    }
    // The mutations reach both outcomes: some inputs parse, most are refused.
    assert!(
        refused > 0 && refused < total,
        "{target}: {refused} of {total} refused"
    );
}

#[test]
fn text_reader_never_panics() {
    never_panics("text_reader", 1500, 1, harness::text_reader);
}

#[test]
fn manifest_never_panics() {
    never_panics("manifest", 1000, 2, harness::manifest);
}

#[test]
fn sweep_csv_never_panics() {
    never_panics("sweep_csv", 1000, 3, harness::sweep_csv);
}

#[test]
fn timestamps_never_panic() {
    never_panics("timestamps", 1500, 4, harness::timestamps);
}
