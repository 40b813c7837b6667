//! Readers for Choregraphe's archives (formats.md §5.3, §5.4):
//!
//! * **`.crg`** project archive: an `ar` archive with the members
//!   `debian-binary`, `control.tar.gz` (a `control` file: `Type`,
//!   `Version`, optional `title`) and `data.tar.gz` (`behavior.xar` and
//!   attached files). The xar is read with [`super::xar::read`].
//! * **`.cbl`** box library: the same container with the members
//!   `control.tar.gz`, `data.tar.gz`, `debian-binary`; `data.tar.gz` holds
//!   `.metadata`, `xalinfo` and one `<box folder>/box.xar` per box. Each
//!   box.xar timeline with keys gives one [`Item`], named by the box folder
//!   (`folder/path` for timelines nested inside the box); boxes without
//!   motion keys give none and are named in the warnings.
//!
//! Members are found by name, not position. Each `.tar.gz` member is one
//! gzip stream; whatever follows it (the `.crg` files pad it with zeros to
//! 10240 bytes) is ignored, with a warning if it is not zeros.
//!
//! **Limits** ([`ArchiveLimits`]): the number of `ar` members and tar
//! entries, the size of one tar entry, and the total unpacked size (which
//! refuses decompression bombs before they fill memory). Entry paths that
//! are absolute or contain `..` are refused, links and special files are
//! skipped (nothing is ever written to disk), and truncated or malformed
//! archives give one-line errors naming the member.

use std::io::Read;
use std::path::Path;

use super::xml::printable;
use super::{BoxPlan, InputFormat, Item, ReadMotion, xar};
use crate::error::{Error, Location, one_line};
use crate::io::{MAX_MOTION_BYTES, read_bytes};

/// What an archive may hold before stsc refuses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArchiveLimits {
    /// Most `ar` members.
    pub max_members: usize,
    /// Most tar entries, over all `.tar.gz` members.
    pub max_entries: usize,
    /// Largest tar entry, bytes.
    pub max_entry_bytes: u64,
    /// Largest total of the unpacked `.tar.gz` members, bytes.
    pub max_unpacked_bytes: u64,
}

impl Default for ArchiveLimits {
    fn default() -> ArchiveLimits {
        ArchiveLimits {
            max_members: 16,
            max_entries: 10_000,
            max_entry_bytes: 64 << 20,
            max_unpacked_bytes: MAX_MOTION_BYTES,
        }
    }
}

/// One file inside a `.tar.gz` member.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArchiveFile {
    /// The path inside the tar, `/`-separated, without a leading `./`.
    pub path: String,
    pub bytes: Vec<u8>,
}

/// The contents of a `.crg` or `.cbl` archive.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Unpacked {
    /// The `ar` member names, in archive order.
    pub members: Vec<String>,
    /// The `debian-binary` member, if present.
    pub debian_binary: Option<Vec<u8>>,
    /// The files of `control.tar.gz`, in tar order.
    pub control: Vec<ArchiveFile>,
    /// The files of `data.tar.gz`, in tar order.
    pub data: Vec<ArchiveFile>,
    /// Things skipped or odd, one line each.
    pub warnings: Vec<String>,
}

/// Unpacks a `.crg` or `.cbl` archive (read from `origin`) in memory.
pub fn unpack(bytes: &[u8], origin: &str, limits: &ArchiveLimits) -> Result<Unpacked, Error> {
    let fail = |message: String| invalid(origin, &message);
    scan_ar(bytes, limits).map_err(fail)?;
    let mut archive = ar::Archive::new(bytes);
    let mut out = Unpacked::default();
    let mut budget = limits.max_unpacked_bytes;
    let mut entries = 0;
    while let Some(entry) = archive.next_entry() {
        let mut entry = entry.map_err(|e| {
            fail(format!("malformed ar archive: {}; expected a .crg or .cbl file", one_line(&e.to_string())))
        })?;
        let name = String::from_utf8_lossy(entry.header().identifier()).into_owned();
        let size = entry.header().size();
        let mut data = Vec::new();
        entry
            .read_to_end(&mut data)
            .map_err(|e| fail(format!("cannot read member `{name}`: {}", one_line(&e.to_string()))))?;
        if data.len() as u64 != size {
            return Err(fail(format!("truncated archive: member `{name}` holds {} of its {size} bytes", data.len())));
        }
        if out.members.contains(&name) {
            return Err(fail(format!("member `{name}` appears twice; expected each member once")));
        }
        out.members.push(name.clone());
        match name.as_str() {
            "debian-binary" => out.debian_binary = Some(data),
            "control.tar.gz" | "data.tar.gz" => {
                let (tar, warning) = gunzip(&name, &data, &mut budget, limits).map_err(fail)?;
                out.warnings.extend(warning);
                let files = untar(&name, &tar, limits, &mut entries, &mut out.warnings).map_err(fail)?;
                if name == "data.tar.gz" {
                    out.data = files;
                } else {
                    out.control = files;
                }
            }
            other => out.warnings.push(format!("unexpected archive member `{other}` ignored")),
        }
    }
    Ok(out)
}

