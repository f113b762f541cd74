//! One run per output directory: `sphflume.lock` in the directory, held with an advisory
//! exclusive lock (`flock`) for as long as the job runs and holding the owner's pid. The
//! kernel drops the lock when its process ends however it ends, so a lock file left by a
//! killed run is stale by construction: the next run takes it over and says so.
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Name of the lock file in a job directory.
pub const LOCK: &str = "sphflume.lock";

/// The lock on a job directory, released (and its file removed) on drop.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

/// Why the lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds it.
    #[error("{path}: the directory is in use by sphflume process {pid} (one run per output directory: wait for it, stop it, or choose another --out)")]
    Held {
        /// The lock file.
        path: String,
        /// The holder's pid as it wrote it ("unknown" if unreadable).
        pid: String,
    },
    /// The lock file could not be created or locked.
    #[error("{path}: {source}")]
    Io {
        /// The lock file.
        path: String,
        /// What failed.
        source: std::io::Error,
    },
}

impl DirLock {
    /// Take the lock of directory `dir` (which must exist), or say who holds it.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        let path = dir.join(LOCK);
        let io = |source| LockError::Io {
            path: path.display().to_string(),
            source,
        };
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let mut pid = String::new();
                    let _ = file.read_to_string(&mut pid);
                    let pid = pid.trim();
                    return Err(LockError::Held {
                        path: path.display().to_string(),
                        pid: if pid.is_empty() { "unknown" } else { pid }.to_string(),
                    });
                }
                Err(TryLockError::Error(e)) => return Err(io(e)),
            }
            // The holder before us may have removed the file between our open and our lock:
            // then we hold a lock on a name nobody else sees, and start again.
            let same = std::fs::metadata(&path)
                .ok()
                .zip(file.metadata().ok())
                .is_some_and(|(a, b)| a.ino() == b.ino() && a.dev() == b.dev());
            if !same {
                continue;
            }
            let mut old = String::new();
            let _ = file.read_to_string(&mut old);
            let old = old.trim();
            if !old.is_empty() {
                tracing::warn!(
                    "{}: taking over the stale lock of process {old}, which is no longer running",
                    path.display()
                );
            }
            file.set_len(0).map_err(io)?;
            file.rewind().map_err(io)?;
            writeln!(file, "{}", std::process::id()).map_err(io)?;
            file.sync_all().map_err(io)?;
            return Ok(Self { file, path });
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still held, so no other process can lock this name in between.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}
