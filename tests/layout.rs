//! The source tree keeps its shape: modules import only the layers below them, no file imports another
//! that imports it back (directly or through others), every folder's `mod.rs` is a short face, and no
//! file outgrows a reader.
//!
//! The check reads `src/` as text: every `use` of `crate::…`, `super::…` or `marsnav::…` and every
//! inline `crate::…` path, resolved to the file that defines the item (through a face's `pub use`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers from the bottom up: a file may import its own layer and those before it.
const LAYERS: [&str; 10] =
    ["error", "names", "settings", "durable", "world", "agent", "train", "output", "usecase", "cli"];

/// The longest a source file may grow, in lines.
const MAX_LINES: usize = 600;

/// One source file: its module path (`world::terrain::map`), whether it is a folder's face, its text.
#[derive(Clone)]
struct Source {
    module: Vec<String>,
    face: bool,
    text: String,
}

fn sources() -> BTreeMap<PathBuf, Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(&root).unwrap().with_extension("");
                let mut module: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
                let face = module.last().is_some_and(|m| m == "mod");
                if face || module == ["lib"] || module == ["main"] {
                    module.pop();
                }
                let text = std::fs::read_to_string(&path).unwrap();
                out.insert(rel, Source { module, face, text });
            }
        }
    }
    out
}

/// The text without comments, and without the contents of string and character literals (so that
/// paths in docs and messages do not count).
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        '\n' => out.push('\n'),
                        _ => {}
                    }
                }
            }
            // A character literal ('x', '\n', '{'), not a lifetime ('a).
            '\'' => {
                let mut ahead = chars.clone();
                match (ahead.next(), ahead.next()) {
                    (Some('\\'), _) => {
                        chars.next();
                        chars.next();
                        while chars.next().is_some_and(|c| c != '\'') {}
                    }
                    (Some(_), Some('\'')) => {
                        chars.next();
                        chars.next();
                    }
                    _ => out.push(c),
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// `a::{b, c::{d, e}}` into `a::b`, `a::c::d`, `a::c::e` (each a list of segments).
fn expand(tree: &str) -> Vec<Vec<String>> {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let prefix: Vec<String> =
            tree[..open].split("::").map(str::trim).filter(|s| !s.is_empty()).map(String::from).collect();
        let inner = &tree[open + 1..tree.rfind('}').unwrap()];
        let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&inner[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&inner[start..]);
        parts
            .into_iter()
            .filter(|p| !p.trim().is_empty())
            .flat_map(expand)
            .map(|rest| prefix.iter().cloned().chain(rest).collect())
            .collect()
    } else {
        let path = tree.split(" as ").next().unwrap();
        vec![path.split("::").map(|s| s.trim().to_string()).collect()]
    }
}

/// Every `use` tree of a file with the inline modules (`mod tests { … }`) it sits in, and the text
/// without the `use` statements.
fn use_trees(text: &str) -> (Vec<(Vec<String>, String)>, String) {
    let (mut trees, mut without) = (Vec::new(), String::with_capacity(text.len()));
    let (mut depth, mut inline): (i32, Vec<(String, i32)>) = (0, Vec::new());
    let mut prev = ' ';
    let mut chars = text.char_indices();
    while let Some((i, c)) = chars.next() {
        let rest = &text[i..];
        let boundary = !(prev.is_alphanumeric() || prev == '_');
        if boundary && rest.starts_with("use ") {
            let end = rest.find(';').unwrap_or(rest.len());
            trees.push((inline.iter().map(|(n, _)| n.clone()).collect(), rest[4..end].to_string()));
            // Skip to the character after the `;`.
            while chars.next().is_some_and(|(j, _)| j < i + end) {}
            prev = ';';
            continue;
        }
        if boundary && rest.starts_with("mod ") {
            let name: String = rest[4..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if rest[4 + name.len()..].trim_start().starts_with('{') {
                inline.push((name, depth));
            }
        }
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            _ => {}
        }
        without.push(c);
        prev = c;
    }
    (trees, without)
}

/// The paths a file names: every `use` tree and every inline `crate::` path, as absolute module paths.
/// A path that starts with neither `crate`, `super` nor `self` is relative to the module it sits in
/// (`pub use child::Item` in a face) when its first segment is one of `modules`, and names another
/// crate's item otherwise.
fn named_paths(src: &Source, modules: &BTreeSet<Vec<String>>) -> Vec<Vec<String>> {
    let (trees, text) = use_trees(&code(&src.text));
    let mut paths: Vec<(Vec<String>, Vec<String>)> = Vec::new();
    for (inline, tree) in trees {
        paths.extend(expand(&tree).into_iter().map(|p| (inline.clone(), p)));
    }
    let bytes = text.as_bytes();
    for (i, _) in text.match_indices("crate::") {
        if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_' || bytes[i - 1] == b':') {
            continue;
        }
        let path: String =
            text[i..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':').collect();
        paths.push((Vec::new(), path.split("::").filter(|s| !s.is_empty()).map(String::from).collect()));
    }
    // Relative paths climb from the module the `use` sits in (a face is its folder's module).
    let mut absolute = Vec::new();
    for (inline, p) in paths {
        let mut base: Vec<String> = match p.first().map(String::as_str) {
            Some("crate") | Some("marsnav") => Vec::new(),
            Some("super") | Some("self") => src.module.iter().chain(&inline).cloned().collect(),
            Some(first) => {
                let here: Vec<String> = src.module.iter().chain(&inline).cloned().collect();
                let child: Vec<String> = here.iter().cloned().chain([first.to_string()]).collect();
                if !modules.contains(&child) {
                    continue;
                }
                here
            }
            None => continue,
        };
        let mut segs = p.into_iter().peekable();
        if matches!(segs.peek().map(String::as_str), Some("crate") | Some("marsnav")) {
            segs.next();
        }
        while let Some(s) = segs.peek() {
            match s.as_str() {
                "super" => {
                    base.pop();
                }
                "self" => {}
                _ => break,
            }
            segs.next();
        }
        base.extend(segs.filter(|s| s != "self" && s != "*"));
        absolute.push(base);
    }
    absolute.sort();
    absolute.dedup();
    absolute
}