/// Checks the `ar` layout before the `ar` crate reads it: the global
/// header, every member header complete, every member's data present, GNU
/// name-table references (never used by Choregraphe) refused, and the
/// member count within the limit. This makes every read the crate does stay
/// inside `bytes`.
fn scan_ar(bytes: &[u8], limits: &ArchiveLimits) -> Result<(), String> {
    const MAGIC: &[u8] = b"!<arch>\n";
    if !bytes.starts_with(MAGIC) {
        if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) {
            return Err("truncated archive: it ends inside the `!<arch>` header".into());
        }
        return Err("not an ar archive (no `!<arch>` header); expected a Choregraphe .crg or .cbl file".into());
    }
    let mut pos = MAGIC.len();
    let mut members = 0;
    while pos < bytes.len() {
        let rest = bytes.len() - pos;
        if rest < 60 {
            return Err(format!("truncated archive: it ends inside a member header ({rest} of 60 bytes)"));
        }
        let header = &bytes[pos..pos + 60];
        let name = String::from_utf8_lossy(&header[..16]).trim_end().to_string();
        if &header[58..60] != b"`\n" {
            return Err(format!("malformed ar member header at byte {pos}; expected the `\\`\\n` terminator"));
        }
        let size: usize = std::str::from_utf8(&header[48..58])
            .ok()
            .and_then(|s| s.trim_end().parse().ok())
            .ok_or_else(|| format!("malformed size in the header of member `{name}`; expected a decimal byte count"))?;
        if name.starts_with('/') && name != "/" {
            return Err(format!(
                "member name `{name}` refers to a GNU name table; Choregraphe archives use short names only"
            ));
        }
        pos += 60;
        let available = bytes.len() - pos;
        if size > available {
            return Err(format!(
                "truncated archive: member `{}` declares {size} bytes but only {available} remain",
                name.trim_end_matches('/')
            ));
        }
        pos += size;
        if size % 2 == 1 && pos < bytes.len() {
            pos += 1;
        }
        members += 1;
        if members > limits.max_members {
            return Err(format!("more than {} archive members; refusing the file", limits.max_members));
        }
    }
    Ok(())
}

/// Decompresses one gzip stream, charging it to `budget`. Returns the data
/// and a warning if non-zero bytes follow the stream.
fn gunzip(
    name: &str,
    data: &[u8],
    budget: &mut u64,
    limits: &ArchiveLimits,
) -> Result<(Vec<u8>, Option<String>), String> {
    if data.len() < 2 || data[..2] != [0x1f, 0x8b] {
        return Err(format!("member `{name}` is not gzip data; expected a gzip-compressed tar"));
    }
    let mut decoder = flate2::bufread::GzDecoder::new(data);
    let mut out = Vec::new();
    let allowed = *budget;
    (&mut decoder).take(allowed.saturating_add(1)).read_to_end(&mut out).map_err(|e| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            format!("truncated archive: member `{name}` ends inside its gzip stream")
        } else {
            format!("member `{name}` holds corrupt gzip data ({})", one_line(&e.to_string()))
        }
    })?;
    if out.len() as u64 > allowed {
        return Err(format!(
            "member `{name}` unpacks to more than {}; refusing it (a decompression bomb?) — stsc unpacks at most {} per archive",
            size_text(allowed),
            size_text(limits.max_unpacked_bytes)
        ));
    }
    *budget -= out.len() as u64;
    let rest = decoder.into_inner();
    let trailing = rest.iter().filter(|&&b| b != 0).count();
    let warning =
        (trailing > 0).then(|| format!("member `{name}`: {} byte(s) after the gzip stream were ignored", rest.len()));
    Ok((out, warning))
}

