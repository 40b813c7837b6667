//! Writer for a Choregraphe 2.x project folder (formats.md §5.1, §7.2):
//!
//! * `<name>.pml`: `<Package name format_version="4">` with the manifest,
//!   one `BehaviorDescription` (`behavior_1/behavior.xar`), and empty
//!   `Dialogs`, `Resources`, `Topics`, `IgnoredPaths`; no `Translations`
//!   (format 4 predates them). 4-space indent.
//! * `manifest.xml`: the observed layout (one-space indent, single-quoted
//!   declaration): `package` with `version="0.0.0"` and a `uuid`, the
//!   project name in `en_US`, `en_US` as supported and description language,
//!   and one `behaviorContent path="behavior_1"` of nature `interactive`.
//!   The uuid is the name in lower case (other characters as `-`), a `-` and
//!   six hex digits of a hash of the name, as in the 2.8 sample; it depends
//!   on the name only (no randomness, no clock).
//! * `behavior_1/behavior.xar`: [`super::xar::write`].
//!
//! Open the `.pml` in Choregraphe with File > Open project.

use super::OutputFile;
use super::xar::{self, XarError, XarOptions, Xml};
use crate::timeline::Timeline;

/// Longest project name accepted, characters.
pub const MAX_NAME_CHARS: usize = 100;

/// Writes the project folder's files (paths relative to the folder).
pub fn write(timeline: &Timeline, name: &str, options: &XarOptions) -> Result<Vec<OutputFile>, XarError> {
    write_behavior(name, xar::write(timeline, options)?)
}

/// The project folder's files around an already written `behavior.xar`
/// (the chair box's, for example).
pub fn write_behavior(name: &str, behavior: String) -> Result<Vec<OutputFile>, XarError> {
    let name = sanitize_name(name)?;
    Ok(vec![
        OutputFile { path: format!("{name}.pml"), bytes: pml(&name)?.into_bytes() },
        OutputFile { path: "manifest.xml".to_string(), bytes: manifest(&name)?.into_bytes() },
        OutputFile { path: "behavior_1/behavior.xar".to_string(), bytes: behavior.into_bytes() },
    ])
}

/// A project name usable as a file name on every system: path separators,
/// `:` and the other characters Windows refuses in file names become `_`,
/// so does every `..`; surrounding spaces and dots are dropped, and what is
/// left must hold a letter or digit and be at most [`MAX_NAME_CHARS`]
/// characters long.
pub fn sanitize_name(name: &str) -> Result<String, XarError> {
    let replaced: String =
        name.chars()
            .map(|c| {
                if c.is_control() || matches!(c, '/' | '\\' | ':' | '*' | '?' | '"' | '<' | '>' | '|') {
                    '_'
                } else {
                    c
                }
            })
            .collect();
    let mut replaced = replaced;
    while replaced.contains("..") {
        replaced = replaced.replace("..", "_");
    }
    let trimmed = replaced.trim_matches(|c: char| c == '.' || c.is_whitespace());
    if !trimmed.chars().any(char::is_alphanumeric) {
        return Err(XarError::BadText {
            what: "project name",
            text: name.escape_debug().to_string(),
            reason: "it has no letter or digit once path separators and `..` are removed; expected a name such as `stand_up`",
        });
    }
    if trimmed.chars().count() > MAX_NAME_CHARS {
        return Err(XarError::BadText {
            what: "project name",
            text: trimmed.chars().take(20).collect::<String>() + "…",
            reason: "it is longer than 100 characters",
        });
    }
    Ok(trimmed.to_string())
}

/// The manifest uuid for a project name (see the module documentation).
pub fn uuid(name: &str) -> String {
    let mut stem = String::new();
    for c in name.chars().flat_map(char::to_lowercase) {
        if c.is_ascii_alphanumeric() {
            stem.push(c);
        } else if !stem.ends_with('-') {
            stem.push('-');
        }
    }
    let stem = stem.trim_matches('-');
    let stem = if stem.is_empty() { "stsc" } else { stem };
    format!("{stem}-{:06x}", fnv1a(name.as_bytes()) & 0xff_ffff)
}

