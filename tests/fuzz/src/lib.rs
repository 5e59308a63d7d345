//! Helpers the fuzz targets share.
//!
//! A checkpoint container ends in a CRC-32 of everything before it, so a mutated file almost never gets past the
//! checksum to the payload decoder. [`container`] lets a target also feed mutated bytes to the decoder behind a
//! valid header and checksum: the first input byte chooses between the raw bytes and the wrapped ones.

/// The container's magic bytes, as `nn::checkpoint::MAGIC`.
pub use nn::checkpoint::{FORMAT_VERSION, MAGIC, crc32};

/// A checkpoint file holding `payload` under `kind`, with the format's header and a correct checksum (the layout
/// of `nn::checkpoint::encode_to_vec`).
pub fn wrap(kind: &str, payload: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(MAGIC.len() + 4 + 2 + kind.len() + 8 + payload.len() + 4);
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(kind.len() as u16).to_le_bytes());
    bytes.extend_from_slice(kind.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    let crc = crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

/// The file bytes a fuzz input stands for: with an even first byte, the rest of the input as it is; with an odd
/// one, the rest wrapped as a payload under `kinds[(first >> 1) % kinds.len()]` by [`wrap`].
pub fn container(data: &[u8], kinds: &[&str]) -> Option<Vec<u8>> {
    let (&first, rest) = data.split_first()?;
    if first & 1 == 0 {
        Some(rest.to_vec())
    } else {
        let kind = kinds[usize::from(first >> 1) % kinds.len()];
        Some(wrap(kind, rest))
    }
}

/// The payload of checkpoint file bytes made by [`wrap`] or `nn::checkpoint::encode_to_vec` (none when the header
/// does not parse): for making seed inputs in payload form.
pub fn payload(file: &[u8]) -> Option<&[u8]> {
    let kind_len = usize::from(u16::from_le_bytes(file.get(12..14)?.try_into().ok()?));
    let start = 14 + kind_len + 8;
    file.get(start..file.len().checked_sub(4)?)
}
