//! The content hashes that identify a robot, a world, a Θ and a label set in manifests and model files.

/// FNV-1a 64 over `chunks` in order, as `fnv1a64:<16 hex digits>`: stable across platforms and
/// versions, and cheap enough to hash a whole world (not a cryptographic hash: it detects
/// mix-ups, not forgeries).
pub fn fnv1a64<'a>(chunks: impl IntoIterator<Item = &'a [u8]>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for chunk in chunks {
        for &b in chunk {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("fnv1a64:{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_fnv1a64_vectors() {
        // Test vectors of the FNV reference (Fowler/Noll/Vo): "" and "a".
        assert_eq!(fnv1a64([b"".as_slice()]), "fnv1a64:cbf29ce484222325");
        assert_eq!(fnv1a64([b"a".as_slice()]), "fnv1a64:af63dc4c8601ec8c");
        assert_eq!(fnv1a64([b"foobar".as_slice()]), "fnv1a64:85944171f73967e8");
        assert_eq!(
            fnv1a64([b"foo".as_slice(), b"bar".as_slice()]),
            fnv1a64([b"foobar".as_slice()])
        );
    }
}