/// 32-bit FNV-1a.
fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5_u32, |h, &b| (h ^ u32::from(b)).wrapping_mul(0x0100_0193))
}

fn pml(name: &str) -> Result<String, XarError> {
    let mut x = Xml::new(4);
    x.declaration()?;
    x.start("Package", &[("name", name), ("format_version", "4")])?;
    x.empty("Manifest", &[("src", "manifest.xml")])?;
    x.start("BehaviorDescriptions", &[])?;
    x.empty("BehaviorDescription", &[("name", "behavior"), ("src", "behavior_1"), ("xar", "behavior.xar")])?;
    x.end("BehaviorDescriptions")?;
    for empty in ["Dialogs", "Resources", "Topics", "IgnoredPaths"] {
        x.empty(empty, &[])?;
    }
    x.end("Package")?;
    x.finish()
}

fn manifest(name: &str) -> Result<String, XarError> {
    let uuid = uuid(name);
    let mut x = Xml::new_tight(1);
    x.raw_declaration("xml version='1.0' encoding='UTF-8'")?;
    x.start("package", &[("installOnlyAtStartup", "false"), ("version", "0.0.0"), ("uuid", &uuid)])?;
    x.start("names", &[])?;
    x.start("name", &[("lang", "en_US")])?;
    x.text(name)?;
    x.end("name")?;
    x.end("names")?;
    for list in ["supportedLanguages", "descriptionLanguages"] {
        x.start(list, &[])?;
        x.text_element("language", "en_US")?;
        x.end(list)?;
    }
    x.start("contents", &[])?;
    x.start("behaviorContent", &[("path", "behavior_1")])?;
    x.text_element("nature", "interactive")?;
    x.empty("permissions", &[])?;
    x.end("behaviorContent")?;
    x.end("contents")?;
    x.end("package")?;
    x.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_cannot_escape_the_folder() {
        assert_eq!(sanitize_name("../../etc/passwd").unwrap(), "____etc_passwd");
        assert_eq!(sanitize_name("a...b").unwrap(), "a_.b");
        assert_eq!(sanitize_name(" Stand up: chair 10 cm ").unwrap(), "Stand up_ chair 10 cm");
        assert_eq!(sanitize_name("a\\b").unwrap(), "a_b");
        for bad in ["", "..", ".", "  ", " . ", "...", "/", "*?"] {
            assert!(sanitize_name(bad).is_err(), "{bad:?}");
        }
        assert!(sanitize_name(&"x".repeat(101)).is_err());
        let files =
            write(&Timeline { fps: 25, start_frame: 1, curves: vec![] }, "../up", &XarOptions::default()).unwrap();
        for f in &files {
            assert!(!f.path.starts_with('/') && !f.path.split('/').any(|c| c == ".."), "{}", f.path);
        }
        assert_eq!(files[0].path, "__up.pml");
    }

    #[test]
    fn uuid_is_deterministic_and_name_shaped() {
        assert_eq!(uuid("Stand Up"), uuid("Stand Up"));
        assert_ne!(uuid("Stand Up"), uuid("Stand up"));
        let u = uuid("Nao Stand-Up V1");
        let (stem, hex) = u.rsplit_once('-').unwrap();
        assert_eq!(stem, "nao-stand-up-v1");
        assert_eq!(hex.len(), 6);
        assert!(hex.bytes().all(|b| b.is_ascii_hexdigit()));
        assert!(uuid("été").starts_with("t-"), "{}", uuid("été"));
        assert!(uuid("***").starts_with("stsc-"));
    }

    #[test]
    fn fnv1a_known_values() {
        // Published FNV-1a 32-bit test vectors.
        assert_eq!(fnv1a(b""), 0x811c_9dc5);
        assert_eq!(fnv1a(b"a"), 0xe40c_292c);
        assert_eq!(fnv1a(b"foobar"), 0xbf9c_f968);
    }
}
