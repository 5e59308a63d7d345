//! A network checkpoint (`nn::checkpoint::save_network`'s file) from bytes: raw, or as a payload behind a valid
//! header and checksum (see the crate docs). The expected shape is the seeds' (3 → 4 → 2).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nn::{Adam, MlpConfig, checkpoint};

fuzz_target!(|data: &[u8]| {
    let kind = checkpoint::network_kind("adam");
    if let Some(bytes) = ppo_cim_fuzz::container(data, &[&kind]) {
        let expected = MlpConfig::new(3, &[4], 2).expect("a valid shape");
        if let Ok((net, adam)) = checkpoint::decode_network_from_slice::<Adam>(&bytes, &expected) {
            // What a loaded network is used for must not panic either.
            let mut scratch = nn::SingleScratch::default();
            let _ = net.forward_single(&[0.5, -1.0, 2.0], &mut scratch);
            let _ = adam;
        }
    }
});