/// The items a face re-exports, each with the path it re-exports.
fn face_exports(src: &Source) -> BTreeMap<String, Vec<String>> {
    let text = code(&src.text);
    let mut out = BTreeMap::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("pub use ") {
        let after = &rest[i + 8..];
        let end = after.find(';').unwrap();
        for p in expand(&after[..end]) {
            let mut full = src.module.clone();
            full.extend(p.iter().filter(|s| *s != "self").cloned());
            out.insert(p.last().unwrap().clone(), full);
        }
        rest = &after[end..];
    }
    out
}

/// The file that defines what `path` names: the deepest module it enters, followed through re-exports.
fn resolve(
    path: &[String],
    by_module: &BTreeMap<Vec<String>, PathBuf>,
    all: &BTreeMap<PathBuf, Source>,
) -> Option<PathBuf> {
    let mut module: Vec<String> = Vec::new();
    for (i, seg) in path.iter().enumerate() {
        let mut next = module.clone();
        next.push(seg.clone());
        if by_module.contains_key(&next) {
            module = next;
            continue;
        }
        let file = by_module.get(&module)?;
        let src = &all[file];
        if src.face
            && let Some(target) = face_exports(src).get(seg)
            && target != path
        {
            let mut deeper = target.clone();
            deeper.extend(path[i + 1..].iter().cloned());
            return resolve(&deeper, by_module, all).or_else(|| Some(file.clone()));
        }
        return Some(file.clone());
    }
    by_module.get(&module).cloned()
}

fn layer(src: &Source) -> usize {
    let top = src.module.first().map_or("lib", String::as_str);
    LAYERS.iter().position(|l| *l == top).unwrap_or_else(|| panic!("module {top} is in no layer of LAYERS"))
}

/// Every file's imports as edges to the files they resolve to, and the imports of a higher layer.
fn import_graph(all: &BTreeMap<PathBuf, Source>) -> (BTreeMap<PathBuf, BTreeSet<PathBuf>>, Vec<String>) {
    let by_module: BTreeMap<Vec<String>, PathBuf> = all
        .iter()
        .filter(|(path, _)| !path.ends_with("main"))
        .map(|(path, s)| (s.module.clone(), path.clone()))
        .collect();
    let modules: BTreeSet<Vec<String>> = by_module.keys().cloned().collect();
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    let mut wrong_way = Vec::new();
    for (path, src) in all {
        if src.module.is_empty() {
            continue; // lib.rs and main.rs declare the layers
        }
        for named in named_paths(src, &modules) {
            let Some(target) = resolve(&named, &by_module, all) else { continue };
            if &target == path || all[&target].module.is_empty() {
                continue;
            }
            if layer(&all[&target]) > layer(src) {
                wrong_way.push(format!("{} imports {} ({})", path.display(), target.display(), named.join("::")));
            }
            edges.entry(path.clone()).or_default().insert(target);
        }
    }
    (edges, wrong_way)
}

