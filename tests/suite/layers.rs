//! The crate's layers (the table in `src/lib.rs`'s documentation) hold:
//! no file of `src/` uses a module of a higher layer, no modules of one
//! layer depend on each other in a circle, and every module is placed.
//!
//! A use is a path in code (not in a comment, a string or a `#[cfg(test)]`
//! item): `crate::a::b`, `super::...`, `self::...`, or a path through one
//! of the file's own submodules, `use` trees expanded. Calls of methods
//! defined in another module's file do not show as paths and are not seen.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One row of the table: its number and words, and its modules (a module
/// marked "(to come)" may not exist yet).
#[derive(Debug, Clone, PartialEq)]
struct Layer {
    rank: usize,
    what: String,
    modules: Vec<(String, bool)>,
}

/// The layer table of a `//!` documentation: the rows `| N | what | `a`, `b` |`.
fn parse_table(doc: &str) -> Result<Vec<Layer>, String> {
    let mut layers = Vec::new();
    for line in doc.lines() {
        let line = line.trim_start().trim_start_matches("//!").trim();
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() != 5 || !cells[0].is_empty() || !cells[4].is_empty() {
            continue;
        }
        let Ok(rank) = cells[1].parse::<usize>() else { continue };
        let mut modules = Vec::new();
        for entry in cells[3].split(',') {
            let entry = entry.trim();
            let planned = entry.ends_with("(to come)");
            let name = entry.trim_end_matches("(to come)").trim();
            let Some(name) = name.strip_prefix('`').and_then(|n| n.strip_suffix('`')) else {
                return Err(format!("layer {rank}: `{entry}` is not a module in backticks"));
            };
            modules.push((name.to_string(), planned));
        }
        layers.push(Layer { rank, what: cells[2].to_string(), modules });
    }
    if layers.is_empty() {
        return Err("no layer table (rows `| N | what | `module`, ... |`)".into());
    }
    for (i, l) in layers.iter().enumerate() {
        if l.rank != i + 1 {
            return Err(format!("layer {} is row {}: number the layers 1, 2, ... bottom to top", l.rank, i + 1));
        }
    }
    Ok(layers)
}

// ---------------------------------------------------------------------------
// Tokens of Rust source: identifiers, `::` and single punctuation, with
// their line and column; comments, strings and characters left out.

#[derive(Debug, Clone, PartialEq)]
struct Token {
    text: String,
    line: usize,
    column: usize,
}

fn tokens(source: &str) -> Vec<Token> {
    let chars: Vec<char> = source.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut line_start) = (0, 1, 0);
    let n = chars.len();
    // Advances over `chars[i..j]`, counting lines.
    let skip_to = |i: &mut usize, j: usize, line: &mut usize, line_start: &mut usize| {
        for (k, &ch) in chars.iter().enumerate().take(j.min(n)).skip(*i) {
            if ch == '\n' {
                *line += 1;
                *line_start = k + 1;
            }
        }
        *i = j.min(n);
    };
    while i < n {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            let end = (i..n).find(|&k| chars[k] == '\n').unwrap_or(n);
            skip_to(&mut i, end, &mut line, &mut line_start);
        } else if c == '/' && next == Some('*') {
            let (mut depth, mut k) = (0usize, i);
            while k < n {
                if chars[k] == '/' && chars.get(k + 1) == Some(&'*') {
                    depth += 1;
                    k += 2;
                } else if chars[k] == '*' && chars.get(k + 1) == Some(&'/') {
                    depth -= 1;
                    k += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    k += 1;
                }
            }
            skip_to(&mut i, k, &mut line, &mut line_start);
        } else if let Some(end) = raw_string_end(&chars, i) {
            skip_to(&mut i, end, &mut line, &mut line_start);
        } else if c == '"' || (c == 'b' && next == Some('"')) {
            let mut k = if c == 'b' { i + 2 } else { i + 1 };
            while k < n && chars[k] != '"' {
                k += if chars[k] == '\\' { 2 } else { 1 };
            }
            skip_to(&mut i, k + 1, &mut line, &mut line_start);
        } else if c == '\'' || (c == 'b' && next == Some('\'')) {
            let q = if c == 'b' { i + 1 } else { i };
            if chars.get(q + 1) == Some(&'\\') {
                let end = (q + 3..n).find(|&k| chars[k] == '\'').unwrap_or(n);
                skip_to(&mut i, end + 1, &mut line, &mut line_start);
            } else if chars.get(q + 2) == Some(&'\'') {
                skip_to(&mut i, q + 3, &mut line, &mut line_start);
            } else {
                // A lifetime or a label: `'a`.
                i = q + 1;
            }
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            if c == 'r' && next == Some('#') {
                i += 2;
            }
            while i < n && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let text: String = chars[start..i].iter().collect();
            out.push(Token { text: text.trim_start_matches("r#").to_string(), line, column: start - line_start + 1 });
        } else if c.is_ascii_digit() {
            while i < n && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '.') {
                // `1..2` is two numbers and a range.
                if chars[i] == '.' && chars.get(i + 1) == Some(&'.') {
                    break;
                }
                i += 1;
            }
        } else if c == ':' && next == Some(':') {
            out.push(Token { text: "::".into(), line, column: i - line_start + 1 });
            i += 2;
        } else if c.is_whitespace() {
            let end = i + 1;
            skip_to(&mut i, end, &mut line, &mut line_start);
        } else {
            out.push(Token { text: c.to_string(), line, column: i - line_start + 1 });
            i += 1;
        }
    }
    out
}

