//! `eval.json` text through `runs::parse_json::<EvalResult>` (what `read_json` and the report's loader parse).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(eval) = runs::parse_json::<runs::EvalResult>(Path::new("eval.json"), text) {
        let _ = eval.mode(true);
        let _ = eval.mode(false);
    }
});