/// The regular files of a tar.
fn untar(
    member: &str,
    tar_bytes: &[u8],
    limits: &ArchiveLimits,
    entries: &mut usize,
    warnings: &mut Vec<String>,
) -> Result<Vec<ArchiveFile>, String> {
    let bad = |e: std::io::Error| {
        let text = one_line(&e.to_string());
        if e.kind() == std::io::ErrorKind::UnexpectedEof || text.contains("unexpected EOF") {
            format!("truncated archive: the tar in `{member}` ends early ({text})")
        } else {
            format!("malformed tar in `{member}`: {text}; expected a ustar archive")
        }
    };
    let mut archive = tar::Archive::new(tar_bytes);
    let mut files = Vec::new();
    for entry in archive.entries().map_err(bad)? {
        let mut entry = entry.map_err(bad)?;
        *entries += 1;
        if *entries > limits.max_entries {
            return Err(format!("more than {} files in the archive; refusing it", limits.max_entries));
        }
        let raw = String::from_utf8_lossy(&entry.path_bytes()).into_owned();
        let Some(path) = clean_path(&raw) else {
            return Err(format!("archive member `{raw}` escapes the archive; expected relative paths inside it"));
        };
        let kind = entry.header().entry_type();
        if kind.is_dir() || path.is_empty() {
            continue;
        }
        if !(kind.is_file() || kind.is_contiguous()) {
            warnings.push(format!("`{member}`: link or special file `{path}` skipped"));
            continue;
        }
        let size = entry.size();
        if size > limits.max_entry_bytes {
            return Err(format!(
                "`{member}`: file `{path}` is {}; stsc reads files of at most {} from an archive",
                size_text(size),
                size_text(limits.max_entry_bytes)
            ));
        }
        let mut bytes = Vec::new();
        (&mut entry).take(size).read_to_end(&mut bytes).map_err(bad)?;
        if bytes.len() as u64 != size {
            return Err(format!("truncated archive: `{path}` in `{member}` holds {} of its {size} bytes", bytes.len()));
        }
        files.push(ArchiveFile { path, bytes });
    }
    Ok(files)
}

/// A tar path made relative and `/`-separated, or `None` if it is absolute
/// or climbs out with `..`.
fn clean_path(raw: &str) -> Option<String> {
    let b = raw.as_bytes();
    if raw.starts_with(['/', '\\']) || (b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':') {
        return None;
    }
    let mut parts = Vec::new();
    for part in raw.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => return None,
            p => parts.push(p),
        }
    }
    Some(parts.join("/"))
}

/// An error about the whole archive, one line whatever the input held.
fn invalid(origin: &str, message: &str) -> Error {
    Error::invalid(Location::file(&printable(origin)), printable(message))
}

fn size_text(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes % (1 << 20) == 0 { format!("{} MiB", bytes >> 20) } else { format!("{bytes} bytes") }
}

/// `Key: value` lines of a `control` or `.metadata` file.
fn fields(bytes: &[u8]) -> Vec<(String, String)> {
    String::from_utf8_lossy(bytes)
        .lines()
        .filter_map(|line| line.split_once(':').map(|(k, v)| (k.trim().to_string(), v.trim().to_string())))
        .collect()
}

fn field<'a>(fields: &'a [(String, String)], key: &str) -> Option<&'a str> {
    fields.iter().find(|(k, _)| k.eq_ignore_ascii_case(key)).map(|(_, v)| v.as_str())
}

fn utf8<'a>(file: &'a ArchiveFile, origin: &str) -> Result<&'a str, Error> {
    std::str::from_utf8(&file.bytes).map_err(|e| {
        invalid(
            &format!("{origin}!{}", file.path),
            &format!("not UTF-8 text (invalid byte at offset {}); expected a UTF-8 xar file", e.valid_up_to()),
        )
    })
}

/// Reads a `.crg` project archive with the default limits.
pub fn read_crg(bytes: &[u8], origin: &str) -> Result<ReadMotion, Error> {
    read_crg_with_limits(bytes, origin, &ArchiveLimits::default())
}

