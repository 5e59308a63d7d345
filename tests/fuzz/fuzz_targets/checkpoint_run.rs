//! A run's `checkpoint.bin` (agents' run checkpoint, both kind tags) from bytes: raw, or as a payload behind a valid
//! header and checksum (see the crate docs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let kinds = [agents::run::CHECKPOINT_KIND, "agents-run-v1"];
    if let Some(bytes) = ppo_cim_fuzz::container(data, &kinds) {
        let _ = agents::run::checkpoint_bytes_finished(&bytes);
    }
});
