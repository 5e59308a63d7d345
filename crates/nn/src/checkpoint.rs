//! A generic, versioned, checksummed, atomically written container for any `serde` value, and network checkpoints
//! (an [`Mlp`] with its optimiser state) built on it.
//!
//! # File layout (format version 1, all integers little-endian)
//! | bytes            | content                                                              |
//! |------------------|----------------------------------------------------------------------|
//! | 8                | magic `89 4E 4E 43 4B 50 54 0A` (`\x89NNCKPT\n`)                     |
//! | 4                | format version (u32)                                                 |
//! | 2                | kind length k (u16, ≤ [`MAX_KIND_LEN`])                              |
//! | k                | kind tag, UTF-8 (what the payload is, e.g. `"nn.mlp+adam"`)          |
//! | 8                | payload length n (u64)                                               |
//! | n                | payload: the value, `bincode` 2 serde encoding, `config::standard()` |
//! | 4                | CRC-32 (IEEE 802.3, reflected, as zlib's `crc32`) of all bytes above |
//!
//! The magic's high first byte and trailing newline catch 7-bit and newline-translating transfers, as PNG's do.
//! Reading checks, in this order: magic, version (a newer one is reported as such, since its layout may differ),
//! lengths against the file size (truncation), trailing bytes, checksum (corruption), kind, then decoding (which also
//! runs the value's own validation, e.g. a network's parameter count). Each failure is its own
//! [`CheckpointError`] variant naming the file; nothing panics and nothing half-decoded is returned.
//!
//! Writing is atomic: the bytes go to a temporary file in the target's directory, are fsynced, and the temporary file
//! is renamed over the target (then the directory is fsynced, on Unix). A crash leaves either the old file or the new
//! one, never a mix.
//!
//! ```
//! use nn::checkpoint::{load, save_atomic};
//! #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
//! struct RunState { update: u64, beta: f64 }
//! let dir = std::env::temp_dir().join(format!("nn-doc-ckpt-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("run.ckpt");
//! save_atomic(&path, "agents.run", &RunState { update: 7, beta: 1.5 })?;
//! let back: RunState = load(&path, "agents.run")?;
//! assert_eq!(back, RunState { update: 7, beta: 1.5 });
//! assert!(matches!(load::<RunState>(&path, "other"), Err(nn::checkpoint::CheckpointError::WrongKind { .. })));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), nn::checkpoint::CheckpointError>(())
//! ```

use std::fs;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::{Mlp, MlpConfig, Optimizer};

/// The file's first eight bytes.
pub const MAGIC: [u8; 8] = *b"\x89NNCKPT\n";
/// The format version this crate writes and the newest it reads.
pub const FORMAT_VERSION: u32 = 1;
/// Longest accepted kind tag, in bytes.
pub const MAX_KIND_LEN: usize = 256;

const HEADER_FIXED: usize = 8 + 4 + 2;

