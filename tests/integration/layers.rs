//! The module graph is the one `src/lib.rs` states ([`portloss::LAYERS`]): every `crate::`
//! reference in a file of `src/` names a module of a lower layer than the file's own top-level
//! module; and nothing but the commands (`src/cli/`, `src/main.rs`) uses clap or `crate::cli`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Upward references not yet removed: (from, to, what removes it). Each must still occur (a
/// stale entry fails the test, so the list only shrinks); any reference not listed fails.
const NOT_YET_MOVED: &[(&str, &str, &str)] = &[];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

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

/// The file's text without its comments (line comments and doc comments: docs may name any
/// module) and without the contents of string literals.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => {
                    in_string = false;
                    out.push('"');
                }
                '\n' => out.push('\n'),
                _ => {}
            }
            continue;
        }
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
                in_string = true;
                out.push('"');
            }
            // A char literal holding a quote would open a string: skip 'x' and '\x' forms.
            '\'' if matches!(chars.clone().nth(1), Some('\'')) => {
                out.push('\'');
                out.push(chars.next().unwrap());
                out.push(chars.next().unwrap());
            }
            '\'' if chars.peek() == Some(&'\\') => {
                out.push('\'');
                for c in chars.by_ref() {
                    out.push(c);
                    if c == '\'' {
                        break;
                    }
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// The top-level modules named after `crate::` in `code`, with the line of each: `crate::a::b`
/// and every first name in `crate::{a::x, b, c::{..}}`.
fn crate_references(code: &str) -> Vec<(String, usize)> {
    let mut refs = Vec::new();
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // Top-level names of the group: at brace depth 0, after `{` or `,`.
            let mut depth = 0;
            let mut expect_name = true;
            let mut name = String::new();
            for c in group.chars() {
                match c {
                    '{' => {
                        depth += 1;
                    }
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => expect_name = true,
                    c if expect_name && (c.is_alphanumeric() || c == '_') => name.push(c),
                    _ => {
                        if !name.is_empty() {
                            refs.push((std::mem::take(&mut name), line_of(at)));
                        }
                        if !c.is_whitespace() {
                            expect_name = false;
                        }
                    }
                }
            }
            if !name.is_empty() {
                refs.push((name, line_of(at)));
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            refs.push((name, line_of(at)));
        }
    }
    refs
}

fn top_module(file: &Path) -> String {
    let rel = file.strip_prefix(src()).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

#[test]
fn every_module_uses_only_lower_layers() {
    let layer_of: BTreeMap<&str, usize> = portloss::LAYERS
        .iter()
        .enumerate()
        .flat_map(|(i, mods)| mods.iter().map(move |m| (*m, i)))
        .collect();
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files.sort();

    let declared: BTreeSet<String> = files
        .iter()
        .map(|f| top_module(f))
        .filter(|m| m != "lib" && m != "main")
        .collect();
    let layered: BTreeSet<String> = layer_of.keys().map(|m| m.to_string()).collect();
    assert_eq!(
        declared, layered,
        "every top-level module of src/ is in exactly one layer of portloss::LAYERS"
    );

    let mut upward: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for file in &files {
        let from = top_module(file);
        let Some(&from_layer) = layer_of.get(from.as_str()) else {
            continue; // lib.rs, main.rs
        };
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        for (to, line) in crate_references(&code) {
            if to == from {
                continue;
            }
            let Some(&to_layer) = layer_of.get(to.as_str()) else {
                continue; // a crate-root item (e.g. crate::LAYERS)
            };
            if to_layer >= from_layer {
                let rel = file.strip_prefix(src().parent().unwrap()).unwrap();
                upward
                    .entry((from.clone(), to))
                    .or_default()
                    .push(format!("{}:{line}", rel.display()));
            }
        }
    }

    let mut report = Vec::new();
    for ((from, to), places) in &upward {
        let listed = NOT_YET_MOVED.iter().any(|(f, t, _)| f == from && t == to);
        if !listed {
            report.push(format!(
                "{from} (layer {}) uses {to} (layer {}): {}",
                layer_of[from.as_str()],
                layer_of[to.as_str()],
                places.join(", ")
            ));
        }
    }
    for (from, to, why) in NOT_YET_MOVED {
        if !upward.contains_key(&(from.to_string(), to.to_string())) {
            report.push(format!(
                "{from} -> {to} is listed as not yet moved ({why}) but no longer occurs: \
                 remove it from the list"
            ));
        }
    }
    println!("upward references still listed: {}", NOT_YET_MOVED.len());
    assert!(report.is_empty(), "\n{}", report.join("\n"));
}

#[test]
fn only_the_commands_use_clap() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let cli = src().join("cli");
    let mut offenders = Vec::new();
    for file in files {
        if file.starts_with(&cli) || file == src().join("main.rs") {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(&file).unwrap());
        for (i, line) in code.lines().enumerate() {
            let names_clap = line
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .any(|w| w == "clap");
            if names_clap || line.contains("crate::cli") {
                offenders.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "library files use clap or crate::cli:\n{}",
        offenders.join("\n")
    );
}

#[test]
fn the_reader_finds_references_in_paths_and_groups() {
    let code = code_of(
        "use crate::a::b;\n// crate::commented\nlet s = \"crate::quoted\";\n\
         use crate::{c::{x, y}, d, e::f};\nfn g() { crate::h::i(); }",
    );
    let names: Vec<String> = crate_references(&code)
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(names, ["a", "c", "d", "e", "h"]);
}
