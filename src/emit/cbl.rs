//! Writer for a Choregraphe `.cbl` box library holding the generated
//! Timeline box (formats.md §5.4), with the observed byte layout:
//!
//! * a Unix `ar` archive (GNU names, `name/`) with the members **in the
//!   order** `control.tar.gz`, `data.tar.gz`, `debian-binary`; mode
//!   `100666`, mtime, uid and gid 0;
//! * `debian-binary`: `2.0\r\n`;
//! * `control.tar.gz`: a ustar tar holding one empty file, `content`;
//! * `data.tar.gz`: a ustar tar holding, in this order, `.metadata`
//!   (`Type: ChoregrapheBoxLibrary`, `Version: 3.0`, `title: <library>`),
//!   one `<box folder>/box.xar` per box (a `ChoregrapheBox` root holding
//!   one `Box name="root"`: the Timeline box of [`super::xar::write_box`],
//!   or the chair boxes of [`super::chair_box::write_box_xar`]) and
//!   `xalinfo` (the library's box list, in the same order);
//! * tar entries with mode `0666`, uid/gid 0, mtime 0, empty user and group
//!   names, and the classic field layout of the samples (`000666 \0`,
//!   checksum `%06o\0 `); gzip streams with mtime 0 and OS 3 (Unix), no
//!   padding after them.
//!
//! The box folder is the box name, sanitised like a project name. The bytes
//! depend on the timeline, the names and the options only. Open the file
//! from Choregraphe's Box libraries panel, then drag the box into a diagram.

use std::io::Write as _;

use flate2::{Compression, GzBuilder};

use super::project::sanitize_name;
use super::xar::{self, XarError, XarOptions, Xml};
use crate::timeline::Timeline;

/// `debian-binary` as the samples hold it.
pub const DEBIAN_BINARY: &[u8] = b"2.0\r\n";

/// Writes a box library named `library` holding one box (named by
/// `options.box_name`) with `timeline`.
pub fn write(timeline: &Timeline, library: &str, options: &XarOptions) -> Result<Vec<u8>, XarError> {
    let folder = sanitize_name(&options.box_name)?;
    let box_xar = xar::write_box(timeline, options)?;
    write_library(library, &[(folder, box_xar)])
}

/// Writes a box library named `library` holding `boxes`, each a folder
/// name (already sanitised, [`sanitize_name`]) and the text of its
/// `box.xar`, listed in this order.
pub fn write_library(library: &str, boxes: &[(String, String)]) -> Result<Vec<u8>, XarError> {
    let title = sanitize_name(library)?;
    let mut entries: Vec<(String, &[u8])> = Vec::with_capacity(boxes.len());
    for (i, (folder, box_xar)) in boxes.iter().enumerate() {
        let box_path = format!("{folder}/box.xar");
        if box_path.len() > 99 {
            return Err(XarError::BadText {
                what: "box name",
                text: folder.clone(),
                reason: "it is too long for a tar entry name (at most 91 bytes)",
            });
        }
        if boxes[..i].iter().any(|(f, _)| f == folder) {
            return Err(XarError::BadText {
                what: "box name",
                text: folder.clone(),
                reason: "two boxes of the library have it",
            });
        }
        entries.push((box_path, box_xar.as_bytes()));
    }
    let metadata = format!("Type: ChoregrapheBoxLibrary\nVersion: 3.0\ntitle: {title}\n");
    let folders: Vec<&str> = boxes.iter().map(|(f, _)| f.as_str()).collect();
    let xalinfo = xalinfo(&folders)?;

    let control = gzip(&tar(&[("content", b"")])?)?;
    let mut files: Vec<(&str, &[u8])> = vec![(".metadata", metadata.as_bytes())];
    files.extend(entries.iter().map(|(path, bytes)| (path.as_str(), *bytes)));
    files.push(("xalinfo", xalinfo.as_bytes()));
    let data = gzip(&tar(&files)?)?;

    let members: [(&str, &[u8]); 3] =
        [("control.tar.gz", &control), ("data.tar.gz", &data), ("debian-binary", DEBIAN_BINARY)];
    let ids = members.iter().map(|(name, _)| name.as_bytes().to_vec()).collect();
    let mut builder = ar::GnuBuilder::new(Vec::new(), ids);
    for (name, bytes) in members {
        let mut header = ar::Header::new(name.as_bytes().to_vec(), bytes.len() as u64);
        header.set_mode(0o100_666);
        header.set_mtime(0);
        header.set_uid(0);
        header.set_gid(0);
        builder.append(&header, bytes).map_err(|e| build("ar archive", &e))?;
    }
    builder.into_inner().map_err(|e| build("ar archive", &e))
}