/// Why a checkpoint could not be written or read. Every variant names the file (`<memory>` for byte buffers).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The operating system refused a read, write, fsync or rename.
    #[error("{}: {action}: {source}", path.display())]
    Io {
        /// The file involved.
        path: PathBuf,
        /// What was being done, e.g. `"rename temporary file into place"`.
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file does not start with [`MAGIC`]: not a checkpoint of this crate.
    #[error("{}: not an nn checkpoint (first bytes {found:02x?}, expected {MAGIC:02x?})", path.display())]
    BadMagic {
        /// The file.
        path: PathBuf,
        /// Its first (up to 8) bytes.
        found: Vec<u8>,
    },
    /// Written by a newer version of this crate (or the version field is corrupt).
    #[error(
        "{}: format version {found} is newer than the newest this build reads ({supported}); upgrade nn",
        path.display()
    )]
    NewerVersion {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// [`FORMAT_VERSION`].
        supported: u32,
    },
    /// The file ends before the lengths in its header say it should.
    #[error("{}: truncated: {needed} bytes needed to read the {part}, the file has {len}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Which part could not be read (`"version"`, `"payload"`, `"checksum"`, ...).
        part: &'static str,
        /// Bytes needed up to the end of that part.
        needed: u64,
        /// Actual file length.
        len: u64,
    },
    /// Bytes follow the checksum: the file was appended to or is not what its header says.
    #[error("{}: {extra} unexpected bytes after the checksum", path.display())]
    TrailingBytes {
        /// The file.
        path: PathBuf,
        /// How many.
        extra: u64,
    },
    /// The checksum does not match the content: the file is corrupt.
    #[error("{}: corrupt: CRC-32 stored {stored:#010x}, computed {computed:#010x}", path.display())]
    ChecksumMismatch {
        /// The file.
        path: PathBuf,
        /// Checksum in the file.
        stored: u32,
        /// Checksum of the content.
        computed: u32,
    },
    /// A header field is out of range (after the checksum verified, so written that way).
    #[error("{}: malformed header: {reason}", path.display())]
    MalformedHeader {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file holds another kind of value.
    #[error("{}: holds a {found:?} checkpoint, expected {expected:?}", path.display())]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// The kind asked for.
        expected: String,
        /// The kind in the file.
        found: String,
    },
    /// The payload (intact, right kind) does not decode into the requested type, or fails its validation.
    #[error("{}: payload does not decode as {kind:?}: {message}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// Kind tag.
        kind: String,
        /// The decoder's or validator's message.
        message: String,
    },
    /// The value could not be encoded.
    #[error("{}: cannot encode {kind:?}: {message}", path.display())]
    Encode {
        /// The target file.
        path: PathBuf,
        /// Kind tag.
        kind: String,
        /// The encoder's message.
        message: String,
    },
    /// The kind tag is empty, too long or not valid for writing.
    #[error("invalid kind tag {kind:?}: {reason}")]
    InvalidKind {
        /// The tag.
        kind: String,
        /// Why.
        reason: &'static str,
    },
    /// A network checkpoint holds a network of another shape than the one asked for.
    #[error("{}: network shape differs: file has {found}, expected {expected}", path.display())]
    ShapeMismatch {
        /// The file.
        path: PathBuf,
        /// The expected configuration.
        expected: String,
        /// The configuration in the file.
        found: String,
    },
}

fn memory_path() -> PathBuf {
    PathBuf::from("<memory>")
}

/// CRC-32 (IEEE 802.3 polynomial 0xEDB88320 reflected, init and final XOR 0xFFFFFFFF), as zlib's `crc32`, computed
/// by the `crc32fast` crate (the same checksum the hand-written table computed before it, so checkpoints are
/// unchanged). Check value: `crc32(b"123456789") == 0xCBF43926`.
///
/// ```
/// assert_eq!(nn::checkpoint::crc32(b"123456789"), 0xCBF4_3926);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

fn check_kind(kind: &str) -> Result<(), CheckpointError> {
    if kind.is_empty() {
        return Err(CheckpointError::InvalidKind {
            kind: kind.into(),
            reason: "must not be empty",
        });
    }
    if kind.len() > MAX_KIND_LEN {
        return Err(CheckpointError::InvalidKind {
            kind: kind.into(),
            reason: "longer than MAX_KIND_LEN bytes",
        });
    }
    Ok(())
}

/// The complete file bytes for `value` tagged `kind`.
pub fn encode_to_vec<T: Serialize + ?Sized>(
    kind: &str,
    value: &T,
) -> Result<Vec<u8>, CheckpointError> {
    check_kind(kind)?;
    let payload =
        bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| {
            CheckpointError::Encode {
                path: memory_path(),
                kind: kind.into(),
                message: e.to_string(),
            }
        })?;
    let mut bytes = Vec::with_capacity(HEADER_FIXED + kind.len() + 8 + payload.len() + 4);
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(kind.len() as u16).to_le_bytes());
    bytes.extend_from_slice(kind.as_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&payload);
    let crc = crc32(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    Ok(bytes)
}

