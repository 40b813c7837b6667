//! Reader for Choregraphe project folders (formats.md §5.1, §5.2):
//!
//! * a **2.x project**: a folder holding one `<name>.pml`, or the `.pml`
//!   itself. Every `<BehaviorDescription src xar>` of the `.pml` is followed
//!   to `<src>/<xar>` (`behavior_1/behavior.xar`) and read with
//!   [`super::xar::read`]; with several behaviours, item names get the
//!   behaviour folder in front (`behavior_2/root/Timeline`).
//! * a **1.14-era behaviour folder**: no `.pml`, a `behavior.xar` next to a
//!   `manifest.xml` (and `.metadata`).
//!
//! `src` and `xar` must stay inside the project folder (relative, no `..`).

use std::path::{Path, PathBuf};

use super::xml::{Node, XmlReader};
use super::{BoxPlan, InputFormat, Item, ReadMotion, xar};
use crate::error::{Error, Location};
use crate::io::{MAX_DESCRIPTION_BYTES, MAX_MOTION_BYTES, read_text};

/// Most `BehaviorDescription` entries followed in one `.pml`.
pub const MAX_BEHAVIORS: usize = 256;

/// Reads a project folder, its `.pml`, or a 1.14-era behaviour folder.
pub fn read_path(path: &Path) -> Result<ReadMotion, Error> {
    let shown = path.display().to_string();
    if path.is_dir() {
        let mut pmls = Vec::new();
        let listing = std::fs::read_dir(path)
            .map_err(|e| Error::Read { path: shown.clone(), reason: crate::io::describe_io(&e) })?;
        for entry in listing {
            let entry = entry.map_err(|e| Error::Read { path: shown.clone(), reason: crate::io::describe_io(&e) })?;
            let p = entry.path();
            if p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("pml")) {
                pmls.push(p);
            }
        }
        pmls.sort();
        match pmls.as_slice() {
            [pml] => return read_pml(pml),
            [] => {}
            several => {
                let names: Vec<String> =
                    several.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
                return Err(Error::invalid(
                    Location::file(&super::xml::printable(&shown)),
                    format!(
                        "the folder holds several .pml files ({}); expected one, or name the .pml to read",
                        names.join(", ")
                    ),
                ));
            }
        }
        let xar_path = path.join("behavior.xar");
        if xar_path.is_file() {
            return read_behavior_folder(path, &xar_path);
        }
        return Err(Error::invalid(
            Location::file(&super::xml::printable(&shown)),
            "neither a Choregraphe project (no .pml) nor a behaviour folder (no behavior.xar); expected one of them",
        ));
    }
    read_pml(path)
}

fn read_behavior_folder(folder: &Path, xar_path: &Path) -> Result<ReadMotion, Error> {
    let shown = xar_path.display().to_string();
    let mut motion = xar::read(&read_text(xar_path, MAX_MOTION_BYTES)?, &shown)?;
    if !folder.join("manifest.xml").is_file() {
        motion.warnings.push(format!("`{}` has no manifest.xml; read behavior.xar alone", folder.display()));
    }
    motion.format = InputFormat::Project;
    motion.generation = Some(format!("{}; 1.14-era behaviour folder (no .pml)", motion.generation.unwrap_or_default()));
    Ok(motion)
}

/// A `BehaviorDescription` of a `.pml`.
struct Behavior {
    src: String,
    xar: String,
    offset: usize,
}

