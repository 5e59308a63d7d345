//! Property tests of the run-folder readers over arbitrary text and over mutated valid files: `record.json`
//! (`RunRecord::parse`), `run.json` and `eval.json` (`parse_json`), `metrics.csv` and `episodes.csv` (the record's
//! binning). Every input gives a value or a typed error, never a panic. The stable-toolchain guard of what
//! `tests/fuzz` fuzzes at length (targets `record_json`, `run_json`, `eval_json`, `metrics_csv`, `episodes_csv`);
//! a few hundred cases each keep it fast. The valid files are committed ones: a record of the quick profile and
//! the fuzz seeds taken from a quick Pendulum run.

use std::path::Path;

use proptest::prelude::*;
use runs::record::{bin_episodes, bin_metrics};
use runs::{EvalResult, RunInfo, RunRecord, parse_json};

const RECORD: &str = include_str!("../../../docs/results/quick/hopper/ppo-cim/seed-0/record.json");
const RUN: &str = include_str!("../../../tests/fuzz/seeds/run_json/clip");
const EVAL: &str = include_str!("../../../tests/fuzz/seeds/eval_json/clip");
const METRICS: &str = include_str!("../../../tests/fuzz/seeds/metrics_csv/clip");
const EPISODES: &str = include_str!("../../../tests/fuzz/seeds/episodes_csv/clip");

/// `text` with bytes overwritten at the given positions (modulo its length) and cut, read back as UTF-8 with
/// invalid sequences replaced.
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

/// Every reader of this crate on `text`.
fn read_all(text: &str) {
    if let Ok(record) = RunRecord::parse(Path::new("record.json"), text) {
        let _ = record.key();
        let _ = record.disagreement(&record);
    }
    if let Ok(info) = parse_json::<RunInfo>(Path::new("run.json"), text) {
        let _ = info.key();
    }
    let _ = parse_json::<EvalResult>(Path::new("eval.json"), text);
    let _ = bin_metrics(Path::new("metrics.csv"), text);
    let _ = bin_episodes(Path::new("episodes.csv"), text);
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8)>> {
    // Mostly bytes that matter to JSON and CSV, some of any value.
    let byte = prop_oneof![
        3 => proptest::sample::select(b"{}[]\",:.-+0123456789eEnul \n\r".to_vec()),
        1 => any::<u8>(),
    ];
    proptest::collection::vec((any::<usize>(), byte), 1..5)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        read_all(&text);
    }

    #[test]
    fn mutated_valid_files_never_panic(
        which in 0usize..5,
        edits in edits(),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let file = [RECORD, RUN, EVAL, METRICS, EPISODES][which];
        read_all(&mutate(file, &edits, cut));
    }
}

#[test]
fn the_valid_files_parse() {
    // The mutations above start from these files: each must be one its reader accepts.
    RunRecord::parse(Path::new("record.json"), RECORD).unwrap();
    parse_json::<RunInfo>(Path::new("run.json"), RUN).unwrap();
    parse_json::<EvalResult>(Path::new("eval.json"), EVAL).unwrap();
    bin_metrics(Path::new("metrics.csv"), METRICS).unwrap();
    bin_episodes(Path::new("episodes.csv"), EPISODES).unwrap();
}
