//! Reading inputs with size limits, and writing outputs atomically.
//!
//! Outputs are written to a temporary file in the target's folder and
//! renamed over the target only when complete, so a failed run never leaves
//! a half-written or truncated file behind. `-` means standard output.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::Error;

/// What a writer produced: one file's bytes, or a folder's files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Written {
    File(Vec<u8>),
    Folder(Vec<OutputFile>),
}

/// One file of a multi-file output, relative to the output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    pub path: String,
    pub bytes: Vec<u8>,
}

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
    let too_big = || Error::Read {
        path: path.display().to_string(),
        reason: format!("larger than the {} MiB stsc reads", max_bytes >> 20),
    };
    // Refuse an over-large regular file before reading a byte of it; a
    // stream (a pipe) is capped while reading.
    if meta.is_file() && meta.len() > max_bytes {
        return Err(too_big());
    }
    let mut bytes = Vec::with_capacity(meta.len().min(max_bytes) as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(read_err)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big());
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
    // A device or a pipe (`-o /dev/null`, a FIFO) is written as it is:
    // renaming a file over it would replace it, and there is nothing
    // half-written to avoid.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let mut target = std::fs::OpenOptions::new().write(true).open(path).map_err(write_err)?;
        return target.write_all(bytes).and_then(|()| target.flush()).map_err(write_err);
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::Builder::new().prefix(".stsc-").suffix(".tmp").tempfile_in(&folder).map_err(write_err)?;
    tmp.write_all(bytes).map_err(write_err)?;
    tmp.flush().map_err(write_err)?;
    // The temporary file is private; the output keeps the target's
    // permissions if it exists, else gets those of an ordinary new file.
    match std::fs::metadata(path) {
        Ok(meta) => std::fs::set_permissions(tmp.path(), meta.permissions()),
        Err(_) => set_ordinary_permissions(tmp.path(), false),
    }
    .map_err(write_err)?;
    tmp.persist(path).map_err(|e| write_err(e.error))?;
    Ok(())
}

/// Writes a folder of `files` (paths relative to `path`) atomically: the
/// files go to a temporary folder beside the target, which is renamed into
/// place when complete. An existing non-empty folder is replaced only with
/// `force` (and then only once the new one is complete).
pub fn write_folder_atomic(path: &Path, files: &[OutputFile], force: bool) -> Result<(), Error> {
    let write_err = |e: std::io::Error| Error::Write { path: path.display().to_string(), reason: describe_io(&e) };
    let shown = path.display().to_string();
    if path.is_file() {
        return Err(Error::Write { path: shown, reason: "it is a file, not a folder".into() });
    }
    let occupied = path.is_dir() && std::fs::read_dir(path).map_err(write_err)?.next().is_some();
    if occupied && !force {
        return Err(Error::Write {
            path: shown,
            reason: "the folder exists and is not empty; pass `--force` to replace it".into(),
        });
    }
    let trimmed = path.components().collect::<PathBuf>();
    let parent = match trimmed.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::Builder::new().prefix(".stsc-").tempdir_in(&parent).map_err(write_err)?;
    for file in files {
        let rel = Path::new(&file.path);
        let safe = rel.components().all(|c| matches!(c, std::path::Component::Normal(_)));
        if !safe {
            return Err(Error::Write {
                path: shown,
                reason: format!("refusing to write `{}` outside the folder", file.path),
            });
        }
        let target = tmp.path().join(rel);
        if let Some(dir) = target.parent() {
            std::fs::create_dir_all(dir).map_err(write_err)?;
        }
        std::fs::write(&target, &file.bytes).map_err(write_err)?;
    }
    let staged = tmp.keep();
    // The temporary folder is private (0700): give the folder and what it
    // holds ordinary permissions.
    let mut dirs = vec![staged.clone()];
    while let Some(dir) = dirs.pop() {
        set_ordinary_permissions(&dir, true).map_err(write_err)?;
        for entry in std::fs::read_dir(&dir).map_err(write_err)? {
            let entry = entry.map_err(write_err)?.path();
            if entry.is_dir() {
                dirs.push(entry);
            } else {
                set_ordinary_permissions(&entry, false).map_err(write_err)?;
            }
        }
    }
    let result = (|| {
        if path.is_dir() {
            // Move the old folder aside, the new one in, then drop the old.
            let aside = tempfile::Builder::new().prefix(".stsc-old-").tempdir_in(&parent)?.keep();
            std::fs::remove_dir(&aside)?;
            std::fs::rename(&trimmed, &aside)?;
            if let Err(e) = std::fs::rename(&staged, &trimmed) {
                let _ = std::fs::rename(&aside, &trimmed);
                return Err(e);
            }
            std::fs::remove_dir_all(&aside)
        } else {
            std::fs::rename(&staged, &trimmed)
        }
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_dir_all(&staged);
        return Err(write_err(e));
    }
    Ok(())
}

/// Gives a new file (0644) or folder (0755) ordinary permissions on Unix,
/// where temporary files are private (0600, 0700); elsewhere they already
/// are ordinary.
fn set_ordinary_permissions(path: &Path, folder: bool) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(if folder { 0o755 } else { 0o644 }))
    }
    #[cfg(not(unix))]
    {
        let _ = (path, folder);
        Ok(())
    }
}

