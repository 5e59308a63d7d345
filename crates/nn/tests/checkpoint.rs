//! Checkpoint files: round trips, and every way a file can be wrong.

use std::path::PathBuf;

use nn::checkpoint::{
    self, CheckpointError, FORMAT_VERSION, MAGIC, crc32, decode_from_slice, encode_to_vec, load,
    load_network, save_atomic, save_network,
};
use nn::{Activation, Adam, AdamConfig, ForwardCache, Head, Init, Mlp, MlpConfig, Optimizer};
use rand::SeedableRng;

struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("nn-test-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn trained_actor() -> (Mlp, Adam) {
    let head = Head::new(3, Activation::Identity).unwrap();
    let config = MlpConfig::with_heads(11, &[128, 64], Activation::Tanh, &[head, head]).unwrap();
    let mut net = Mlp::new(
        config,
        &Init::xavier_tanh(),
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(0),
    )
    .unwrap();
    let mut adam = Adam::new(net.n_params(), AdamConfig::default());
    let input: Vec<f32> = (0..8 * 11).map(|i| (i as f32 * 0.37).sin()).collect();
    let mut cache = ForwardCache::new();
    for _ in 0..3 {
        let out = net.forward(&input, 8, &mut cache).unwrap().to_vec();
        net.zero_grads();
        net.backward(&mut cache, &out).unwrap();
        net.step(&mut adam, 1e-3).unwrap();
    }
    (net, adam)
}

#[test]
fn crc32_matches_the_standard_check_value() {
    // The CRC-32/ISO-HDLC check value from the CRC catalogue.
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(crc32(b""), 0);
}

#[test]
fn network_and_adam_round_trip_bit_exactly() {
    let dir = TempDir::new("roundtrip");
    let (net, adam) = trained_actor();
    let path = dir.path("actor.ckpt");
    save_network(&path, &net, &adam).unwrap();
    let (net2, adam2): (Mlp, Adam) = load_network(&path, net.config()).unwrap();
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(net2.params()), bits(net.params()));
    assert_eq!(bits(adam2.first_moment()), bits(adam.first_moment()));
    assert_eq!(bits(adam2.second_moment()), bits(adam.second_moment()));
    assert_eq!(adam2.steps(), 3);
    assert_eq!(adam2.config(), adam.config());
    // Continuing from the loaded state is identical to continuing from the original.
    let (mut a, mut b) = ((net.clone(), adam.clone()), (net2, adam2));
    for (n, o) in [(&mut a.0, &mut a.1), (&mut b.0, &mut b.1)] {
        n.grads_mut()
            .iter_mut()
            .enumerate()
            .for_each(|(i, g)| *g = (i as f32 * 0.01).cos());
        n.step(o, 1e-3).unwrap();
    }
    assert_eq!(bits(a.0.params()), bits(b.0.params()));
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, vec![std::ffi::OsString::from("actor.ckpt")]);
}

/// An optimiser of another kind than Adam (stateless gradient descent), to show that a checkpoint names the
/// optimiser it holds.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Descent {
    n_params: usize,
}

impl Optimizer for Descent {
    fn n_params(&self) -> usize {
        self.n_params
    }
    fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f32) -> Result<(), nn::NnError> {
        params.iter_mut().zip(grads).for_each(|(p, g)| *p -= lr * g);
        Ok(())
    }
    fn name() -> &'static str {
        "descent"
    }
}

#[test]
fn each_optimiser_kind_has_its_own_checkpoint_kind() {
    let dir = TempDir::new("kind");
    let (net, _) = trained_actor();
    let descent = Descent {
        n_params: net.n_params(),
    };
    let path = dir.path("descent.ckpt");
    save_network(&path, &net, &descent).unwrap();
    let (_, loaded): (Mlp, Descent) = load_network(&path, net.config()).unwrap();
    assert_eq!(loaded, descent);
    let err = load_network::<Adam>(&path, net.config()).unwrap_err();
    assert!(
        matches!(&err, CheckpointError::WrongKind { expected, found, .. } if expected == "nn.mlp+adam" && found == "nn.mlp+descent"),
        "{err}"
    );
}

