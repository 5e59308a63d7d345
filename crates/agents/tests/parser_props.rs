//! Property tests of agents' readers over arbitrary input and over mutated valid files: a run folder's
//! `config.toml` (`run::parse_config_file`), `--set key=value` overrides (`run::resolve_config`) and the run
//! checkpoint (`run::checkpoint_bytes_finished`, both kind tags). Every input gives a value or a typed error, never
//! a panic. The stable-toolchain guard of what `tests/fuzz` fuzzes at length (targets `config_toml`,
//! `set_override`, `checkpoint_run`); a few hundred cases each keep it fast. The valid files are the committed fuzz
//! seeds, taken from quick Pendulum runs.

use std::path::Path;

use agents::config::Algo;
use agents::run;
use proptest::prelude::*;

const CONFIG: &str = include_str!("../../../tests/fuzz/seeds/config_toml/clip");
/// A run checkpoint file; the seed's first byte is the fuzz target's mode selector, not part of the file.
const CHECKPOINT_SEED: &[u8] =
    include_bytes!("../../../tests/fuzz/seeds/checkpoint_run/small_file");

fn checkpoint() -> &'static [u8] {
    &CHECKPOINT_SEED[1..]
}

fn mutate(file: &[u8], edits: &[(usize, u8)], cut: Option<usize>) -> Vec<u8> {
    let mut bytes = file.to_vec();
    for &(at, b) in edits {
        let i = at % bytes.len();
        bytes[i] = b;
    }
    if let Some(c) = cut {
        bytes.truncate(c % (bytes.len() + 1));
    }
    bytes
}

/// Recomputes the trailing checksum so that a mutation reaches the payload decoder.
fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() >= 4 {
        let end = bytes.len() - 4;
        let crc = nn::checkpoint::crc32(&bytes[..end]);
        bytes[end..].copy_from_slice(&crc.to_le_bytes());
    }
}

fn edits(bytes: &'static [u8]) -> impl Strategy<Value = Vec<(usize, u8)>> {
    let byte = prop_oneof![
        3 => proptest::sample::select(bytes.to_vec()),
        1 => any::<u8>(),
    ];
    proptest::collection::vec((any::<usize>(), byte), 1..5)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_config_text_never_panics(text in "\\PC{0,300}") {
        let _ = run::parse_config_file(Path::new("config.toml"), &text);
    }

    #[test]
    fn mutated_config_files_never_panic(
        edits in edits(b"[]=\".,-+0123456789e_ \ntruefalsinf"),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let text = String::from_utf8_lossy(&mutate(CONFIG.as_bytes(), &edits, cut)).into_owned();
        if let Ok((config, _)) = run::parse_config_file(Path::new("config.toml"), &text) {
            let _ = config.validate();
        }
    }

    #[test]
    fn arbitrary_overrides_never_panic(
        sets in proptest::collection::vec(
            (
                prop_oneof![
                    proptest::sample::select(vec![
                        "cim.sigma", "policy.hidden", "run.budget", "run.budget_unit", "optim.actor_lr",
                        "update.batch_size", "kl.beta_min", "advantage.lambda", "eval.episodes", "seed",
                    ]).prop_map(str::to_owned),
                    "\\PC{0,20}",
                ],
                "\\PC{0,20}",
            ),
            0..4,
        ),
    ) {
        let _ = run::resolve_config("quick", "pendulum", Algo::PPO_CLIP, 0, None, &sets);
    }

    #[test]
    fn arbitrary_checkpoint_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = run::checkpoint_bytes_finished(&bytes);
    }

    #[test]
    fn mutated_checkpoints_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        cut in proptest::option::of(any::<usize>()),
        refix in any::<bool>(),
    ) {
        let mut bytes = mutate(checkpoint(), &edits, cut);
        if refix {
            fix_crc(&mut bytes);
        }
        let _ = run::checkpoint_bytes_finished(&bytes);
    }
}

#[test]
fn the_valid_files_parse() {
    // The mutations above start from these files: each must be one its reader accepts.
    run::parse_config_file(Path::new("config.toml"), CONFIG).unwrap();
    assert!(run::checkpoint_bytes_finished(checkpoint()).unwrap());
}

#[test]
fn a_checkpoint_declaring_a_huge_string_is_an_error() {
    // The crash the cargo-fuzz target `checkpoint_run` (tests/fuzz) found, as a file: tagged version 1, a payload
    // whose first field (the config text) declares 3,254,754,559 bytes. bincode allocated them before reading and
    // ran the fuzzer out of memory; now `nn` bounds what a payload may claim and it is a checkpoint error.
    let payload = [0xfc, 0xff, 0x9c, 0xff, 0xc1, 0x00, 0xff, 0x03];
    let kind = "agents-run-v1";
    let mut bytes = nn::checkpoint::MAGIC.to_vec();
    bytes.extend_from_slice(&nn::checkpoint::FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(kind.len() as u16).to_le_bytes());
    bytes.extend_from_slice(kind.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&payload);
    let crc = nn::checkpoint::crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    let err = run::checkpoint_bytes_finished(&bytes).unwrap_err();
    assert!(
        matches!(err, agents::AgentError::Checkpoint { .. }),
        "{err}"
    );
}