/// Writes what a writer produced: a file (atomically, or to standard
/// output) or a folder.
pub fn write_written(dest: &Destination, written: &Written, force: bool) -> Result<(), Error> {
    match (written, dest) {
        (Written::File(bytes), _) => write_output(dest, bytes),
        (Written::Folder(files), Destination::File(path)) => write_folder_atomic(path, files, force),
        (Written::Folder(_), Destination::Stdout) => {
            Err(Error::Usage("a project folder cannot go to standard output; give `-o FOLDER`".into()))
        }
    }
}

/// Refuses an output that would overwrite one of the command's inputs.
pub fn ensure_not_an_input(dest: &Destination, inputs: &[&Path]) -> Result<(), Error> {
    let Some(out) = dest.path() else { return Ok(()) };
    let Ok(out) = std::fs::canonicalize(out) else { return Ok(()) };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i == out || i.starts_with(&out)) {
            return Err(Error::Usage(format!("refusing to overwrite the input `{}` with the output", input.display())));
        }
    }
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

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_to_not_replaced() {
        // `-o /dev/null` must leave the device a device.
        let null = Path::new("/dev/null");
        write_file_atomic(null, b"discarded").unwrap();
        let meta = std::fs::metadata(null).unwrap();
        assert!(!meta.is_file(), "/dev/null became a regular file");
        use std::os::unix::fs::FileTypeExt;
        assert!(meta.file_type().is_char_device());
    }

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
    fn folders_are_written_whole_and_replaced_only_with_force() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("stand");
        let files = |text: &str| {
            vec![
                OutputFile { path: "stand.pml".into(), bytes: text.as_bytes().to_vec() },
                OutputFile { path: "behavior_1/behavior.xar".into(), bytes: b"<xml/>".to_vec() },
            ]
        };
        write_folder_atomic(&target, &files("one"), false).unwrap();
        assert_eq!(std::fs::read_to_string(target.join("stand.pml")).unwrap(), "one");
        assert!(target.join("behavior_1/behavior.xar").is_file());
        let err = write_folder_atomic(&target, &files("two"), false).unwrap_err().to_string();
        assert!(err.contains("--force"), "{err}");
        assert_eq!(std::fs::read_to_string(target.join("stand.pml")).unwrap(), "one", "untouched without --force");
        write_folder_atomic(&target, &files("two"), true).unwrap();
        assert_eq!(std::fs::read_to_string(target.join("stand.pml")).unwrap(), "two");
        // Nothing else is left in the parent folder.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let escape = vec![OutputFile { path: "../evil".into(), bytes: vec![] }];
        assert!(write_folder_atomic(&dir.path().join("x"), &escape, false).is_err());
        assert!(!dir.path().join("evil").exists());
    }

    #[cfg(unix)]
    #[test]
    fn outputs_get_ordinary_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stand.py");
        write_file_atomic(&path, b"x").unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().permissions().mode() & 0o777, 0o644);
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        write_file_atomic(&path, b"y").unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().permissions().mode() & 0o777, 0o755, "kept");
        let folder = dir.path().join("Stand");
        let files = vec![OutputFile { path: "a/b.xar".into(), bytes: vec![] }];
        write_folder_atomic(&folder, &files, false).unwrap();
        assert_eq!(std::fs::metadata(&folder).unwrap().permissions().mode() & 0o777, 0o755);
        assert_eq!(std::fs::metadata(folder.join("a")).unwrap().permissions().mode() & 0o777, 0o755);
    }

    #[test]
    fn outputs_never_overwrite_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.py");
        std::fs::write(&input, "x").unwrap();
        let same = Destination::File(dir.path().join(".").join("in.py"));
        assert!(ensure_not_an_input(&same, &[&input]).is_err());
        let other = Destination::File(dir.path().join("out.py"));
        assert!(ensure_not_an_input(&other, &[&input]).is_ok());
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
