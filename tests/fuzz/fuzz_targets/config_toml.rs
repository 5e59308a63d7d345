//! A run folder's `config.toml` text through `agents::run::parse_config_file` (what `read_config_file` does with a
//! file's text), then the checks a configuration read back goes through.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok((config, _facts)) = agents::run::parse_config_file(Path::new("config.toml"), text) {
        let _ = config.validate();
        let _ = config.first_difference(&config);
        let _ = config.to_toml_string();
    }
});
