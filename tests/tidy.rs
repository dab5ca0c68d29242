//! Repository hygiene: every Rust file opens with a `//!` doc header saying
//! what it is for, no file grows past the size where it should be split,
//! and no function of `src/` (outside its files' test modules) is longer
//! than [`MAX_FN_LINES`] lines, from its `fn` line to its closing brace: a
//! longer one is a list of steps asking to be named (issue #25, point 8).

use std::path::{Path, PathBuf};

/// Hard limit; ~400 lines is where a file should start to be split.
const MAX_LINES: usize = 600;

/// The longest a function may be, lines.
const MAX_FN_LINES: usize = 80;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_rust_file_has_a_module_doc_and_a_sane_length() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "xtask/src", "examples", "benches"] {
        let d = root.join(dir);
        if d.exists() {
            rust_files(&d, &mut files);
        }
    }
    assert!(files.len() > 10, "found only {} files", files.len());
    let mut problems = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        if !text.trim_start().starts_with("//!") {
            problems.push(format!("{}: no `//!` module doc at the top", f.display()));
        }
        let lines = text.lines().count();
        if lines > MAX_LINES {
            problems.push(format!("{}: {lines} lines (limit {MAX_LINES}); split it", f.display()));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The build script watches only paths that exist: Cargo re-runs a build
/// script whose watched path is missing on every build, and the whole crate
/// recompiles (#25 point 15).
#[test]
fn the_build_script_watches_only_paths_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let output = Path::new(env!("OUT_DIR")).parent().unwrap().join("output");
    let text = std::fs::read_to_string(&output).unwrap();
    let watched: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("cargo:rerun-if-changed="))
        .collect();
    assert!(watched.contains(&"build.rs"), "{text}");
    for path in &watched {
        assert!(
            root.join(path).exists(),
            "the build script watches {path}, which does not exist"
        );
    }
}

/// The line of code without its string and character literals and its
/// comment (so their braces do not count).
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_string = true,
            '/' if chars.peek() == Some(&'/') => break,
            // A character literal of one character or an escape ('{', '\'').
            '\'' => {
                let rest: String = chars.clone().take(3).collect();
                if rest.chars().nth(1) == Some('\'') {
                    chars.nth(1);
                } else if rest.starts_with('\\') && rest.chars().nth(2) == Some('\'') {
                    chars.nth(2);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// `(name, first line, length)` of every function of `text` longer than
/// `limit` lines, before its `#[cfg(test)]` module.
fn long_functions(text: &str, limit: usize) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .iter()
        .position(|l| l.starts_with("#[cfg(test)]"))
        .unwrap_or(lines.len());
    let mut found = Vec::new();
    for i in 0..end {
        let code = code_of(lines[i]);
        let words: Vec<&str> = code.split_whitespace().collect();
        let Some(at) = words.iter().position(|w| *w == "fn") else {
            continue;
        };
        if words[..at]
            .iter()
            .any(|w| !w.starts_with("pub") && !["const", "unsafe", "async"].contains(w))
        {
            continue;
        }
        let name: String = words
            .get(at + 1)
            .map_or("", |w| w)
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let mut depth = 0i64;
        let mut opened = false;
        for (j, line) in lines.iter().enumerate().take(end).skip(i) {
            let code = code_of(line);
            for c in code.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if !opened && code.trim_end().ends_with(';') {
                break;
            }
            if opened && depth == 0 {
                let length = j - i + 1;
                if length > limit {
                    found.push((name.clone(), i + 1, length));
                }
                break;
            }
        }
    }
    found
}

#[test]
fn the_counter_measures_a_function_from_fn_to_its_closing_brace() {
    let body = "    let s = \"}}}\"; // }\n    let c = '{';\n".repeat(3);
    let text =
        format!("//! x\n\npub fn long() {{\n{body}}}\n\nfn short() {{}}\n\n#[cfg(test)]\nfn in_tests() {{\n{body}}}\n");
    assert_eq!(long_functions(&text, 7), vec![("long".to_string(), 3, 8)]);
    assert!(long_functions(&text, 8).is_empty());
}

#[test]
fn no_function_of_src_is_longer_than_the_limit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    assert!(files.len() > 50, "found only {} files", files.len());
    let mut problems = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (name, line, length) in long_functions(&text, MAX_FN_LINES) {
            problems.push(format!(
                "{}:{line}: fn {name} is {length} lines (limit {MAX_FN_LINES}): split it into named steps",
                f.strip_prefix(root).unwrap_or(f).display()
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
