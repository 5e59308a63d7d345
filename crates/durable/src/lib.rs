//! The workspace's one atomic write: a file is replaced whole or not at all, and once the call returns the new
//! content survives a crash.
//!
//! A crate of its own, with no dependency, so that `nn` (checkpoints) and `runs` (every other file of a run folder,
//! the report's pages and figures) share one durability guarantee without `nn` depending on the run-folder
//! contract. Hand-written rather than taken from a crate, after looking at `atomic-write-file` 0.3 (which does
//! fsync the file, rename, and fsync the folder): when its rename fails (e.g. the target is a folder) it leaves its
//! temporary file behind, which this write must not (a test below checks it), and it pulls in a second `rand`
//! (0.10, with `getrandom` and `chacha20`) and `nix` beside the workspace's `rand` 0.9.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An operation of the atomic write that the operating system refused, with the file or folder it was on.
#[derive(Debug)]
pub struct WriteError {
    /// The file or folder.
    pub path: PathBuf,
    /// What was being done, e.g. `fsync temporary file`, `rename temporary file into place`.
    pub action: &'static str,
    /// The OS error.
    pub source: std::io::Error,
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {}: {}",
            self.path.display(),
            self.action,
            self.source
        )
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

fn io_error(path: impl Into<PathBuf>, action: &'static str, source: std::io::Error) -> WriteError {
    WriteError {
        path: path.into(),
        action,
        source,
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the target's folder, named by process and a per-process
/// counter (so threads of one process never share one), written, fsynced, renamed over the target, then the folder
/// fsynced (on Unix) so the rename itself is durable. A crash leaves the old file or the new one, never a mix; a
/// failed write removes its temporary file. Creates no folders.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| io_error(p, action, source)
    };
    let file_name = path.file_name().ok_or_else(|| {
        io_error(
            path,
            "take the file name",
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name"),
        )
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(
        ".tmp.{}.{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut file = File::create(&tmp).map_err(io("create temporary file", &tmp))?;
        file.write_all(bytes)
            .map_err(io("write temporary file", &tmp))?;
        file.sync_all().map_err(io("fsync temporary file", &tmp))?;
        drop(file);
        fs::rename(&tmp, path).map_err(io("rename temporary file into place", path))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
        return result;
    }
    // Make the rename itself durable. Directories cannot be opened for fsync on every platform; Unix can.
    #[cfg(unix)]
    File::open(&dir)
        .and_then(|d| d.sync_all())
        .map_err(io("fsync directory", &dir))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every writer shares one atomic write. Threads of one process writing the same file must not share a temporary
    /// file: the former record writer named it by pid alone, so a second writer truncated the first one's temporary
    /// file and the first rename took the other's file away (the loser failed with "No such file"). Fails before this
    /// fix with high probability (it races; 8 threads × 50 writes lost at least one rename on every try here), never
    /// after. A failed write leaves no temporary file behind and names the target.
    #[test]
    fn atomic_writes_from_threads_never_share_a_temporary_file() {
        let dir = std::env::temp_dir().join(format!("runs-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("run.json");
        let contents: Vec<String> = (0..8).map(|t| format!("{t}").repeat(4096 + t)).collect();
        std::thread::scope(|scope| {
            for text in &contents {
                let target = &target;
                scope.spawn(move || {
                    for _ in 0..50 {
                        write_atomic(target, text.as_bytes()).unwrap();
                    }
                });
            }
        });
        let last = std::fs::read_to_string(&target).unwrap();
        assert!(
            contents.contains(&last),
            "a torn file of {} bytes",
            last.len()
        );

        let as_dir = dir.join("a-folder");
        std::fs::create_dir_all(&as_dir).unwrap();
        let err = write_atomic(&as_dir, b"x").unwrap_err();
        assert!(err.to_string().contains("a-folder"), "{err}");
        let mut left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["a-folder", "run.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
