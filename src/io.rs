//! Reading inputs with size limits, and writing outputs atomically.
//!
//! Outputs are written to a temporary file in the target's folder and
//! renamed over the target only when complete, so a failed run never leaves
//! a half-written or truncated file behind. `-` means standard output.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::Error;

/// Largest robot or pose description stsc reads, bytes.
pub const MAX_DESCRIPTION_BYTES: u64 = 4 << 20;
/// Largest motion file stsc reads, bytes.
pub const MAX_MOTION_BYTES: u64 = 256 << 20;

/// Reads a whole file as UTF-8 text, refusing files above `max_bytes`.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, Error> {
    let bytes = read_bytes(path, max_bytes)?;
    String::from_utf8(bytes).map_err(|e| Error::Read {
        path: path.display().to_string(),
        reason: format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
    })
}

/// Reads a whole file, refusing files above `max_bytes`.
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, Error> {
    let read_err = |e: std::io::Error| Error::Read { path: path.display().to_string(), reason: describe_io(&e) };
    let file = std::fs::File::open(path).map_err(read_err)?;
    let meta = file.metadata().map_err(read_err)?;
    if meta.is_dir() {
        return Err(Error::Read { path: path.display().to_string(), reason: "it is a folder, not a file".into() });
    }
    let mut bytes = Vec::with_capacity(meta.len().min(max_bytes) as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(read_err)?;
    if bytes.len() as u64 > max_bytes {
        return Err(Error::Read {
            path: path.display().to_string(),
            reason: format!("larger than the {} MiB stsc reads", max_bytes >> 20),
        });
    }
    Ok(bytes)
}

/// Where an output goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    Stdout,
    File(PathBuf),
}

impl Destination {
    /// `-` is standard output; anything else a path.
    pub fn parse(text: &str) -> Destination {
        if text == "-" { Destination::Stdout } else { Destination::File(text.into()) }
    }

    /// The path, if the destination is a file.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Destination::Stdout => None,
            Destination::File(p) => Some(p),
        }
    }
}

/// Writes `bytes` to `dest`: atomically (temporary file, then rename) for a
/// file, directly for standard output.
pub fn write_output(dest: &Destination, bytes: &[u8]) -> Result<(), Error> {
    match dest {
        Destination::Stdout => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|_| out.flush())
                .map_err(|e| Error::Write { path: "-".into(), reason: describe_io(&e) })
        }
        Destination::File(path) => write_file_atomic(path, bytes),
    }
}

/// Writes a file atomically: the target either keeps its old content or gets
/// all of `bytes`.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let write_err = |e: std::io::Error| Error::Write { path: path.display().to_string(), reason: describe_io(&e) };
    if path.is_dir() {
        return Err(Error::Write { path: path.display().to_string(), reason: "it is a folder".into() });
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::Builder::new().prefix(".stsc-").suffix(".tmp").tempfile_in(&folder).map_err(write_err)?;
    tmp.write_all(bytes).map_err(write_err)?;
    tmp.flush().map_err(write_err)?;
    tmp.persist(path).map_err(|e| write_err(e.error))?;
    Ok(())
}

/// An I/O error in words, without the "(os error N)" suffix.
pub fn describe_io(err: &std::io::Error) -> String {
    use std::io::ErrorKind;
    match err.kind() {
        ErrorKind::NotFound => "no such file or folder".into(),
        ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            let text = err.to_string();
            match text.find(" (os error") {
                Some(i) => text[..i].to_string(),
                None => text,
            }
            .to_lowercase()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_files_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.py");
        write_file_atomic(&path, b"first").unwrap();
        write_file_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        // No temporary files are left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // A missing folder is an error, and nothing is created.
        let missing = dir.path().join("nope").join("out.py");
        assert!(matches!(write_file_atomic(&missing, b"x"), Err(Error::Write { .. })));
    }

    #[test]
    fn reads_refuse_oversized_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.toml");
        std::fs::write(&path, vec![b'#'; 100]).unwrap();
        assert!(read_text(&path, 100).is_ok());
        let err = read_text(&path, 99).unwrap_err().to_string();
        assert!(err.contains("larger than"), "{err}");
    }
}
