//! Repository hygiene: the files of `src/` import each other without cycles,
//! so the reading order can be the dependency order.
//!
//! The graph has one node per file (`src/a/b.rs` is module `a::b`,
//! `src/a/mod.rs` is `a`) and an edge for every `use crate::…`,
//! `use super::…` and inline `crate::…` / `super::…` path outside comments,
//! string literals and the file's `#[cfg(test)]` module, to the longest
//! module prefix of the path that is a file. A path through a folder's
//! `mod.rs` to a name it re-exports from a child (`pub use child::Name`)
//! goes to that child, so a re-export does not hide a cycle. `$crate` paths
//! (macro bodies) and relative paths to a module's own children are not
//! edges: a parent declares and re-exports its children.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Module = Vec<String>;

/// Every `.rs` file under `dir`, as (module path, file text).
fn modules(root: &Path, dir: &Path, out: &mut BTreeMap<Module, (String, bool)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            modules(root, &path, out);
            continue;
        }
        if path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let rel = path.strip_prefix(root).unwrap().with_extension("");
        let mut parts: Module = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
        if parts == ["main"] {
            continue;
        }
        let folder = matches!(parts.last().map(String::as_str), Some("mod" | "lib"));
        if folder {
            parts.pop();
        }
        out.insert(parts, (code_of(&std::fs::read_to_string(&path).unwrap()), folder));
    }
}

/// `text` without comments, string contents and its `#[cfg(test)] mod`.
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i..].starts_with(b"r#\"") {
            let end = text[i + 3..].find("\"#").map_or(b.len(), |e| i + 3 + e + 2);
            i = end;
            out.push_str("\"\"");
        } else if b[i..].starts_with(b"'\"'") {
            // The char literal '"' (a lifetime or other char is left alone).
            i += 3;
        } else if b[i..].starts_with(b"'\\") {
            let end = text[i + 3..].find('\'').map_or(b.len(), |e| i + 3 + e + 1);
            i = end;
        } else {
            let c = text[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    match out.find("#[cfg(test)]") {
        Some(at)
            if out[at..]
                .trim_start_matches("#[cfg(test)]")
                .trim_start()
                .starts_with("mod ") =>
        {
            out.truncate(at);
            out
        }
        _ => out,
    }
}

/// The paths of one `use` tree (`a::{b::C, d}` gives `a::b::C` and `a::d`).
fn expand(tree: &str) -> Vec<Module> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        return vec![segments(tree)];
    };
    let prefix = segments(&tree[..open]);
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut items, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&inner[start..]);
    let mut out = Vec::new();
    for item in items.into_iter().filter(|s| !s.trim().is_empty()) {
        for tail in expand(item) {
            out.push(prefix.iter().cloned().chain(tail).collect());
        }
    }
    out
}