fn read_pml(pml: &Path) -> Result<ReadMotion, Error> {
    let shown = pml.display().to_string();
    let text = read_text(pml, MAX_DESCRIPTION_BYTES)?;
    let mut s = XmlReader::new(&text, &shown);
    let mut behaviors = Vec::new();
    let mut format_version = None;
    loop {
        match s.next()? {
            Node::Start(e) | Node::Empty(e) => {
                if format_version.is_none() {
                    if e.name != "Package" {
                        return Err(s.error_at(
                            e.offset,
                            format!("root element `<{}>`; expected `<Package>` (a Choregraphe .pml)", e.name),
                        ));
                    }
                    format_version = Some(e.attr("format_version").map_or("?".to_string(), |a| a.value.to_string()));
                }
                if e.name == "BehaviorDescription" {
                    if behaviors.len() >= MAX_BEHAVIORS {
                        return Err(s.error_at(
                            e.offset,
                            format!("more than {MAX_BEHAVIORS} BehaviorDescriptions; refusing the file"),
                        ));
                    }
                    let Some(src) = e.attr("src") else {
                        return Err(
                            s.error_at(e.offset, "BehaviorDescription has no `src`; expected src=\"behavior_1\"")
                        );
                    };
                    let xar = e.attr("xar").map_or("behavior.xar".to_string(), |a| a.value.to_string());
                    for (what, value, offset) in
                        [("src", src.value.as_ref(), src.offset), ("xar", xar.as_str(), e.offset)]
                    {
                        if !inside(value) {
                            return Err(s.error_at(offset, format!("BehaviorDescription {what}=\"{value}\" leaves the project folder; expected a relative path without `..`")));
                        }
                    }
                    behaviors.push(Behavior { src: src.value.to_string(), xar, offset: e.offset });
                }
            }
            Node::Eof => break,
            Node::End { .. } | Node::Text { .. } => {}
        }
    }
    let folder = pml.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    let mut items = Vec::new();
    let mut warnings = Vec::new();
    let mut generations: Vec<String> = Vec::new();
    if behaviors.is_empty() {
        warnings.push(format!("`{shown}` lists no BehaviorDescription; nothing to read"));
    }
    let several = behaviors.len() > 1;
    for b in &behaviors {
        let xar_path = folder.join(&b.src).join(&b.xar);
        if !xar_path.is_file() {
            return Err(s.error_at(
                b.offset,
                format!("behaviour file `{}` does not exist; expected the project's xar there", xar_path.display()),
            ));
        }
        let motion = xar::read(&read_text(&xar_path, MAX_MOTION_BYTES)?, &xar_path.display().to_string())?;
        if let Some(g) = motion.generation.filter(|g| !generations.contains(g)) {
            generations.push(g);
        }
        warnings.extend(motion.warnings);
        let prefix = |n: String| if several { format!("{}/{n}", b.src.trim_end_matches('/')) } else { n };
        for item in motion.items {
            let name = item.name.map(prefix);
            let plan = item.plan.map(|p| BoxPlan { group: prefix(p.group), ..p });
            items.push(Item { name, plan, ..item });
        }
    }
    let generation = format!("{}; .pml format_version {}", generations.join("; "), format_version.unwrap_or_default());
    let warnings = warnings.iter().map(|w| super::xml::printable(w)).collect();
    Ok(ReadMotion { format: InputFormat::Project, generation: Some(generation), items, warnings })
}

