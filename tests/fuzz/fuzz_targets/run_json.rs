//! `run.json` text through `runs::parse_json::<RunInfo>` (what `read_json` and the report's loader parse).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(info) = runs::parse_json::<runs::RunInfo>(Path::new("run.json"), text) {
        let _ = info.key();
    }
});
