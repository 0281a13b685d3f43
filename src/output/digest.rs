//! The digest of what a result depends on, for fingerprints and shard parts.

/// A 64-bit digest (FNV-1a) of what a result depends on, for fingerprints: stable across
/// runs, machines and versions of Rust.
pub fn digest(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}
