//! `--set key=value` overrides: the input's NUL-separated parts (a shell argument holds any byte but NUL, newlines
//! included) are split at their first `=` as `cargo xtask train` splits a flag, and the pairs are applied by
//! `agents::run::resolve_config` to the quick Pendulum PPO-Clip configuration.
#![no_main]

use agents::config::Algo;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let sets: Vec<(String, String)> = text
        .split('\0')
        .filter_map(|arg| arg.split_once('='))
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect();
    let _ = agents::run::resolve_config("quick", "pendulum", Algo::PPO_CLIP, 0, None, &sets);
});
