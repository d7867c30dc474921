//! Stable property test of the store's inputs (a sweep-table import with its `--gyro` and
//! `--date` flags, and a store file someone else wrote): the committed fuzz corpus and
//! random mutations of it never panic; every refusal is a typed
//! [`gyronoise_store::Error`] with a message. The same harness drives the cargo-fuzz
//! target `store_import` (fuzz/README.md).

#[path = "../../../fuzz/harness/store.rs"]
mod harness;
#[path = "../../../fuzz/harness/mutate.rs"]
mod mutate;

#[path = "../../../fuzz/harness/never_panics.rs"]
mod never;
use never::never_panics;

#[test]
fn store_import_never_panics() {
    never_panics("store_import", 300, 21, harness::store_import);
}