/// Reads a `.crg` file from disk.
pub fn read_crg_path(path: &Path) -> Result<ReadMotion, Error> {
    read_crg(&read_bytes(path, MAX_MOTION_BYTES)?, &path.display().to_string())
}

/// Reads a `.crg` project archive. Errors in the xar name it as
/// `<origin>!behavior.xar`.
pub fn read_crg_with_limits(bytes: &[u8], origin: &str, limits: &ArchiveLimits) -> Result<ReadMotion, Error> {
    crg_from(unpack(bytes, origin, limits)?, origin)
}

/// Reads a `.crg` or a `.cbl` (read from `origin`), telling them apart by
/// content: a `behavior.xar` at the top of `data.tar.gz` makes a project
/// archive, anything else is read as a box library.
pub fn read_archive(bytes: &[u8], origin: &str) -> Result<ReadMotion, Error> {
    let unpacked = unpack(bytes, origin, &ArchiveLimits::default())?;
    if unpacked.data.iter().any(|f| f.path == "behavior.xar") {
        crg_from(unpacked, origin)
    } else {
        cbl_from(unpacked, origin)
    }
}

fn crg_from(unpacked: Unpacked, origin: &str) -> Result<ReadMotion, Error> {
    let mut warnings = unpacked.warnings.clone();
    if !unpacked.members.iter().any(|m| m == "data.tar.gz") {
        return Err(invalid(
            origin,
            "no `data.tar.gz` member; expected a Choregraphe .crg (members debian-binary, control.tar.gz, data.tar.gz)",
        ));
    }
    for member in ["debian-binary", "control.tar.gz"] {
        if !unpacked.members.iter().any(|m| m == member) {
            warnings.push(format!("no `{member}` member (a .crg normally has one)"));
        }
    }
    let control = unpacked.control.iter().find(|f| f.path == "control").map(|f| fields(&f.bytes)).unwrap_or_default();
    match field(&control, "Type") {
        Some("ChoregrapheProject") | None => {}
        Some(other) => {
            warnings.push(format!("control file says `Type: {other}`; read as a ChoregrapheProject archive"))
        }
    }
    let Some(file) = unpacked.data.iter().find(|f| f.path == "behavior.xar") else {
        return Err(invalid(origin, "`data.tar.gz` holds no `behavior.xar`; expected a Choregraphe project archive"));
    };
    let xar_origin = format!("{origin}!behavior.xar");
    let mut motion = xar::read(utf8(file, origin)?, &xar_origin)?;
    let mut about = vec![format!("control Version {}", field(&control, "Version").unwrap_or("?"))];
    if let Some(title) = field(&control, "title") {
        about.push(format!("title `{title}`"));
    }
    motion.format = InputFormat::Crg;
    motion.generation =
        Some(format!("{} in a .crg archive ({})", motion.generation.unwrap_or_default(), about.join(", ")));
    warnings.append(&mut motion.warnings);
    motion.warnings = warnings.iter().map(|w| printable(w)).collect();
    Ok(motion)
}

/// Reads a `.cbl` box library with the default limits.
pub fn read_cbl(bytes: &[u8], origin: &str) -> Result<ReadMotion, Error> {
    read_cbl_with_limits(bytes, origin, &ArchiveLimits::default())
}

/// Reads a `.cbl` file from disk.
pub fn read_cbl_path(path: &Path) -> Result<ReadMotion, Error> {
    read_cbl(&read_bytes(path, MAX_MOTION_BYTES)?, &path.display().to_string())
}

/// Reads a `.cbl` box library. Errors in a box name it as
/// `<origin>!<folder>/box.xar`.
pub fn read_cbl_with_limits(bytes: &[u8], origin: &str, limits: &ArchiveLimits) -> Result<ReadMotion, Error> {
    cbl_from(unpack(bytes, origin, limits)?, origin)
}

