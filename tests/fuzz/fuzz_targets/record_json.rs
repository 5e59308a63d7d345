//! `record.json` text through `runs::RunRecord::parse` (what `RunRecord::read` does with a file's text).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(record) = runs::RunRecord::parse(Path::new("record.json"), text) {
        // A record that parses is used for its key, label and a comparison.
        let _ = record.key();
        let _ = record.profile_label();
        let _ = record.disagreement(&record);
        let _ = record.to_json();
    }
});