/// Decodes file bytes produced by [`encode_to_vec`], checking everything listed in the module docs.
pub fn decode_from_slice<T: DeserializeOwned>(
    bytes: &[u8],
    kind: &str,
) -> Result<T, CheckpointError> {
    decode_inner(bytes, kind, &memory_path())
}

fn read_array<const N: usize>(
    bytes: &[u8],
    at: usize,
    part: &'static str,
    path: &Path,
) -> Result<[u8; N], CheckpointError> {
    let end = at.saturating_add(N);
    match bytes.get(at..end) {
        Some(s) => {
            let mut a = [0u8; N];
            a.copy_from_slice(s);
            Ok(a)
        }
        None => Err(CheckpointError::Truncated {
            path: path.into(),
            part,
            needed: end as u64,
            len: bytes.len() as u64,
        }),
    }
}

/// The verified parts of a container.
struct Container<'a> {
    kind: &'a str,
    payload: &'a [u8],
}

/// All structural checks of the module docs up to and including the checksum and the kind tag's encoding.
fn parse_container<'a>(bytes: &'a [u8], path: &Path) -> Result<Container<'a>, CheckpointError> {
    let len = bytes.len() as u64;
    let head = &bytes[..bytes.len().min(MAGIC.len())];
    if head != &MAGIC[..head.len()] {
        return Err(CheckpointError::BadMagic {
            path: path.into(),
            found: head.to_vec(),
        });
    }
    if head.len() < MAGIC.len() {
        return Err(CheckpointError::Truncated {
            path: path.into(),
            part: "magic",
            needed: MAGIC.len() as u64,
            len,
        });
    }
    let version = u32::from_le_bytes(read_array(bytes, 8, "format version", path)?);
    if version > FORMAT_VERSION {
        return Err(CheckpointError::NewerVersion {
            path: path.into(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let kind_len = u16::from_le_bytes(read_array(bytes, 12, "kind length", path)?) as usize;
    let kind_start = HEADER_FIXED;
    let kind_end = kind_start + kind_len;
    let payload_len = u64::from_le_bytes(read_array(bytes, kind_end, "payload length", path)?);
    let payload_start = kind_end + 8;
    let payload_end = (payload_start as u64).saturating_add(payload_len);
    if payload_end > len {
        return Err(CheckpointError::Truncated {
            path: path.into(),
            part: "payload",
            needed: payload_end,
            len,
        });
    }
    let payload_end = payload_end as usize;
    let stored = u32::from_le_bytes(read_array(bytes, payload_end, "checksum", path)?);
    let file_end = payload_end + 4;
    if bytes.len() > file_end {
        return Err(CheckpointError::TrailingBytes {
            path: path.into(),
            extra: (bytes.len() - file_end) as u64,
        });
    }
    let computed = crc32(&bytes[..payload_end]);
    if stored != computed {
        return Err(CheckpointError::ChecksumMismatch {
            path: path.into(),
            stored,
            computed,
        });
    }
    if version == 0 {
        return Err(CheckpointError::MalformedHeader {
            path: path.into(),
            reason: "format version 0".into(),
        });
    }
    let kind = std::str::from_utf8(&bytes[kind_start..kind_end]).map_err(|e| {
        CheckpointError::MalformedHeader {
            path: path.into(),
            reason: format!("kind tag is not UTF-8: {e}"),
        }
    })?;
    Ok(Container {
        kind,
        payload: &bytes[payload_start..payload_end],
    })
}

/// The most bytes of values one payload byte can stand for when decoded: a one-byte varint read as a `u128`
/// (ChaCha's word position). Strings and byte arrays claim what they read, other sequences grow as they are read.
const CLAIMED_PER_PAYLOAD_BYTE: u64 = 16;
const LIMIT_16_MIB: u64 = 1 << 24;
const LIMIT_1_GIB: u64 = 1 << 30;
#[cfg(target_pointer_width = "64")]
const LIMIT_64_GIB: u64 = 1 << 36;

/// bincode's `standard()` decoding of `payload`, with a limit on the bytes the decoded values may claim of at least
/// [`CLAIMED_PER_PAYLOAD_BYTE`] × the payload's length (the smallest of a few powers of two), so no valid payload
/// meets it. Without a limit bincode allocates a string's or byte array's declared length before reading it: a
/// payload of a few bytes declaring 2⁶⁴ − 1 of them would end the process (capacity overflow or failed allocation)
/// instead of being a decode error. The limit is a const generic, hence the fixed steps.
fn decode_bounded<T: DeserializeOwned>(
    payload: &[u8],
) -> Result<(T, usize), bincode::error::DecodeError> {
    use bincode::serde::decode_from_slice;
    let standard = bincode::config::standard();
    let bound = (payload.len() as u64)
        .saturating_mul(CLAIMED_PER_PAYLOAD_BYTE)
        .saturating_add(64);
    match bound {
        0..=LIMIT_16_MIB => decode_from_slice(payload, standard.with_limit::<{ 1 << 24 }>()),
        0..=LIMIT_1_GIB => decode_from_slice(payload, standard.with_limit::<{ 1 << 30 }>()),
        #[cfg(target_pointer_width = "64")]
        0..=LIMIT_64_GIB => decode_from_slice(payload, standard.with_limit::<{ 1 << 36 }>()),
        // Payloads over 4 GiB (64 MiB on 32-bit targets): unbounded, as before.
        _ => decode_from_slice(payload, standard),
    }
}

fn decode_payload<T: DeserializeOwned>(
    payload: &[u8],
    kind: &str,
    path: &Path,
) -> Result<T, CheckpointError> {
    let decode_error = |message: String| CheckpointError::Decode {
        path: path.into(),
        kind: kind.into(),
        message,
    };
    let (value, used) = decode_bounded::<T>(payload).map_err(|e| decode_error(e.to_string()))?;
    if used != payload.len() {
        return Err(decode_error(format!(
            "{} of {} payload bytes left over",
            payload.len() - used,
            payload.len()
        )));
    }
    Ok(value)
}

fn decode_inner<T: DeserializeOwned>(
    bytes: &[u8],
    kind: &str,
    path: &Path,
) -> Result<T, CheckpointError> {
    let container = parse_container(bytes, path)?;
    if container.kind != kind {
        return Err(CheckpointError::WrongKind {
            path: path.into(),
            expected: kind.into(),
            found: container.kind.into(),
        });
    }
    decode_payload(container.payload, kind, path)
}

/// Writes `value` tagged `kind` to `path` atomically (see the module docs). Creates no directories.
pub fn save_atomic<T: Serialize + ?Sized>(
    path: impl AsRef<Path>,
    kind: &str,
    value: &T,
) -> Result<(), CheckpointError> {
    let path = path.as_ref();
    let bytes = encode_to_vec(kind, value).map_err(|e| match e {
        CheckpointError::Encode { kind, message, .. } => CheckpointError::Encode {
            path: path.into(),
            kind,
            message,
        },
        other => other,
    })?;
    write_atomic(path, &bytes)
}

/// Reads a value of kind `kind` from `path`.
pub fn load<T: DeserializeOwned>(path: impl AsRef<Path>, kind: &str) -> Result<T, CheckpointError> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    decode_inner(&bytes, kind, path)
}

/// The whole file at `path`; the error names the path and the action.
fn read_bytes(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.into(),
        action: "read",
        source,
    })
}

