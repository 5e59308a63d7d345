//! Property tests of the report's readers of a raw run folder's text files (`load::parse_metrics`,
//! `load::parse_episodes`, `load::parse_config`) over arbitrary text and over mutated valid files: every input gives
//! values or a typed error, never a panic. The stable-toolchain guard of what `tests/fuzz` fuzzes at length (targets
//! `metrics_csv`, `episodes_csv`, `report_config`); a few hundred cases keep it fast. The valid files are the
//! committed fuzz seeds, taken from a quick Pendulum run.

use std::path::Path;

use proptest::prelude::*;
use report::load::{parse_config, parse_episodes, parse_metrics};

const METRICS: &str = include_str!("../../../tests/fuzz/seeds/metrics_csv/clip");
const EPISODES: &str = include_str!("../../../tests/fuzz/seeds/episodes_csv/clip");
const CONFIG: &str = include_str!("../../../tests/fuzz/seeds/report_config/clip");

fn mutate(text: &str, edits: &[(usize, u8)], cut: Option<usize>) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(at, b) in edits {
        let i = at % bytes.len();
        bytes[i] = b;
    }
    if let Some(c) = cut {
        bytes.truncate(c % (bytes.len() + 1));
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn read_all(text: &str) {
    let _ = parse_metrics(Path::new("metrics.csv"), text);
    let _ = parse_episodes(Path::new("episodes.csv"), text);
    let _ = parse_config(Path::new("config.toml"), text);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        read_all(&text);
    }

    #[test]
    fn mutated_valid_files_never_panic(
        which in 0usize..3,
        edits in proptest::collection::vec(
            (
                any::<usize>(),
                prop_oneof![
                    3 => proptest::sample::select(b",\"'\n\r.-+0123456789eEinfa[]=#".to_vec()),
                    1 => any::<u8>(),
                ],
            ),
            1..5,
        ),
        cut in proptest::option::of(any::<usize>()),
    ) {
        read_all(&mutate([METRICS, EPISODES, CONFIG][which], &edits, cut));
    }
}

#[test]
fn the_valid_files_parse() {
    // The mutations above start from these files: each must be one its reader accepts.
    assert_eq!(
        parse_metrics(Path::new("metrics.csv"), METRICS)
            .unwrap()
            .len(),
        5
    );
    assert_eq!(
        parse_episodes(Path::new("episodes.csv"), EPISODES)
            .unwrap()
            .len(),
        5
    );
}
