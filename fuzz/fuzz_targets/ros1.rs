#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = gyronoise_fuzz::imu::ros1(gyronoise_fuzz::scratch(), data);
});
