//! `episodes.csv` text through both readers: the report's `load::parse_episodes` and the record's
//! `runs::record::bin_episodes`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("episodes.csv");
    let _ = report::load::parse_episodes(path, text);
    if let Ok(series) = runs::record::bin_episodes(path, text) {
        for column in series.columns.values() {
            let _ = series.counts(column);
        }
    }
});