fn build(what: &'static str, err: &std::io::Error) -> XarError {
    XarError::Build { what, reason: err.to_string() }
}

/// The library's box list: one `Node` per box folder.
fn xalinfo(folders: &[&str]) -> Result<String, XarError> {
    let mut x = Xml::new(4);
    x.declaration()?;
    x.start("Folder", &[])?;
    for folder in folders {
        x.empty("Node", &[("name", folder)])?;
    }
    x.end("Folder")?;
    x.finish()
}

/// A ustar tar of `files` in the given order.
fn tar(files: &[(&str, &[u8])]) -> Result<Vec<u8>, XarError> {
    let mut builder = tar::Builder::new(Vec::new());
    for (path, bytes) in files {
        let header = tar_header(path, bytes.len() as u64)?;
        builder.append(&header, *bytes).map_err(|e| build("tar archive", &e))?;
    }
    builder.into_inner().map_err(|e| build("tar archive", &e))
}

/// A tar header laid out byte for byte like those of the `.cbl` samples.
fn tar_header(path: &str, size: u64) -> Result<tar::Header, XarError> {
    if path.len() > 99 || size >= 1 << 33 {
        return Err(XarError::Build {
            what: "tar archive",
            reason: format!("entry `{path}` does not fit a ustar header"),
        });
    }
    let mut header = tar::Header::new_ustar();
    let bytes = header.as_mut_bytes();
    bytes[..path.len()].copy_from_slice(path.as_bytes());
    let put =
        |bytes: &mut [u8; 512], at: usize, text: &str| bytes[at..at + text.len()].copy_from_slice(text.as_bytes());
    put(bytes, 100, "000666 \0"); // mode
    put(bytes, 108, "000000 \0"); // uid
    put(bytes, 116, "000000 \0"); // gid
    put(bytes, 124, &format!("{size:011o} ")); // size
    put(bytes, 136, "00000000000 "); // mtime
    put(bytes, 156, "0"); // regular file
    put(bytes, 257, "ustar\0");
    put(bytes, 263, "00");
    put(bytes, 329, "000000 \0"); // devmajor
    put(bytes, 337, "000000 \0"); // devminor
    // The checksum counts its own field as eight spaces.
    put(bytes, 148, "        ");
    let sum: u32 = bytes.iter().map(|&b| u32::from(b)).sum();
    put(bytes, 148, &format!("{sum:06o}\0 "));
    Ok(header)
}

/// A gzip stream with mtime 0 and OS 3, nothing after it.
fn gzip(bytes: &[u8]) -> Result<Vec<u8>, XarError> {
    let mut encoder = GzBuilder::new().mtime(0).operating_system(3).write(Vec::new(), Compression::default());
    encoder.write_all(bytes).map_err(|e| build("gzip stream", &e))?;
    encoder.finish().map_err(|e| build("gzip stream", &e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tar_headers_have_valid_checksums_and_zero_metadata() {
        let header = tar_header("Stand up/box.xar", 1234).unwrap();
        assert_eq!(header.path().unwrap().to_str(), Some("Stand up/box.xar"));
        assert_eq!(header.size().unwrap(), 1234);
        assert_eq!(header.mode().unwrap(), 0o666);
        assert_eq!(header.mtime().unwrap(), 0);
        assert_eq!(header.uid().unwrap(), 0);
        // tar's own reader recomputes and checks the checksum.
        assert_eq!(header.cksum().unwrap(), {
            let b = header.as_bytes();
            b[..148].iter().chain(b"        ").chain(&b[156..]).map(|&x| u32::from(x)).sum::<u32>()
        });
        assert!(tar_header(&"x".repeat(100), 0).is_err());
    }

    #[test]
    fn gzip_is_deterministic_and_round_trips() {
        let a = gzip(b"hello hello hello").unwrap();
        assert_eq!(a, gzip(b"hello hello hello").unwrap());
        assert_eq!(&a[..10], &[0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3], "magic, deflate, no flags, mtime 0, OS unix");
        let mut out = Vec::new();
        std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&a[..]), &mut out).unwrap();
        assert_eq!(out, b"hello hello hello");
    }
}