#[test]
fn another_shape_is_a_shape_mismatch() {
    let dir = TempDir::new("shape");
    let (net, adam) = trained_actor();
    let path = dir.path("actor.ckpt");
    save_network(&path, &net, &adam).unwrap();
    let other = MlpConfig::paper(11, 6).unwrap();
    let err = load_network::<Adam>(&path, &other).unwrap_err();
    assert!(
        matches!(err, CheckpointError::ShapeMismatch { .. }),
        "{err}"
    );
    assert!(
        err.to_string().contains("actor.ckpt"),
        "error names the file: {err}"
    );
}

#[test]
fn every_truncation_is_reported_as_truncated() {
    let (net, adam) = trained_actor();
    #[derive(serde::Serialize)]
    struct Ref<'a> {
        network: &'a Mlp,
        optimizer: &'a Adam,
    }
    let bytes = encode_to_vec(
        "nn.mlp+adam",
        &Ref {
            network: &net,
            optimizer: &adam,
        },
    )
    .unwrap();
    // Every prefix length near the header and the end, plus a sample through the payload.
    let mut cuts: Vec<usize> = (0..64).collect();
    cuts.extend((64..bytes.len()).step_by(997));
    cuts.extend(bytes.len() - 8..bytes.len());
    for cut in cuts {
        let err = decode_from_slice::<(Mlp, Adam)>(&bytes[..cut], "nn.mlp+adam").unwrap_err();
        assert!(
            matches!(err, CheckpointError::Truncated { .. }),
            "cut at {cut}: {err}"
        );
    }
}

#[test]
fn corruption_is_detected_by_the_checksum() {
    let dir = TempDir::new("corrupt");
    let (net, adam) = trained_actor();
    let path = dir.path("actor.ckpt");
    save_network(&path, &net, &adam).unwrap();
    let original = std::fs::read(&path).unwrap();
    // Flip one bit in the kind, the payload length's low byte is excluded (that is a truncation or trailing-bytes
    // case), in the payload's start, middle and end, and in the checksum itself.
    let kind_at = 14;
    let payload_at = 14 + "nn.mlp+adam".len() + 8;
    for at in [
        kind_at,
        payload_at,
        payload_at + 1000,
        original.len() - 5,
        original.len() - 1,
    ] {
        let mut bytes = original.clone();
        bytes[at] ^= 0x10;
        std::fs::write(&path, &bytes).unwrap();
        let err = load_network::<Adam>(&path, net.config()).unwrap_err();
        assert!(
            matches!(err, CheckpointError::ChecksumMismatch { .. }),
            "flip at {at}: {err}"
        );
    }
    // Appended garbage.
    let mut bytes = original.clone();
    bytes.extend_from_slice(b"junk");
    std::fs::write(&path, &bytes).unwrap();
    assert!(matches!(
        load_network::<Adam>(&path, net.config()),
        Err(CheckpointError::TrailingBytes { extra: 4, .. })
    ));
}