/// Writes `bytes` to `path` through the workspace's one atomic write, [`durable::write_atomic`] (a fsynced temporary
/// file in the same directory, a rename, a fsync of the directory); only the error type differs.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    durable::write_atomic(path, bytes).map_err(|e| CheckpointError::Io {
        path: e.path,
        action: e.action,
        source: e.source,
    })
}

/// Kind tag of a network checkpoint with optimiser `name`, e.g. `"nn.mlp+adam"`.
pub fn network_kind(optimizer_name: &str) -> String {
    format!("nn.mlp+{optimizer_name}")
}

#[derive(Serialize)]
struct NetworkCheckpointRef<'a, O> {
    network: &'a Mlp,
    optimizer: &'a O,
}

#[derive(Deserialize)]
struct NetworkCheckpoint<O> {
    network: Mlp,
    optimizer: O,
}

/// Saves a network and its optimiser state (atomically; kind [`network_kind`]`(O::name())`). Parameters and
/// optimiser moments round-trip bit for bit; gradients are not saved.
///
/// ```
/// use nn::{Adam, AdamConfig, Init, Mlp, MlpConfig, checkpoint};
/// use rand::SeedableRng;
/// let config = MlpConfig::paper(3, 2)?;
/// let net = Mlp::new(config.clone(), &Init::ppo_actor(), &mut rand_chacha::ChaCha8Rng::seed_from_u64(0))?;
/// let adam = Adam::new(net.n_params(), AdamConfig::default());
/// let path = std::env::temp_dir().join(format!("nn-doc-net-{}.ckpt", std::process::id()));
/// checkpoint::save_network(&path, &net, &adam)?;
/// let (net2, adam2): (Mlp, Adam) = checkpoint::load_network(&path, &config)?;
/// assert_eq!((net2, adam2), (net, adam));
/// // Another shape is a typed error.
/// let other = MlpConfig::paper(4, 2)?;
/// assert!(matches!(
///     checkpoint::load_network::<Adam>(&path, &other),
///     Err(checkpoint::CheckpointError::ShapeMismatch { .. })
/// ));
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn save_network<O: Optimizer + Serialize>(
    path: impl AsRef<Path>,
    network: &Mlp,
    optimizer: &O,
) -> Result<(), CheckpointError> {
    save_atomic(
        path,
        &network_kind(O::name()),
        &NetworkCheckpointRef { network, optimizer },
    )
}

