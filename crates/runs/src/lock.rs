//! One owner per run folder: an exclusive OS lock on `<run folder>/run.lock`, held while a process trains or
//! evaluates the run.
//!
//! The lock is the operating system's (`File::try_lock`, `flock` on Linux), not the file's existence: it belongs to
//! the open file and ends with the process, so a lock left by a killed process never blocks the next one, while a
//! second process (or a second open in the same process) is refused at once. The file's text names the holder — pid,
//! host and start time — for the refusal message; it is left behind after the run and means nothing on its own.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The lock file's name inside a run folder.
pub const LOCK_FILE: &str = crate::files::LOCK;

/// An exclusive hold on a run folder; released when dropped (or when the process ends, however it ends).
#[derive(Debug)]
pub struct RunLock {
    // Only held: the OS lock lives as long as this open file.
    _file: File,
    path: PathBuf,
}

impl RunLock {
    /// Takes the lock of `dir` (which must exist) or fails at once with [`Error::Locked`] naming the holder.
    pub fn acquire(dir: &Path) -> Result<RunLock> {
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| Error::io(&path, "open", e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                // The holder may be between truncating and writing its line: then it is unknown, not an error.
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(Error::Locked {
                    dir: dir.to_owned(),
                    holder: if holder.is_empty() {
                        "an unknown process (its lock file is still being written)".to_owned()
                    } else {
                        holder.to_owned()
                    },
                });
            }
            Err(TryLockError::Error(e)) => return Err(Error::io(&path, "lock", e)),
        }
        let line = format!(
            "pid {} on host {}, started {}\n",
            std::process::id(),
            host_name(),
            utc_now()
        );
        (|| {
            file.set_len(0)?;
            file.rewind()?;
            file.write_all(line.as_bytes())
        })()
        .map_err(|e| Error::io(&path, "write the holder", e))?;
        Ok(RunLock { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_owned())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// The current time as `YYYY-MM-DD HH:MM:SS UTC` (civil-from-days, H. Hinnant's algorithm; no date crate needed).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_holder_is_refused_by_name_and_the_lock_ends_with_its_owner() {
        let dir = std::env::temp_dir().join(format!("runs-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = RunLock::acquire(&dir).unwrap();
        let e = RunLock::acquire(&dir).unwrap_err();
        let pid = format!("pid {}", std::process::id());
        assert!(
            matches!(&e, Error::Locked { holder, .. } if holder.contains(&pid) && holder.contains("UTC")),
            "{e}"
        );
        drop(first);
        // The file stays behind; only the OS lock mattered.
        assert!(dir.join(LOCK_FILE).is_file());
        drop(RunLock::acquire(&dir).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn utc_dates_are_civil_dates() {
        let text = utc_now();
        // e.g. 2026-12-15 06:28:06 UTC
        assert_eq!(text.len(), 23, "{text}");
        let year: i32 = text[..4].parse().unwrap();
        assert!((2025..2200).contains(&year), "{text}");
    }
}