/// Whether a `.pml` path stays inside the project folder.
fn inside(path: &str) -> bool {
    let b = path.as_bytes();
    let absolute = path.starts_with(['/', '\\']) || (b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':');
    let climbs = path.split(['/', '\\']).any(|c| c == "..");
    !(path.is_empty() || absolute || climbs)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XAR: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<ChoregrapheProject xmlns="http://www.aldebaran-robotics.com/schema/choregraphe/project.xsd" xar_version="3">
<Box name="root" id="-1" localization="8"><Timeline enable="0"><BehaviorLayer name="l"><BehaviorKeyframe name="k" index="1"><Diagram>
<Box name="Timeline" id="1" localization="8"><Timeline enable="1" fps="25" start_frame="1" end_frame="-1" size="26">
<ActuatorList model="Nao"><ActuatorCurve name="value" actuator="HeadYaw" recordable="1" mute="0" unit="0"><Key frame="26" value="90" /></ActuatorCurve></ActuatorList>
</Timeline></Box></Diagram></BehaviorKeyframe></BehaviorLayer></Timeline></Box></ChoregrapheProject>
"#;

    fn pml(descriptions: &str) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<Package name=\"p\" format_version=\"4\">\n<BehaviorDescriptions>{descriptions}</BehaviorDescriptions>\n</Package>\n"
        )
    }

    #[test]
    fn folder_and_pml_read_the_same() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("behavior_1")).unwrap();
        std::fs::write(dir.path().join("behavior_1/behavior.xar"), XAR).unwrap();
        std::fs::write(
            dir.path().join("p.pml"),
            pml(r#"<BehaviorDescription name="behavior" src="behavior_1" xar="behavior.xar" />"#),
        )
        .unwrap();
        let a = read_path(dir.path()).unwrap();
        let b = read_path(&dir.path().join("p.pml")).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.format, InputFormat::Project);
        assert_eq!(a.items.len(), 1);
        assert_eq!(a.items[0].name.as_deref(), Some("root/Timeline"));
        assert!(a.generation.unwrap().ends_with("; .pml format_version 4"));
    }

    #[test]
    fn paths_leaving_the_project_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for src in ["../elsewhere", "/etc", "a/../../b"] {
            std::fs::write(
                dir.path().join("p.pml"),
                pml(&format!(r#"<BehaviorDescription name="b" src="{src}" xar="behavior.xar" />"#)),
            )
            .unwrap();
            let err = read_path(dir.path()).unwrap_err().to_string();
            assert!(err.contains("leaves the project folder"), "{src}: {err}");
            assert!(err.contains("p.pml:3:"), "{err}");
        }
    }

    #[test]
    fn several_behaviours_are_prefixed_and_missing_ones_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        for b in ["behavior_1", "behavior_2"] {
            std::fs::create_dir(dir.path().join(b)).unwrap();
            std::fs::write(dir.path().join(b).join("behavior.xar"), XAR).unwrap();
        }
        std::fs::write(
            dir.path().join("p.pml"),
            pml(r#"<BehaviorDescription src="behavior_1" xar="behavior.xar" /><BehaviorDescription src="behavior_2" xar="behavior.xar" />"#),
        )
        .unwrap();
        let m = read_path(dir.path()).unwrap();
        let names: Vec<_> = m.items.iter().map(|i| i.name.clone().unwrap()).collect();
        assert_eq!(names, ["behavior_1/root/Timeline", "behavior_2/root/Timeline"]);
        std::fs::write(dir.path().join("p.pml"), pml(r#"<BehaviorDescription src="behavior_3" xar="behavior.xar" />"#))
            .unwrap();
        assert!(read_path(dir.path()).unwrap_err().to_string().contains("does not exist"));
    }

    #[test]
    fn behaviour_folders_and_strangers() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read_path(dir.path()).unwrap_err().to_string().contains("neither a Choregraphe project"));
        std::fs::write(dir.path().join("behavior.xar"), XAR).unwrap();
        let m = read_path(dir.path()).unwrap();
        assert!(m.generation.unwrap().ends_with("1.14-era behaviour folder (no .pml)"));
        assert!(m.warnings.iter().any(|w| w.contains("no manifest.xml")), "{:?}", m.warnings);
        std::fs::write(dir.path().join("a.pml"), pml("")).unwrap();
        std::fs::write(dir.path().join("b.pml"), pml("")).unwrap();
        assert!(read_path(dir.path()).unwrap_err().to_string().contains("several .pml files (a.pml, b.pml)"));
        std::fs::write(dir.path().join("x.pml"), "<NotAPackage/>").unwrap();
        let err = read_path(&dir.path().join("x.pml")).unwrap_err().to_string();
        assert!(err.contains("x.pml:1:1: root element `<NotAPackage>`"), "{err}");
    }
}
