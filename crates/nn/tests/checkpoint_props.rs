//! Property tests of the checkpoint readers over arbitrary bytes and over mutated valid files: every input gives a
//! value or a typed error, never a panic. The stable-toolchain guard of what `tests/fuzz` (cargo-fuzz targets
//! `checkpoint_network` and, through agents, `checkpoint_run`) fuzzes at length; a few hundred cases keep it fast.

use nn::checkpoint::{self, crc32, decode_from_slice, decode_network_from_slice, encode_to_vec};
use nn::{Adam, AdamConfig, Init, Mlp, MlpConfig};
use std::sync::OnceLock;

use proptest::prelude::*;
use rand::SeedableRng;

fn config() -> MlpConfig {
    MlpConfig::new(3, &[4], 2).unwrap()
}

/// A valid network checkpoint file of [`config`]'s shape, as `save_network` writes it (once per process: the
/// tests run in parallel and would otherwise share the scratch folder).
fn network_file() -> &'static [u8] {
    static FILE: OnceLock<Vec<u8>> = OnceLock::new();
    FILE.get_or_init(|| {
        let net = Mlp::new(
            config(),
            &Init::ppo_actor(),
            &mut rand_chacha::ChaCha8Rng::seed_from_u64(0),
        )
        .unwrap();
        let adam = Adam::new(net.n_params(), AdamConfig::default());
        let dir = std::env::temp_dir().join(format!("nn-props-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("net.ckpt");
        checkpoint::save_network(&path, &net, &adam).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        bytes
    })
}

/// Overwrites bytes of `file` at the given positions (taken modulo its length), then cuts or extends it.
fn mutate(file: &[u8], edits: &[(usize, u8)], cut: Option<usize>, extra: &[u8]) -> Vec<u8> {
    let mut bytes = file.to_vec();
    for &(at, b) in edits {
        let i = at % bytes.len();
        bytes[i] = b;
    }
    if let Some(c) = cut {
        bytes.truncate(c % (bytes.len() + 1));
    }
    bytes.extend_from_slice(extra);
    bytes
}

/// Recomputes the trailing checksum so that a mutation reaches the payload decoder.
fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() >= 4 {
        let end = bytes.len() - 4;
        let crc = crc32(&bytes[..end]);
        bytes[end..].copy_from_slice(&crc.to_le_bytes());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = decode_from_slice::<(u32, Vec<f64>)>(&bytes, "test.kind");
        let _ = decode_network_from_slice::<Adam>(&bytes, &config());
    }

    #[test]
    fn mutated_network_checkpoints_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        cut in proptest::option::of(any::<usize>()),
        extra in proptest::collection::vec(any::<u8>(), 0..4),
        refix in any::<bool>(),
    ) {
        let file = network_file();
        let mut bytes = mutate(file, &edits, cut, &extra);
        if refix {
            fix_crc(&mut bytes);
        }
        let _ = decode_network_from_slice::<Adam>(&bytes, &config());
    }

    #[test]
    fn mutated_payloads_behind_a_valid_header_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
    ) {
        // Any payload bytes under a correct header and checksum: only the payload decoder can object.
        let value = (7u32, vec![1.5f64, -2.0], String::from("seed"));
        let file = encode_to_vec("test.kind", &value).unwrap();
        let mut bytes = file.clone();
        // The payload starts after magic, version, kind length, kind and payload length.
        let start = 8 + 4 + 2 + "test.kind".len() + 8;
        let payload_len = file.len() - start - 4;
        for &(at, b) in &edits {
            bytes[start + at % payload_len] = b;
        }
        fix_crc(&mut bytes);
        let _ = decode_from_slice::<(u32, Vec<f64>, String)>(&bytes, "test.kind");
    }
}

#[test]
fn the_valid_network_file_decodes() {
    // The property tests above start from this file: it must be one the reader accepts.
    let (net, _adam) = decode_network_from_slice::<Adam>(network_file(), &config()).unwrap();
    assert_eq!(net.config(), &config());
}
