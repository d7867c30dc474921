//! Stable property tests of the core parsers (the text and binary sample reader, the
//! table reader, the manifest, the sweep table, timestamps): the committed fuzz corpus
//! and a few thousand random mutations of it never panic; every refusal is a typed
//! [`gyronoise::Error`] with a message. The same harnesses drive the cargo-fuzz targets
//! (fuzz/README.md), which need a nightly feature; these run in the normal suite.

#[path = "../../../fuzz/harness/core.rs"]
mod harness;
#[path = "../../../fuzz/harness/mutate.rs"]
mod mutate;

#[path = "../../../fuzz/harness/never_panics.rs"]
mod never;
use never::never_panics;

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
