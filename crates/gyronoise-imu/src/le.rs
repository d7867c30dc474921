//! Little-endian fields of the bag formats (MCAP, ROS 1), read without ever indexing
//! past the bytes there are.

/// The little-endian `N` bytes of `b` at `i`, or `None` where `b` ends first (a damaged
/// length or offset must never index past the data).
fn le_bytes<const N: usize>(b: &[u8], i: usize) -> Option<[u8; N]> {
    b.get(i..i.checked_add(N)?)?.try_into().ok()
}

/// The `u16` at byte `i` of `b`.
pub(crate) fn le_u16(b: &[u8], i: usize) -> Option<u16> {
    le_bytes(b, i).map(u16::from_le_bytes)
}

/// The `u32` at byte `i` of `b`.
pub(crate) fn le_u32(b: &[u8], i: usize) -> Option<u32> {
    le_bytes(b, i).map(u32::from_le_bytes)
}

/// The `u64` at byte `i` of `b`.
pub(crate) fn le_u64(b: &[u8], i: usize) -> Option<u64> {
    le_bytes(b, i).map(u64::from_le_bytes)
}