/// Where a raw string (`r"..."`, `r#"..."#`, `br"..."`) starting at `i`
/// ends, if one does.
fn raw_string_end(chars: &[char], i: usize) -> Option<usize> {
    if i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_') {
        return None;
    }
    let mut k = i;
    if chars.get(k) == Some(&'b') {
        k += 1;
    }
    if chars.get(k) != Some(&'r') {
        return None;
    }
    k += 1;
    let hashes = chars[k..].iter().take_while(|&&c| c == '#').count();
    k += hashes;
    if chars.get(k) != Some(&'"') {
        return None;
    }
    let closing: Vec<char> = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
    (k + 1..chars.len()).find(|&j| chars[j..].starts_with(&closing)).map(|j| j + closing.len())
}

// ---------------------------------------------------------------------------
// The paths a file uses.

/// A path a file uses, resolved to the crate's module tree
/// (`["robot", "kinematics", "Body"]`), where it was written, and as
/// written.
#[derive(Debug, Clone, PartialEq)]
struct Use {
    path: Vec<String>,
    line: usize,
    column: usize,
    written: String,
}

/// What a file holds: the paths it uses outside `#[cfg(test)]` items, and
/// the test-only submodules it declares in files (`#[cfg(test)] mod x;`).
#[derive(Debug, Default)]
struct Scan {
    uses: Vec<Use>,
    test_children: Vec<String>,
}

const ITEM_KEYWORDS: [&str; 13] =
    ["fn", "impl", "trait", "mod", "struct", "enum", "union", "type", "use", "const", "static", "let", "macro_rules"];

/// Removes every `#[cfg(test)]` item (its attributes and the item, to its
/// `;`, its block or, for a field or variant, its `,`); returns the rest
/// and the names of the test-only module files it declares.
fn without_tests(tokens: &[Token]) -> (Vec<Token>, Vec<String>) {
    let text = |k: usize| tokens.get(k).map_or("", |t| t.text.as_str());
    let is_cfg_test = |k: usize| (0..7).map(|d| text(k + d)).eq(["#", "[", "cfg", "(", "test", ")", "]"]);
    let (mut out, mut test_mods) = (Vec::new(), Vec::new());
    let mut k = 0;
    while k < tokens.len() {
        if !is_cfg_test(k) {
            out.push(tokens[k].clone());
            k += 1;
            continue;
        }
        k += 7;
        // Further attributes of the same item.
        while text(k) == "#" && text(k + 1) == "[" {
            let mut depth = 0;
            loop {
                match text(k) {
                    "[" => depth += 1,
                    "]" => depth -= 1,
                    "" => break,
                    _ => {}
                }
                k += 1;
                if depth == 0 {
                    break;
                }
            }
        }
        let start = k;
        let mut first = start;
        while text(first) == "pub" || text(first) == "(" || text(first) == "crate" || text(first) == ")" {
            first += 1;
        }
        if text(first) == "mod" && text(first + 2) == ";" {
            test_mods.push(text(first + 1).to_string());
        }
        let item = ITEM_KEYWORDS.contains(&text(first));
        let mut depth = 0i32;
        while k < tokens.len() {
            match text(k) {
                "(" | "[" | "{" => depth += 1,
                ")" | "]" => depth -= 1,
                "}" if depth == 0 => break, // the end of the enclosing block
                "}" => {
                    depth -= 1;
                    if depth == 0 && text(k + 1) != "." && text(k + 1) != "?" {
                        k += 1;
                        break;
                    }
                }
                ";" if depth == 0 => {
                    k += 1;
                    break;
                }
                "," if depth == 0 && !item => {
                    k += 1;
                    break;
                }
                _ => {}
            }
            k += 1;
        }
    }
    (out, test_mods)
}