fn cbl_from(unpacked: Unpacked, origin: &str) -> Result<ReadMotion, Error> {
    let mut warnings = unpacked.warnings.clone();
    if !unpacked.members.iter().any(|m| m == "data.tar.gz") {
        return Err(invalid(
            origin,
            "no `data.tar.gz` member; expected a Choregraphe .cbl (members control.tar.gz, data.tar.gz, debian-binary)",
        ));
    }
    let metadata = unpacked.data.iter().find(|f| f.path == ".metadata").map(|f| fields(&f.bytes)).unwrap_or_default();
    match field(&metadata, "Type") {
        Some("ChoregrapheBoxLibrary") => {}
        Some(other) => warnings.push(format!("`.metadata` says `Type: {other}`; read as a box library")),
        None => warnings.push("no `.metadata` type; read as a box library".to_string()),
    }
    let mut items = Vec::new();
    let mut generations: Vec<String> = Vec::new();
    let mut boxes = 0;
    for file in unpacked.data.iter().filter(|f| f.path == "box.xar" || f.path.ends_with("/box.xar")) {
        boxes += 1;
        let folder = file.path.strip_suffix("box.xar").unwrap_or_default().trim_end_matches('/');
        let folder = if folder.is_empty() { "(library root)" } else { folder };
        let motion = xar::read(utf8(file, origin)?, &format!("{origin}!{}", file.path))?;
        if let Some(g) = motion.generation.filter(|g| !generations.contains(g)) {
            generations.push(g);
        }
        warnings.extend(motion.warnings.into_iter().map(|w| format!("box `{folder}`: {w}")));
        if motion.items.is_empty() {
            warnings.push(format!("box `{folder}` has no motion keys; it gives no timeline"));
        }
        // The box's root is the library's box: its name is the folder's
        // (`root/Timeline` becomes `folder/Timeline`, a plan `root 10 cm`
        // `folder 10 cm`).
        let rename = |inner: &str| match inner.strip_prefix("root") {
            Some("") => folder.to_string(),
            Some(rest) if rest.starts_with('/') || rest.starts_with(' ') => format!("{folder}{rest}"),
            _ => format!("{folder}/{inner}"),
        };
        for item in motion.items {
            let name = rename(item.name.as_deref().unwrap_or_default());
            let plan = item.plan.map(|p| BoxPlan { group: rename(&p.group), ..p });
            items.push(Item { name: Some(name), plan, ..item });
        }
    }
    if boxes == 0 {
        warnings.push("the library holds no `box.xar`".to_string());
    }
    let version = field(&metadata, "Version").unwrap_or("?");
    let generation = format!("box library (.metadata Version {version}, {boxes} box(es)): {}", generations.join("; "));
    let warnings = warnings.iter().map(|w| printable(w)).collect();
    Ok(ReadMotion { format: InputFormat::Cbl, generation: Some(generation), items, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An `ar` archive of `members`, written with the `ar` crate.
    fn ar_of(members: &[(&str, &[u8])]) -> Vec<u8> {
        let ids = members.iter().map(|(n, _)| n.as_bytes().to_vec()).collect();
        let mut b = ar::GnuBuilder::new(Vec::new(), ids);
        for (name, data) in members {
            b.append(&ar::Header::new(name.as_bytes().to_vec(), data.len() as u64), *data).unwrap();
        }
        b.into_inner().unwrap()
    }

    /// A gzip-compressed tar of `files` (GNU headers, so any path goes in).
    fn tgz(files: &[(&str, &[u8])]) -> Vec<u8> {
        let mut t = tar::Builder::new(Vec::new());
        for (path, data) in files {
            let mut h = tar::Header::new_gnu();
            h.as_gnu_mut().unwrap().name[..path.len()].copy_from_slice(path.as_bytes());
            h.set_size(data.len() as u64);
            h.set_mode(0o644);
            h.set_cksum();
            t.append(&h, *data).unwrap();
        }
        gz(&t.into_inner().unwrap())
    }

    fn gz(bytes: &[u8]) -> Vec<u8> {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        std::io::Write::write_all(&mut e, bytes).unwrap();
        e.finish().unwrap()
    }

    const XAR: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<ChoregrapheProject xar_version="3"><Box name="root" id="-1"><Timeline enable="1" fps="25" start_frame="1">
<ActuatorList><ActuatorCurve name="value" actuator="HeadYaw" mute="0" unit="0"><Key frame="26" value="90" /></ActuatorCurve></ActuatorList>
</Timeline></Box></ChoregrapheProject>
"#;

    fn crg(xar: &str) -> Vec<u8> {
        let mut data = tgz(&[("behavior.xar", xar.as_bytes())]);
        data.resize(10240, 0); // the zero padding of real .crg files
        ar_of(&[
            ("debian-binary", b"2.0\n"),
            ("control.tar.gz", &tgz(&[("control", b"Type: ChoregrapheProject\nVersion: 2.0\ntitle: T\n")])),
            ("data.tar.gz", &data),
        ])
    }

    fn err(result: Result<ReadMotion, Error>) -> String {
        result.map(|m| format!("{m:?}")).unwrap_err().to_string()
    }

    #[test]
    fn a_built_crg_reads_through_its_padding() {
        let m = read_crg(&crg(XAR), "t.crg").unwrap();
        assert_eq!(m.format, InputFormat::Crg);
        assert_eq!(m.items.len(), 1);
        let key = m.items[0].timeline.curves[0].keys[0];
        assert!((key.time_s - 1.0).abs() < 1e-12 && (key.value - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(m.generation.unwrap().contains("title `T`"));
        assert!(m.warnings.iter().all(|w| !w.contains("after the gzip stream")), "{:?}", m.warnings);
    }

    #[test]
    fn xar_errors_name_the_member() {
        let text = err(read_crg(&crg("<ChoregrapheProject xar_version=\"2\"/>"), "t.crg"));
        assert!(text.starts_with("t.crg!behavior.xar:1:34: xar_version=\"2\""), "{text}");
    }

    #[test]
    fn escaping_paths_are_refused() {
        for path in ["../x", "a/../../x", "/etc/passwd", "C:/x", "..\\x"] {
            let bytes = ar_of(&[("data.tar.gz", &tgz(&[(path, b"x")]))]);
            let text = err(read_crg(&bytes, "t.crg"));
            assert!(text.contains(&format!("archive member `{path}` escapes the archive")), "{path}: {text}");
        }
    }

    #[test]
    fn truncated_archives_are_clear_errors() {
        let whole = crg(XAR);
        for cut in [3, 8 + 30, 8 + 60 + 2, whole.len() - 5000, whole.len() - 1] {
            let text = err(read_crg(&whole[..cut], "t.crg"));
            assert!(text.starts_with("t.crg: truncated archive"), "cut at {cut}: {text}");
        }
        // A gzip stream cut short inside a complete ar member.
        let data = tgz(&[("behavior.xar", XAR.as_bytes())]);
        let bytes = ar_of(&[("data.tar.gz", &data[..data.len() / 2])]);
        let text = err(read_crg(&bytes, "t.crg"));
        assert!(text.contains("truncated archive: member `data.tar.gz` ends inside its gzip stream"), "{text}");
        assert!(err(read_crg(b"PK\x03\x04", "t.crg")).contains("not an ar archive"));
    }

    #[test]
    fn decompression_bombs_and_large_files_are_refused() {
        let zeros = vec![0u8; 4 << 20];
        let bomb = ar_of(&[("data.tar.gz", &tgz(&[("behavior.xar", &zeros)]))]);
        assert!(bomb.len() < 64 << 10, "the bomb compresses well ({} bytes)", bomb.len());
        let limits = ArchiveLimits { max_unpacked_bytes: 1 << 20, ..ArchiveLimits::default() };
        let text = err(read_crg_with_limits(&bomb, "b.crg", &limits));
        assert!(text.contains("unpacks to more than 1 MiB; refusing it"), "{text}");
        let limits = ArchiveLimits { max_entry_bytes: 1 << 20, ..ArchiveLimits::default() };
        let text = err(read_crg_with_limits(&bomb, "b.crg", &limits));
        assert!(text.contains("file `behavior.xar` is 4 MiB; stsc reads files of at most 1 MiB"), "{text}");
        let many: Vec<(&str, &[u8])> = vec![("a", b"1"); 20];
        let limits = ArchiveLimits { max_members: 8, ..ArchiveLimits::default() };
        assert!(err(read_crg_with_limits(&ar_of(&many), "m.crg", &limits)).contains("more than 8 archive members"));
        let names: Vec<String> = (0..30).map(|i| format!("f{i}")).collect();
        let files: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b"x"[..])).collect();
        let limits = ArchiveLimits { max_entries: 10, ..ArchiveLimits::default() };
        let text = err(read_crg_with_limits(&ar_of(&[("data.tar.gz", &tgz(&files))]), "m.crg", &limits));
        assert!(text.contains("more than 10 files"), "{text}");
    }

    #[test]
    fn members_are_found_by_name_and_checked() {
        // Member order does not matter.
        let data = tgz(&[("behavior.xar", XAR.as_bytes())]);
        let bytes = ar_of(&[("data.tar.gz", &data), ("debian-binary", b"2.0\n"), ("extra", b"?")]);
        let m = read_crg(&bytes, "t.crg").unwrap();
        assert_eq!(m.items.len(), 1);
        assert!(m.warnings.iter().any(|w| w.contains("`extra` ignored")), "{:?}", m.warnings);
        assert!(m.warnings.iter().any(|w| w.contains("no `control.tar.gz`")), "{:?}", m.warnings);
        assert!(err(read_crg(&ar_of(&[("debian-binary", b"2.0\n")]), "t.crg")).contains("no `data.tar.gz` member"));
        let twice = ar_of(&[("data.tar.gz", &data), ("data.tar.gz", &data)]);
        assert!(err(read_crg(&twice, "t.crg")).contains("appears twice"));
        let not_gz = ar_of(&[("data.tar.gz", b"plain text")]);
        assert!(err(read_crg(&not_gz, "t.crg")).contains("is not gzip data"));
        let mut junk = data.clone();
        junk.extend_from_slice(b"junk");
        let m = read_crg(&ar_of(&[("data.tar.gz", &junk)]), "t.crg").unwrap();
        assert!(m.warnings.iter().any(|w| w.contains("4 byte(s) after the gzip stream")), "{:?}", m.warnings);
        // A GNU long-name reference without a name table must not reach the ar crate.
        let mut long = b"!<arch>\n".to_vec();
        long.extend_from_slice(format!("{:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n", "/99", 0, 0, 0, 644, 1).as_bytes());
        long.extend_from_slice(b"x\n");
        assert!(err(read_crg(&long, "t.crg")).contains("GNU name table"));
    }

    #[test]
    fn cbl_items_are_named_by_box_folder() {
        let data = tgz(&[
            (".metadata", b"Type: ChoregrapheBoxLibrary\nVersion: 3.0\ntitle: L\n"),
            ("Wave/box.xar", XAR.replace("ChoregrapheProject", "ChoregrapheBox").as_bytes()),
            ("Empty/box.xar", b"<ChoregrapheBox xar_version=\"3\"><Box name=\"root\"/></ChoregrapheBox>"),
            ("xalinfo", b"<Folder />"),
        ]);
        let bytes = ar_of(&[
            ("control.tar.gz", &tgz(&[("content", b"")])),
            ("data.tar.gz", &data),
            ("debian-binary", b"2.0\r\n"),
        ]);
        let m = read_cbl(&bytes, "l.cbl").unwrap();
        assert_eq!(m.format, InputFormat::Cbl);
        let names: Vec<_> = m.items.iter().map(|i| i.name.clone().unwrap()).collect();
        assert_eq!(names, ["Wave"]);
        assert!(
            m.warnings.iter().any(|w| w == "box `Empty` has no motion keys; it gives no timeline"),
            "{:?}",
            m.warnings
        );
        assert!(m.generation.unwrap().starts_with("box library (.metadata Version 3.0, 2 box(es)): gen "));
    }

    #[test]
    fn archives_are_told_apart_by_content() {
        assert_eq!(read_archive(&crg(XAR), "x").unwrap().format, InputFormat::Crg);
        let data = tgz(&[("B/box.xar", XAR.as_bytes())]);
        assert_eq!(read_archive(&ar_of(&[("data.tar.gz", &data)]), "x").unwrap().format, InputFormat::Cbl);
    }

    #[test]
    fn clean_paths() {
        assert_eq!(clean_path("./a//b/./c").as_deref(), Some("a/b/c"));
        assert_eq!(clean_path("a\\b").as_deref(), Some("a/b"));
        assert_eq!(clean_path("..x/y").as_deref(), Some("..x/y"), "`..x` is a name, not a climb");
        assert_eq!(clean_path("a/.."), None);
    }
}
