//! Durable file writes: a file appears under its final name only whole, and stays there
//! through a power cut. Every writer of the pipeline (checkpoints, snapshots, outputs,
//! analysis products) goes through here, so this module depends on nothing else.
use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `contents` to `path` through a temporary file and a durable rename
/// ([`commit_part`]), so that readers never see a half-written file under
/// the final name. A failed write (a full disk) removes the temporary file and leaves the
/// file under `path`, if any, as it was.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    write_atomic_parts(path, &[contents])
}

/// [`write_atomic`] of the concatenation of `parts`.
pub fn write_atomic_parts(path: &Path, parts: &[&[u8]]) -> std::io::Result<()> {
    let tmp = part_path(path);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        for p in parts {
            f.write_all(p)?;
        }
        f.sync_all()
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    commit_part(&tmp, path)
}

/// Give the whole temporary file `tmp` its final name `path`, durably: the file's data reach
/// the disk before the rename, and the directory entry after it, so that a power cut leaves
/// either the old file or the whole new one under `path`, never an empty one.
pub fn commit_part(tmp: &Path, path: &Path) -> std::io::Result<()> {
    std::fs::File::open(tmp)?.sync_all()?;
    std::fs::rename(tmp, path)?;
    sync_dir(path)
}

/// Flush the directory entry of `path` (its parent directory) to the disk.
pub fn sync_dir(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => std::fs::File::open(d)?.sync_all(),
        _ => std::fs::File::open(".")?.sync_all(),
    }
}

/// `path` with `.part` inserted before the extension: `a/b.h5` → `a/b.part.h5`, so tools
/// that pick a format by extension still recognise the temporary file.
pub fn part_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!("{stem}.part.{}", ext.to_string_lossy()),
        None => format!("{stem}.part"),
    };
    path.with_file_name(name)
}