fn is_ident(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// The paths of a `use` tree or plain path whose first segment is at
/// `tokens[k]`: each path's segments and where it ends.
fn path_tree(tokens: &[Token], mut k: usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let text = |k: usize| tokens.get(k).map_or("", |t| t.text.as_str());
    let mut path = prefix;
    loop {
        if text(k) == "{" {
            k += 1;
            while text(k) != "}" && k < tokens.len() {
                if text(k) == "," {
                    k += 1;
                    continue;
                }
                k = path_tree(tokens, k, path.clone(), out);
                // `a as b`: the alias is no path.
                if text(k) == "as" {
                    k += 2;
                }
            }
            return k + 1;
        }
        if text(k) == "*" {
            out.push(path);
            return k + 1;
        }
        if !is_ident(text(k)) {
            out.push(path);
            return k;
        }
        path.push(text(k).to_string());
        k += 1;
        if text(k) == "::" && (is_ident(text(k + 1)) || text(k + 1) == "{" || text(k + 1) == "*") {
            k += 1;
        } else {
            out.push(path);
            return k;
        }
    }
}

/// The paths `source`, the file of module `module` (`["robot"]` for
/// `src/robot/mod.rs`), uses.
fn scan(source: &str, module: &[String]) -> Scan {
    let all = tokens(source);
    let (tokens, test_children) = without_tests(&all);
    let text = |k: usize| tokens.get(k).map_or("", |t| t.text.as_str());
    // The file's own submodules in files: `mod x;`.
    let children: Vec<String> = (0..tokens.len())
        .filter(|&k| text(k) == "mod" && is_ident(text(k + 1)) && text(k + 2) == ";")
        .map(|k| text(k + 1).to_string())
        .collect();
    let mut uses = Vec::new();
    // Inline modules (`mod x { ... }`) and the depth they close at.
    let mut inline: Vec<(String, i32)> = Vec::new();
    let mut depth = 0i32;
    let mut k = 0;
    while k < tokens.len() {
        let t = text(k);
        match t {
            "{" => depth += 1,
            "}" => {
                depth -= 1;
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            _ => {}
        }
        if t == "mod" && is_ident(text(k + 1)) && text(k + 2) == "{" {
            inline.push((text(k + 1).to_string(), depth));
        }
        let after_path = k > 0 && text(k - 1) == "::";
        let starts = !after_path
            && text(k + 1) == "::"
            && (t == "crate" || t == "super" || t == "self" || (inline.is_empty() && children.iter().any(|c| c == t)));
        if !starts {
            k += 1;
            continue;
        }
        let here: Vec<String> = module.iter().cloned().chain(inline.iter().map(|(m, _)| m.clone())).collect();
        let mut base: Vec<String> = Vec::new();
        let mut j = k;
        if t == "crate" {
            j += 2;
        } else if t == "self" {
            base = here;
            j += 2;
        } else if t == "super" {
            base = here;
            while text(j) == "super" && text(j + 1) == "::" {
                base.pop();
                j += 2;
            }
        } else {
            base = here;
        }
        let mut paths = Vec::new();
        let skipped = base.len();
        let end = path_tree(&tokens, j, base, &mut paths);
        let prefix: String = tokens[k..j].iter().map(|t| t.text.as_str()).collect();
        for path in paths {
            let written = format!("{prefix}{}", path[skipped.min(path.len())..].join("::"));
            uses.push(Use { path, line: tokens[k].line, column: tokens[k].column, written });
        }
        k = end.max(k + 1);
    }
    Scan { uses, test_children }
}

// ---------------------------------------------------------------------------
// The check.

/// The module of a file below `src/`: `robot/mod.rs` is `robot`,
/// `robot/kinematics.rs` `robot::kinematics`.
fn module_of(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" {
        parts.push(stem.to_string());
    }
    parts
}

/// The table's module (its index into `entries`) that holds `path`: the
/// longest entry that is a prefix of it.
fn entry_of(entries: &[(String, usize, bool)], path: &[String]) -> Option<usize> {
    entries
        .iter()
        .enumerate()
        .filter(|(_, (name, _, _))| {
            let segments: Vec<&str> = name.split("::").collect();
            segments.len() <= path.len() && segments.iter().zip(path).all(|(a, b)| *a == b)
        })
        .max_by_key(|(_, (name, _, _))| name.split("::").count())
        .map(|(i, _)| i)
}

/// Every problem with the layering of the files `sources` (path below
/// `src/`, text), the crate root `lib` and its table: one line each.
fn problems(lib: &str, sources: &[(PathBuf, String)]) -> Vec<String> {
    let layers = match parse_table(lib) {
        Ok(l) => l,
        Err(e) => return vec![format!("src/lib.rs: {e}")],
    };
    // (module, layer index, planned)
    let entries: Vec<(String, usize, bool)> = layers
        .iter()
        .enumerate()
        .flat_map(|(i, l)| l.modules.iter().map(move |(m, planned)| (m.clone(), i, *planned)))
        .collect();
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    for (name, _, _) in &entries {
        if !seen.insert(name) {
            out.push(format!("src/lib.rs: `{name}` is in the table twice"));
        }
    }
    // The root's re-exports: `crate::compile` may be `search::compile`.
    let mut reexports: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let lib_tokens = tokens(lib);
    for (k, t) in lib_tokens.iter().enumerate() {
        if t.text == "use" && k > 0 && lib_tokens[k - 1].text == "pub" {
            let mut paths = Vec::new();
            path_tree(&lib_tokens, k + 1, Vec::new(), &mut paths);
            for p in paths {
                if let Some(last) = p.last() {
                    reexports.insert(last.clone(), p.clone());
                }
            }
        }
    }
    let test_only: BTreeSet<PathBuf> = sources
        .iter()
        .flat_map(|(file, text)| {
            let dir = if file.ends_with("mod.rs") || file.as_os_str() == "lib.rs" {
                file.parent().unwrap_or(Path::new("")).to_path_buf()
            } else {
                file.with_extension("")
            };
            scan(text, &[]).test_children.into_iter().map(move |c| dir.join(format!("{c}.rs")))
        })
        .collect();
    let mut present = BTreeSet::new();
    let mut edges: BTreeMap<usize, BTreeMap<usize, String>> = BTreeMap::new();
    for (file, text) in sources {
        let shown = format!("src/{}", file.display());
        if file.as_os_str() == "lib.rs" || file.as_os_str() == "main.rs" || test_only.contains(file) {
            continue;
        }
        let module = module_of(file);
        let Some(from) = entry_of(&entries, &module) else {
            out.push(format!("{shown}: module `{}` is in no layer of src/lib.rs's table", module.join("::")));
            continue;
        };
        present.insert(from);
        let from_layer = entries[from].1;
        // One problem per use and module (a `use` tree names several paths).
        let mut reported = BTreeSet::new();
        for u in scan(text, &module).uses {
            let mut targets: Vec<usize> = entry_of(&entries, &u.path).into_iter().collect();
            // A root re-export (`crate::compile(...)`, `crate::Error`).
            if u.path.len() == 1 {
                if let Some(e) = reexports.get(&u.path[0]).and_then(|p| entry_of(&entries, p)) {
                    targets.push(e);
                }
            }
            if targets.is_empty() {
                // A root item that is no module of the table: an unknown
                // module, unless it is the crate itself.
                if !u.path.is_empty() {
                    out.push(format!(
                        "{shown}:{}:{}: `{}` names module `{}`, which is in no layer of src/lib.rs's table",
                        u.line, u.column, u.written, u.path[0]
                    ));
                }
                continue;
            }
            for to in targets {
                if to == from || !reported.insert((u.line, u.column, to)) {
                    continue;
                }
                let to_layer = entries[to].1;
                if to_layer > from_layer {
                    out.push(format!(
                        "{shown}:{}:{}: `{}`: `{}` (layer {}, {}) uses `{}` (layer {}, {}), a higher layer",
                        u.line,
                        u.column,
                        u.written,
                        entries[from].0,
                        layers[from_layer].rank,
                        layers[from_layer].what,
                        entries[to].0,
                        layers[to_layer].rank,
                        layers[to_layer].what
                    ));
                } else {
                    edges.entry(from).or_default().entry(to).or_insert_with(|| format!("{shown}:{}", u.line));
                }
            }
        }
    }
    for (i, (name, _, planned)) in entries.iter().enumerate() {
        if !planned && !present.contains(&i) {
            out.push(format!("src/lib.rs: the table places `{name}`, which has no file in src/"));
        }
    }
    // Circles among the modules of one layer.
    for start in 0..entries.len() {
        if let Some(circle) = circle_through(start, &edges) {
            if circle.iter().min() == Some(&start) {
                let names: Vec<String> = circle
                    .iter()
                    .zip(circle.iter().skip(1).chain(std::iter::once(&circle[0])))
                    .map(|(a, b)| format!("`{}` ({})", entries[*a].0, edges[a][b]))
                    .collect();
                out.push(format!("a circle of modules: {} -> `{}`", names.join(" -> "), entries[start].0));
            }
        }
    }
    out
}

/// A circle of `edges` from `start` back to it, if one exists (the
/// modules on it, `start` first).
fn circle_through(start: usize, edges: &BTreeMap<usize, BTreeMap<usize, String>>) -> Option<Vec<usize>> {
    fn walk(
        at: usize,
        start: usize,
        edges: &BTreeMap<usize, BTreeMap<usize, String>>,
        path: &mut Vec<usize>,
        seen: &mut BTreeSet<usize>,
    ) -> bool {
        for &next in edges.get(&at).map(|m| m.keys().collect::<Vec<_>>()).unwrap_or_default() {
            if next == start {
                return true;
            }
            if seen.insert(next) {
                path.push(next);
                if walk(next, start, edges, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start];
    walk(start, start, edges, &mut path, &mut BTreeSet::new()).then_some(path)
}

fn rust_files(dir: &Path, root: &Path, out: &mut Vec<(PathBuf, String)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            out.push((path.strip_prefix(root).unwrap().to_path_buf(), text));
        }
    }
}

fn crate_sources() -> (String, Vec<(PathBuf, String)>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &src, &mut files);
    let lib = files.iter().find(|(p, _)| p.as_os_str() == "lib.rs").expect("src/lib.rs").1.clone();
    (lib, files)
}

#[test]
fn no_module_uses_a_higher_layer() {
    let (lib, files) = crate_sources();
    let found = problems(&lib, &files);
    assert!(found.is_empty(), "the layers of src/lib.rs's table do not hold:\n{}", found.join("\n"));
}

#[test]
fn docs_architecture_shows_the_same_table() {
    let (lib, _) = crate_sources();
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/architecture.md")).unwrap();
    assert_eq!(parse_table(&doc), parse_table(&lib), "docs/architecture.md's layer table differs from src/lib.rs's");
}

// ---------------------------------------------------------------------------
// The checker itself, on small made-up crates.

const LIB: &str = "\
//! | Layer | What | Modules |
//! |---|---|---|
//! | 1 | errors | `error` |
//! | 2 | io and data | `io`, `robot` |
//! | 3 | kinematics | `robot::kinematics`, `controller` (to come) |
//! | 4 | writers | `emit`, `read` |
pub mod error;
pub mod io;
pub mod emit;
pub mod read;
pub mod robot;
pub use emit::write;
";

fn crate_with(files: &[(&str, &str)]) -> Vec<String> {
    let mut all: Vec<(PathBuf, String)> = vec![
        ("error.rs".into(), "pub struct Error;".into()),
        ("io.rs".into(), "use crate::error::Error;".into()),
        ("emit/mod.rs".into(), "use crate::io; mod xar; pub fn write() {}".into()),
        ("emit/xar.rs".into(), "use super::super::read::Thing;".into()),
        ("read.rs".into(), "pub struct Thing;".into()),
        ("robot/mod.rs".into(), "pub mod kinematics;".into()),
        ("robot/kinematics.rs".into(), "use crate::io; use super::Robot;".into()),
        ("lib.rs".into(), LIB.into()),
    ];
    for (path, text) in files {
        all.retain(|(p, _)| p.as_path() != Path::new(path));
        all.push((path.into(), text.to_string()));
    }
    problems(LIB, &all)
}

#[test]
fn a_clean_crate_passes() {
    assert_eq!(crate_with(&[]), Vec::<String>::new());
}

#[test]
fn an_import_from_a_higher_layer_fails_naming_file_line_and_path() {
    let found = crate_with(&[("io.rs", "use crate::error::Error;\n\nfn f(_: crate::emit::Written) {}\n")]);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with(
            "src/io.rs:3:9: `crate::emit::Written`: `io` (layer 2, io and data) uses `emit` (layer 4, writers)"
        ),
        "{}",
        found[0]
    );
    // Grouped, relative and root paths too.
    for text in [
        "use crate::{error::Error, emit::{self, Written}};",
        "fn f() { crate::write() }",
        "use super::emit::Written;",
        "mod inner { use super::super::emit; }",
    ] {
        let found = crate_with(&[("io.rs", text)]);
        assert!(found.len() == 1 && found[0].contains("uses `emit`"), "{text}: {found:?}");
    }
    // A parent using its child that is a layer up.
    let found = crate_with(&[
        ("robot/mod.rs", "pub mod kinematics; fn f() { kinematics::g() }"),
        ("robot/kinematics.rs", "pub fn g() {}"),
    ]);
    assert!(found.iter().any(|f| f.contains("src/robot/mod.rs:1:")), "{found:?}");
}