#[test]
fn bad_magic_newer_version_and_wrong_kind() {
    let bytes = encode_to_vec("test.kind", &(1u32, 2.5f64)).unwrap();
    assert_eq!(bytes[..8], MAGIC);

    let mut not_ours = bytes.clone();
    not_ours[1] = b'X';
    assert!(matches!(
        decode_from_slice::<(u32, f64)>(&not_ours, "test.kind"),
        Err(CheckpointError::BadMagic { .. })
    ));
    assert!(matches!(
        decode_from_slice::<(u32, f64)>(b"hello", "test.kind"),
        Err(CheckpointError::BadMagic { .. })
    ));

    let mut newer = bytes.clone();
    newer[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let err = decode_from_slice::<(u32, f64)>(&newer, "test.kind").unwrap_err();
    assert!(
        matches!(err, CheckpointError::NewerVersion { found, supported, .. } if found == FORMAT_VERSION + 1 && supported == FORMAT_VERSION),
        "{err}"
    );

    let err = decode_from_slice::<(u32, f64)>(&bytes, "other.kind").unwrap_err();
    assert!(
        matches!(&err, CheckpointError::WrongKind { found, .. } if found == "test.kind"),
        "{err}"
    );

    // Right kind, intact file, wrong type: a decode error, not garbage.
    let err = decode_from_slice::<(String, Vec<u64>)>(&bytes, "test.kind").unwrap_err();
    assert!(matches!(err, CheckpointError::Decode { .. }), "{err}");
    assert_eq!(
        decode_from_slice::<(u32, f64)>(&bytes, "test.kind").unwrap(),
        (1, 2.5)
    );
}

/// A well-formed, correctly checksummed file whose network has the wrong parameter count is refused by the
/// network's own validation (a file written by a buggy tool, not by this crate).
#[test]
fn inconsistent_payload_is_refused_by_validation() {
    #[derive(serde::Serialize)]
    struct FakeMlp {
        config: MlpConfig,
        params: Vec<f32>,
    }
    let fake = FakeMlp {
        config: MlpConfig::new(2, &[3], 1).unwrap(),
        params: vec![0.0; 5],
    };
    let bytes = encode_to_vec("fake", &fake).unwrap();
    let err = decode_from_slice::<Mlp>(&bytes, "fake").unwrap_err();
    assert!(
        matches!(&err, CheckpointError::Decode { message, .. } if message.contains("expected 13")),
        "{err}"
    );
}

#[test]
fn generic_container_saves_any_value_atomically_over_an_old_file() {
    let dir = TempDir::new("generic");
    let path = dir.path("run.ckpt");
    save_atomic(&path, "agents.run", &vec![1u64, 2, 3]).unwrap();
    save_atomic(&path, "agents.run", &vec![4u64, 5]).unwrap();
    assert_eq!(load::<Vec<u64>>(&path, "agents.run").unwrap(), vec![4, 5]);
    let missing = load::<Vec<u64>>(dir.path("missing.ckpt"), "agents.run").unwrap_err();
    assert!(
        matches!(missing, CheckpointError::Io { action: "read", .. }),
        "{missing}"
    );
    let no_dir = save_atomic(dir.path("no/such/dir/x.ckpt"), "agents.run", &1u8).unwrap_err();
    assert!(matches!(no_dir, CheckpointError::Io { .. }), "{no_dir}");
    assert!(matches!(
        save_atomic(&path, "", &1u8),
        Err(CheckpointError::InvalidKind { .. })
    ));
    assert_eq!(checkpoint::network_kind("adam"), "nn.mlp+adam");
}

/// A checkpoint file holding `payload` under `kind` with a correct header and checksum, built by hand (the layout of
/// the module docs) so that the payload can be anything.
fn container_of(kind: &str, payload: &[u8]) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(kind.len() as u16).to_le_bytes());
    bytes.extend_from_slice(kind.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    let crc = crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn a_declared_length_beyond_the_payload_is_a_decode_error() {
    // Found by the cargo-fuzz target `checkpoint_run` (tests/fuzz): a payload of a few bytes whose first string
    // declares 3,254,754,559 bytes (varint 0xfc, then that u32) made bincode allocate them before reading, which
    // ran the fuzzer out of memory; 2⁶⁴ − 1 (varint 0xfd, then that u64) was a capacity-overflow panic.
    for payload in [
        &[0xfc, 0xff, 0x9c, 0xff, 0xc1, 0x00, 0xff, 0x03][..],
        &[0xfd, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff][..],
    ] {
        let bytes = container_of("test.kind", payload);
        let err = decode_from_slice::<(String, u32)>(&bytes, "test.kind").unwrap_err();
        assert!(matches!(err, CheckpointError::Decode { .. }), "{err}");
        let err = decode_from_slice::<Vec<u8>>(&bytes, "test.kind").unwrap_err();
        assert!(matches!(err, CheckpointError::Decode { .. }), "{err}");
    }
    // The limit leaves real payloads alone: a string as long as a 1 MB payload allows still round-trips.
    let long = "x".repeat(1 << 20);
    let bytes = encode_to_vec("test.kind", &long).unwrap();
    assert_eq!(
        decode_from_slice::<String>(&bytes, "test.kind").unwrap(),
        long
    );
}