fn segments(path: &str) -> Module {
    path.split("::")
        .map(|s| s.split(" as ").next().unwrap().trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The `use` trees of `code`, with whether each is `pub`.
fn use_trees(code: &str) -> Vec<(bool, String)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find("use ") {
        let at = from + at;
        from = at + 4;
        let before = code[..at].trim_end();
        let word_start = at == 0 || !code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_');
        if !word_start {
            continue;
        }
        let public = before.ends_with("pub") || before.ends_with(')') && before.contains("pub(");
        if let Some(end) = code[from..].find(';') {
            out.push((public, code[from..from + end].to_string()));
        }
    }
    out
}

/// Inline paths starting with `head::` (not `$head`, not `x::head`).
fn inline_paths(code: &str, head: &str) -> Vec<Module> {
    let pattern = format!("{head}::");
    let mut out = Vec::new();
    for (at, _) in code.match_indices(&pattern) {
        let prev = code[..at].chars().next_back();
        if prev.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':' || c == '$') {
            continue;
        }
        let rest = &code[at..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(rest.len());
        out.push(segments(&rest[..end]));
    }
    out
}

#[test]
fn the_files_of_src_import_each_other_without_cycles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = BTreeMap::new();
    modules(&root, &root, &mut files);
    assert!(files.len() > 50, "found only {} files", files.len());
    // Names a folder's mod.rs re-exports from its children.
    let mut reexports: BTreeMap<(Module, String), Module> = BTreeMap::new();
    for (module, (code, folder)) in &files {
        if !folder {
            continue;
        }
        for (_, tree) in use_trees(code).into_iter().filter(|(public, _)| *public) {
            for mut path in expand(&tree) {
                if path.first().is_some_and(|s| s == "self") {
                    path.remove(0);
                }
                let child: Module = module.iter().cloned().chain([path[0].clone()]).collect();
                if path.len() >= 2 && files.contains_key(&child) {
                    reexports.insert((module.clone(), path.last().unwrap().clone()), child);
                }
            }
        }
    }
    let resolve = |path: &[String]| -> Option<Module> {
        (0..=path.len()).rev().find_map(|i| {
            let m: Module = path[..i].to_vec();
            files.contains_key(&m).then(|| match path.get(i) {
                Some(next) => reexports.get(&(m.clone(), next.clone())).cloned().unwrap_or(m),
                None => m,
            })
        })
    };
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (module, (code, _)) in &files {
        let mut paths: Vec<Module> = use_trees(code).iter().flat_map(|(_, t)| expand(t)).collect();
        paths.extend(inline_paths(code, "crate"));
        paths.extend(inline_paths(code, "super"));
        let targets = edges.entry(module.clone()).or_default();
        for path in paths {
            let absolute: Option<Module> = match path.first().map(String::as_str) {
                Some("crate") => Some(path[1..].to_vec()),
                Some("super") => {
                    let mut base = module[..module.len().saturating_sub(1)].to_vec();
                    let mut rest = &path[1..];
                    while rest.first().is_some_and(|s| s == "super") {
                        base.pop();
                        rest = &rest[1..];
                    }
                    Some(base.into_iter().chain(rest.iter().cloned()).collect())
                }
                _ => None,
            };
            if let Some(target) = absolute.and_then(|p| resolve(&p))
                && &target != module
            {
                targets.insert(target);
            }
        }
    }
    let cycles = cycles(&edges);
    let name = |m: &Module| if m.is_empty() { "lib".to_string() } else { m.join("/") };
    let report: Vec<String> = cycles
        .iter()
        .map(|c| c.iter().map(name).collect::<Vec<_>>().join(" -> "))
        .collect();
    assert!(
        report.is_empty(),
        "import cycles among the files of src/:\n{}",
        report.join("\n")
    );
    // The check sees the edges it should: the race imports the factors.
    assert!(edges[&segments("sim::race")].contains(&segments("sim::factors")));
}

/// One cycle (as a path that returns to its start) per strongly connected
/// component of more than one file, found by depth-first search.
fn cycles(edges: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    let mut found = Vec::new();
    let mut done: BTreeSet<Module> = BTreeSet::new();
    for start in edges.keys() {
        if done.contains(start) {
            continue;
        }
        // Iterative DFS keeping the current path; a back edge to a node on
        // the path is a cycle.
        let mut path: Vec<Module> = vec![start.clone()];
        let mut stack: Vec<Vec<Module>> = vec![edges[start].iter().cloned().collect()];
        while let Some(next) = stack.last_mut() {
            match next.pop() {
                Some(n) => {
                    if let Some(at) = path.iter().position(|p| *p == n) {
                        let mut cycle = path[at..].to_vec();
                        cycle.push(n);
                        found.push(cycle);
                    } else if !done.contains(&n) {
                        stack.push(edges.get(&n).map(|s| s.iter().cloned().collect()).unwrap_or_default());
                        path.push(n);
                    }
                }
                None => {
                    stack.pop();
                    done.insert(path.pop().unwrap());
                }
            }
        }
    }
    found
}

#[test]
fn the_cycle_finder_finds_a_cycle_and_passes_a_tree() {
    let m = |s: &str| segments(s);
    let graph = |pairs: &[(&str, &str)]| {
        let mut g: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
        for (a, b) in pairs {
            g.entry(m(a)).or_default().insert(m(b));
            g.entry(m(b)).or_default();
        }
        g
    };
    let tree = graph(&[("a", "b"), ("a", "c"), ("b", "c")]);
    assert!(cycles(&tree).is_empty());
    let looped = graph(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")]);
    assert_eq!(cycles(&looped), vec![vec![m("a"), m("b"), m("c"), m("a")]]);
    // Comments, strings and the test module make no edges.
    let code = code_of("use crate::a; // crate::b\nlet s = \"crate::c\";\n#[cfg(test)]\nmod tests { use crate::d; }");
    assert_eq!(inline_paths(&code, "crate"), vec![m("crate::a")]);
    assert_eq!(expand("crate::{a::B, c as D}"), vec![m("crate::a::B"), m("crate::c")]);
}
