//! The stable suite's driver of the fuzz harnesses: a harness run on the committed corpus
//! of a target and deterministic mutations of it must never panic, and must both accept
//! and refuse some inputs. Included by each crate's `tests/parsers_never_panic.rs`, which
//! also includes `mutate.rs` as `crate::mutate`.

use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the corpus of `target` and `n` mutations; on a panic, names the input.
pub fn never_panics(
    target: &str,
    n: usize,
    seed: u64,
    f: fn(&std::path::Path, &[u8]) -> Vec<String>,
) {
    let dir = tempfile::tempdir().unwrap();
    let seeds = crate::mutate::corpus(target);
    let (mut refused, mut total) = (0usize, 0usize);
    for (k, input) in crate::mutate::cases(&seeds, n, seed).iter().enumerate() {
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
