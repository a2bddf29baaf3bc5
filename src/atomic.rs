//! All-or-nothing output: a file is written to a temporary sibling and
//! renamed into place; a directory is built beside its target and swapped in.
//! A failed run never leaves a half-written file behind.

use std::fs;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

fn err(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |source| WriteError {
        path: path.to_path_buf(),
        source,
    }
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let dir = parent_of(path);
    fs::create_dir_all(&dir).map_err(err(&dir))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".dwt-stereo-")
        .tempfile_in(&dir)
        .map_err(err(&dir))?;
    std::io::Write::write_all(&mut tmp, bytes).map_err(err(path))?;
    // A temporary file is private (0600); the output is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(fs::Permissions::from_mode(0o644))
            .map_err(err(path))?;
    }
    tmp.persist(path).map_err(|e| WriteError {
        path: path.to_path_buf(),
        source: e.error,
    })?;
    Ok(())
}

/// Replaces directory `dir` by one holding exactly `files` (name, contents).
pub fn write_dir(dir: &Path, files: &[(String, String)]) -> Result<(), WriteError> {
    let parent = parent_of(dir);
    let leaf = dir
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    fs::create_dir_all(&parent).map_err(err(&parent))?;
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{leaf}.new-"))
        .tempdir_in(&parent)
        .map_err(err(&parent))?;
    for (name, text) in files {
        let p = tmp.path().join(name);
        fs::write(&p, text).map_err(err(&p))?;
    }
    let old = tempfile::Builder::new()
        .prefix(&format!(".{leaf}.old-"))
        .tempdir_in(&parent)
        .map_err(err(&parent))?;
    if dir.exists() {
        fs::rename(dir, old.path().join("d")).map_err(err(dir))?;
    }
    let new = tmp.keep();
    if let Err(e) = fs::rename(&new, dir) {
        let _ = fs::rename(old.path().join("d"), dir);
        let _ = fs::remove_dir_all(&new);
        return Err(WriteError {
            path: dir.to_path_buf(),
            source: e,
        });
    }
    Ok(())
}
