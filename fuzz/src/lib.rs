//! The fuzz targets' harnesses (in `harness/`, shared with the stable property tests of
//! the main workspace) and the scratch folder each fuzzing process writes its inputs to.

use std::path::Path;
use std::sync::OnceLock;

#[path = "../harness/core.rs"]
pub mod core;
#[path = "../harness/imu.rs"]
pub mod imu;
#[path = "../harness/store.rs"]
pub mod store;

/// This process's scratch folder (in memory under /dev/shm when there is one), removed
/// at exit only by the OS's tmp cleaning: libFuzzer exits without running destructors.
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let shm = Path::new("/dev/shm");
        let b = tempfile::Builder::new()
            .prefix("gyronoise-fuzz-")
            .tempdir_in(if shm.is_dir() { shm } else { Path::new("/tmp") });
        b.expect("scratch folder")
    })
    .path()
}