/// Loads a network checkpoint written by [`save_network`], requiring the network's configuration to equal
/// `expected` and the optimiser state to match its parameter count.
pub fn load_network<O: Optimizer + DeserializeOwned>(
    path: impl AsRef<Path>,
    expected: &MlpConfig,
) -> Result<(Mlp, O), CheckpointError> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    decode_network_inner(&bytes, expected, path)
}

/// [`load_network`] of file bytes already in memory (errors name the path `<memory>`).
pub fn decode_network_from_slice<O: Optimizer + DeserializeOwned>(
    bytes: &[u8],
    expected: &MlpConfig,
) -> Result<(Mlp, O), CheckpointError> {
    decode_network_inner(bytes, expected, &memory_path())
}

fn decode_network_inner<O: Optimizer + DeserializeOwned>(
    bytes: &[u8],
    expected: &MlpConfig,
    path: &Path,
) -> Result<(Mlp, O), CheckpointError> {
    let container = parse_container(bytes, path)?;
    let kind = network_kind(O::name());
    if container.kind != kind {
        return Err(CheckpointError::WrongKind {
            path: path.into(),
            expected: kind,
            found: container.kind.into(),
        });
    }
    let checkpoint: NetworkCheckpoint<O> = decode_payload(container.payload, &kind, path)?;
    if checkpoint.network.config() != expected {
        return Err(CheckpointError::ShapeMismatch {
            path: path.into(),
            expected: format!("{expected:?}"),
            found: format!("{:?}", checkpoint.network.config()),
        });
    }
    if checkpoint.optimizer.n_params() != checkpoint.network.n_params() {
        return Err(CheckpointError::Decode {
            path: path.into(),
            kind,
            message: format!(
                "optimiser state has {} parameters, the network {}",
                checkpoint.optimizer.n_params(),
                checkpoint.network.n_params()
            ),
        });
    }
    Ok((checkpoint.network, checkpoint.optimizer))
}