/// A circle of imports, if there is one: a depth-first search that meets a file on its own path.
fn find_circle(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
    fn visit(
        node: &PathBuf,
        edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        done: &mut BTreeSet<PathBuf>,
        path: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        if let Some(from) = path.iter().position(|n| n == node) {
            return Some(path[from..].iter().cloned().chain([node.clone()]).collect());
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(circle) = visit(next, edges, done, path) {
                return Some(circle);
            }
        }
        path.pop();
        done.insert(node.clone());
        None
    }
    let mut done = BTreeSet::new();
    edges.keys().find_map(|node| visit(node, edges, &mut done, &mut Vec::new()))
}

#[test]
fn imports_follow_the_layers_and_form_no_circle() {
    let (edges, wrong_way) = import_graph(&sources());
    assert!(wrong_way.is_empty(), "imports of a higher layer:\n{}", wrong_way.join("\n"));
    let circle = find_circle(&edges).map(|c| c.iter().map(|p| p.display().to_string()).collect::<Vec<_>>());
    assert_eq!(circle, None, "an import circle");
    assert!(edges.len() > 40, "only {} files import anything: is the scan still reading them?", edges.len());
}

#[test]
fn every_folder_face_only_declares_and_re_exports() {
    for (path, src) in sources().iter().filter(|(_, s)| s.face) {
        for line in code(&src.text).lines().map(str::trim).filter(|l| !l.is_empty()) {
            let allowed = line.starts_with("mod ")
                || line.starts_with("pub mod ")
                || line.starts_with("pub use ")
                || line.starts_with("#[cfg(")
                || line == "#[macro_use]"
                // The rest of a `pub use` list that wraps.
                || line.chars().all(|c| c.is_alphanumeric() || "_:{}, ;".contains(c));
            assert!(allowed, "{}: a face holds declarations and re-exports only, found `{line}`", path.display());
        }
    }
}

#[test]
fn no_source_file_outgrows_a_reader() {
    for (path, src) in sources() {
        let lines = src.text.lines().count();
        assert!(lines <= MAX_LINES, "src/{}.rs has {lines} lines, more than {MAX_LINES}: split it", path.display());
    }
}

#[test]
fn the_check_sees_a_circle_and_a_wrong_way_import() {
    // A made-up tree: the face `world` re-exports `world::x::X`; `world::x` imports `world::y` through
    // the face, `world::y` imports `world::x` directly, and `world::y` reaches up into `usecase`.
    let mk = |module: &[&str], face: bool, text: &str| Source {
        module: module.iter().map(|s| s.to_string()).collect(),
        face,
        text: text.to_string(),
    };
    let all: BTreeMap<PathBuf, Source> = [
        ("world/mod", mk(&["world"], true, "mod x;\nmod y;\npub use x::X;\npub use y::Y;\n")),
        ("world/x", mk(&["world", "x"], false, "use crate::world::Y;\npub struct X;\n")),
        ("world/y", mk(&["world", "y"], false, "use super::x::X; // crate::usecase::Z in a comment\n")),
        ("usecase/mod", mk(&["usecase"], true, "mod z;\npub use z::Z;\n")),
        ("usecase/z", mk(&["usecase", "z"], false, "pub fn z() { let _ = \"crate::world::X\"; }\n")),
    ]
    .into_iter()
    .map(|(p, s)| (PathBuf::from(p), s))
    .collect();
    let (edges, wrong_way) = import_graph(&all);
    let to = |file: &str| edges.get(Path::new(file)).cloned().unwrap_or_default();
    assert_eq!(to("world/x"), BTreeSet::from([PathBuf::from("world/y")]), "through the face to the defining file");
    assert_eq!(to("usecase/z"), BTreeSet::new(), "strings name nothing");
    assert!(wrong_way.is_empty(), "comments name nothing: {wrong_way:?}");
    let circle = find_circle(&edges).expect("x → y → x is a circle");
    assert_eq!(circle.len(), 3, "{circle:?}");

    // A file that names its own folder's face depends on everything the face re-exports, itself too.
    let mut through_face = all.clone();
    through_face.insert(PathBuf::from("world/x"), mk(&["world", "x"], false, "use crate::world::{self};\n"));
    through_face.insert(PathBuf::from("world/y"), mk(&["world", "y"], false, "pub struct Y;\n"));
    let circle = find_circle(&import_graph(&through_face).0).expect("x → the face → x is a circle");
    assert_eq!(circle.len(), 3, "{circle:?}");
    assert!(circle.contains(&PathBuf::from("world/x")) && circle.contains(&PathBuf::from("world/mod")), "{circle:?}");

    let mut upward = all;
    upward.insert(PathBuf::from("world/y"), mk(&["world", "y"], false, "use crate::usecase::Z;\n"));
    let (_, wrong_way) = import_graph(&upward);
    assert_eq!(wrong_way.len(), 1, "{wrong_way:?}");
    assert!(wrong_way[0].starts_with("world/y imports usecase/z"), "{wrong_way:?}");
}