#[test]
fn comments_strings_and_tests_may_name_anything() {
    let text = "\
//! See [`crate::emit::Written`].
use crate::error::Error; /* crate::emit::x */
const S: &str = \"crate::emit::Written\";
const R: &str = r#\"crate::emit::\"Written\"#;
const C: char = '\"'; const L: &'static str = \"\";
#[derive(Debug)]
struct Fields {
    #[cfg(test)]
    probe: crate::emit::Written,
    real: crate::error::Error,
}
#[cfg(test)]
mod tests {
    use crate::emit::Written;
}
#[cfg(test)]
mod more;
";
    assert_eq!(crate_with(&[("io.rs", text), ("io/more.rs", "use crate::emit::Written;")]), Vec::<String>::new());
    // What follows a test item is code again.
    let found = crate_with(&[("io.rs", &format!("{text}fn f(_: crate::emit::Written) {{}}\n"))]);
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn unplaced_modules_and_circles_fail() {
    let found = crate_with(&[("plot.rs", "use crate::io;")]);
    assert!(found.iter().any(|f| f.contains("src/plot.rs: module `plot` is in no layer")), "{found:?}");
    let found = crate_with(&[("io.rs", "use crate::plot::Figure;")]);
    assert!(found.iter().any(|f| f.contains("`crate::plot::Figure` names module `plot`")), "{found:?}");
    // `emit` and `read` share a layer: one way is fine, both ways a circle.
    let found = crate_with(&[("read.rs", "use crate::emit::write;")]);
    assert!(found.len() == 1 && found[0].starts_with("a circle of modules: `emit`"), "{found:?}");
    // A module the table places must exist, unless it is to come.
    let found = crate_with(&[]);
    assert!(!found.iter().any(|f| f.contains("controller")), "{found:?}");
    let found = problems(LIB, &[("lib.rs".into(), LIB.into()), ("error.rs".into(), String::new())]);
    assert!(found.iter().any(|f| f.contains("places `io`, which has no file")), "{found:?}");
}
