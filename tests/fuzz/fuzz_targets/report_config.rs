//! A run folder's `config.toml` text as the report reads it: `report::load::parse_config` (a TOML parse whose error
//! position is turned into a line and column, then the table flattened to dotted keys).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = report::load::parse_config(Path::new("config.toml"), text);
});
