//! `metrics.csv` text through both readers: the report's `load::parse_metrics` and the record's
//! `runs::record::bin_metrics`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("metrics.csv");
    let _ = report::load::parse_metrics(path, text);
    if let Ok((series, _counts)) = runs::record::bin_metrics(path, text) {
        for column in series.columns.values() {
            let _ = series.counts(column);
        }
    }
});
