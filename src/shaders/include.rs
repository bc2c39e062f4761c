//! `#include "name.glsl"` for GLSL sources, expanded by portloss (not the driver), with a map
//! from every line of the expanded source back to the file and line it came from, so that
//! compiler messages name the original file and line.
//!
//! Rules: a line `#include "name.glsl"` is replaced by the named file, itself expanded; a file
//! included a second time is skipped (each file once); a cycle, a missing file and an `#include`
//! inside `#if`/`#ifdef`/`#ifndef` (expanded before the preprocessor runs, it would ignore the
//! condition) are errors naming the including file and line. `#define` lines added after the
//! `#version` line ([`ShaderSource::with_defines`]) map to the pseudo-file [`DEFINES_LABEL`].

use anyhow::{bail, Result};

/// The file name the inserted `#define` lines are reported under.
pub const DEFINES_LABEL: &str = "<defines>";

/// A shader source ready for the compiler, with where each of its lines came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShaderSource {
    /// The entry file's label (e.g. `glsl_es2/hbao.frag`), for messages about the whole source.
    pub label: String,
    /// The expanded text.
    pub text: String,
    pub lines: LineMap,
}

/// Line `i + 1` of an expanded source is line `lines[i].1` of file `files[lines[i].0]`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LineMap {
    files: Vec<String>,
    lines: Vec<(usize, u32)>,
}

impl LineMap {
    fn file_index(&mut self, label: &str) -> usize {
        match self.files.iter().position(|f| f == label) {
            Some(i) => i,
            None => {
                self.files.push(label.to_string());
                self.files.len() - 1
            }
        }
    }

    fn push(&mut self, file: usize, line: u32) {
        self.lines.push((file, line));
    }

    /// The file and line that `line` (1-based) of the expanded source came from.
    pub fn origin(&self, line: u32) -> Option<(&str, u32)> {
        let &(file, original) = self.lines.get((line as usize).checked_sub(1)?)?;
        Some((&self.files[file], original))
    }

    /// A compiler log in original coordinates: every line location `0:LINE` (ANGLE's
    /// `ERROR: 0:12: ...`, Mesa's `0:12(5): error: ...`) becomes `FILE:LINE`.
    pub fn rewrite_log(&self, log: &str) -> String {
        let mut out = String::with_capacity(log.len() + 64);
        for (i, text) in log.split('\n').enumerate() {
            if i > 0 {
                out.push('\n');
            }
            out.push_str(&self.rewrite_log_line(text));
        }
        out
    }

    fn rewrite_log_line(&self, text: &str) -> String {
        // The location comes first, or after a severity word ("ERROR: ", "WARNING: ").
        let start = match text.find(": 0:") {
            Some(i) if text[..i].chars().all(|c| c.is_ascii_alphabetic()) => i + 2,
            _ if text.starts_with("0:") => 0,
            _ => return text.to_string(),
        };
        let digits = &text[start + 2..];
        let len = digits.bytes().take_while(u8::is_ascii_digit).count();
        let Ok(line) = digits[..len].parse::<u32>() else {
            return text.to_string();
        };
        match self.origin(line) {
            Some((file, original)) => {
                format!("{}{file}:{original}{}", &text[..start], &digits[len..])
            }
            None => text.to_string(),
        }
    }
}

impl ShaderSource {
    /// Line `line` of this expanded source in words: `line N` of the entry file itself, or
    /// `line N of FILE` when it came from another file.
    pub fn describe_line(&self, line: u32) -> String {
        match self.lines.origin(line) {
            Some((file, l)) if file == self.label => format!("line {l}"),
            Some((file, l)) => format!("line {l} of {file}"),
            None => format!("line {line}"),
        }
    }
}

/// `message` with every `LABEL (line N)` of `source`'s label in original lines (the link
/// checks' form).
pub fn rewrite_labelled_lines(message: &str, source: &ShaderSource) -> String {
    let key = format!("{} (line ", source.label);
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find(&key) {
        let after = &rest[at + key.len()..];
        let len = after.bytes().take_while(u8::is_ascii_digit).count();
        match (after[..len].parse::<u32>(), after[len..].starts_with(')')) {
            (Ok(line), true) => {
                out.push_str(&rest[..at]);
                out.push_str(&format!(
                    "{} ({})",
                    source.label,
                    source.describe_line(line)
                ));
                rest = &after[len + 1..];
            }
            _ => {
                out.push_str(&rest[..at + key.len()]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// `N: message` (what follows `line ` in a parse error) as `line M[ of FILE]: message`.
pub fn rewrite_leading_line(rest: &str, source: &ShaderSource) -> String {
    let len = rest.bytes().take_while(u8::is_ascii_digit).count();
    match rest[..len].parse::<u32>() {
        Ok(line) => format!("{}{}", source.describe_line(line), &rest[len..]),
        Err(_) => format!("line {rest}"),
    }
}

/// Finds an included file: `(including file's label, name)` to `(label, text)`, `None` when
/// there is no such file.
pub type Resolver<'a> = dyn Fn(&str, &str) -> Option<(String, String)> + 'a;

impl ShaderSource {
    /// `text` (from the file `label`) with its `#include`s expanded through `resolve`.
    pub fn expand(label: &str, text: &str, resolve: &Resolver) -> Result<ShaderSource> {
        let mut out = ShaderSource {
            label: label.to_string(),
            text: String::with_capacity(text.len()),
            lines: LineMap::default(),
        };
        let mut included = Vec::new();
        let mut stack = vec![label.to_string()];
        expand_into(&mut out, label, text, resolve, &mut stack, &mut included)?;
        Ok(out)
    }

    /// The source with `#define NAME VALUE` lines inserted right after its `#version` line (at
    /// the top when it has none): compile-time constants, as a page builds its sources by
    /// string concatenation. They map to [`DEFINES_LABEL`], lines 1, 2, ...
    pub fn with_defines(self, defines: &[(&str, String)]) -> ShaderSource {
        let block: Vec<String> = defines
            .iter()
            .map(|(name, value)| format!("#define {name} {value}\n"))
            .collect();
        self.insert_after_version(DEFINES_LABEL, &block)
    }

    /// The source in another dialect: its `#version` line's text replaced by `version` (the line
    /// keeps its place and its origin) and `header` lines inserted after it, mapped to the
    /// pseudo-file `header_label`. How webgl2 compiles gl4's entry files as GLSL ES 3.00.
    pub fn as_dialect(
        mut self,
        version: &str,
        header_label: &str,
        header: &[String],
    ) -> ShaderSource {
        let mut lines: Vec<String> = self
            .text
            .split_inclusive('\n')
            .map(str::to_string)
            .collect();
        if let Some(l) = lines
            .iter_mut()
            .find(|l| l.trim_start().starts_with("#version"))
        {
            let newline = if l.ends_with('\n') { "\n" } else { "" };
            *l = format!("{version}{newline}");
        }
        self.text = lines.concat();
        self.insert_after_version(header_label, header)
    }

    /// `block` (whole lines) inserted right after the `#version` line (at the top without one),
    /// mapped to the pseudo-file `label`, lines 1, 2, ...
    fn insert_after_version(self, label: &str, block: &[String]) -> ShaderSource {
        if block.is_empty() {
            return self;
        }
        let mut lines: Vec<&str> = self.text.split_inclusive('\n').collect();
        let mut map = self.lines.lines.clone();
        let mut files = self.lines.files.clone();
        let at = lines
            .iter()
            .position(|l| l.trim_start().starts_with("#version"))
            .map_or(0, |i| i + 1);
        let version_ends_line = at == 0 || lines[at - 1].ends_with('\n');
        files.push(label.to_string());
        let block_file = files.len() - 1;
        let newline = String::from("\n");
        let mut inserted: Vec<&str> = Vec::new();
        if !version_ends_line {
            inserted.push(&newline);
        }
        inserted.extend(block.iter().map(String::as_str));
        lines.splice(at..at, inserted);
        map.splice(at..at, (1..=block.len() as u32).map(|l| (block_file, l)));
        ShaderSource {
            label: self.label,
            text: lines.concat(),
            lines: LineMap { files, lines: map },
        }
    }
}

fn expand_into(
    out: &mut ShaderSource,
    label: &str,
    text: &str,
    resolve: &Resolver,
    stack: &mut Vec<String>,
    included: &mut Vec<String>,
) -> Result<()> {
    let file = out.lines.file_index(label);
    let mut conditionals = 0usize;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let number = i as u32 + 1;
        let directive = line.trim_start();
        if directive.starts_with("#if") {
            conditionals += 1;
        } else if directive.starts_with("#endif") {
            conditionals = conditionals.saturating_sub(1);
        }
        let Some(rest) = directive.strip_prefix("#include") else {
            out.text.push_str(line);
            out.lines.push(file, number);
            continue;
        };
        let name = include_name(rest).ok_or_else(|| {
            anyhow::anyhow!(
                "{label}:{number}: `{}`: write an include as #include \"name.glsl\"",
                line.trim_end()
            )
        })?;
        if conditionals > 0 {
            bail!(
                "{label}:{number}: #include \"{name}\" inside #if/#ifdef/#ifndef: includes are \
                 expanded before the preprocessor runs, so the condition would not apply; \
                 include unconditionally"
            );
        }
        let (child, child_text) = resolve(label, name).ok_or_else(|| {
            anyhow::anyhow!("{label}:{number}: #include \"{name}\": no such file")
        })?;
        if let Some(at) = stack.iter().position(|f| *f == child) {
            let cycle: Vec<&str> = stack[at..]
                .iter()
                .map(String::as_str)
                .chain([child.as_str()])
                .collect();
            bail!(
                "{label}:{number}: #include \"{name}\" makes a cycle: {}",
                cycle.join(" -> ")
            );
        }
        if included.contains(&child) {
            // Each file once: a second include adds nothing (the line stays, blank).
            out.text.push('\n');
            out.lines.push(file, number);
            continue;
        }
        included.push(child.clone());
        stack.push(child.clone());
        expand_into(out, &child, &child_text, resolve, stack, included)?;
        stack.pop();
        if !out.text.ends_with('\n') {
            out.text.push('\n');
        }
    }
    Ok(())
}

/// `name` of ` "name"` (the rest of an `#include` line, comments allowed after it).
fn include_name(rest: &str) -> Option<&str> {
    let rest = rest.trim_start().strip_prefix('"')?;
    let (name, after) = rest.split_once('"')?;
    let after = after.trim();
    (!name.is_empty() && (after.is_empty() || after.starts_with("//"))).then_some(name)
}

/// Whether `name` is one of `declared` (a program's [`declared_uniforms`]).
pub fn declares(declared: Option<&Vec<String>>, name: &str) -> bool {
    let base = name.split('[').next().unwrap_or(name);
    declared.is_some_and(|d| d.iter().any(|n| n == base))
}

/// The uniform names `text` declares (`uniform TYPE NAME;`, `uniform TYPE A, B[2];`), whether
/// or not a preprocessor condition leaves them out: the backends accept a value for a declared
/// uniform the compiler removed (as WebGL does for an inactive one) and refuse names no shader
/// declares.
pub fn declared_uniforms(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("").trim();
        let Some(rest) = code.strip_prefix("uniform ") else {
            continue;
        };
        let mut words = rest.split_whitespace().peekable();
        if matches!(words.peek(), Some(&("highp" | "mediump" | "lowp"))) {
            words.next();
        }
        words.next(); // the type
        let declarators: String = words.collect::<Vec<_>>().join(" ");
        for d in declarators.trim_end_matches(';').split(',') {
            let name: String = d
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                names.push(name);
            }
        }
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(
        list: &'static [(&'static str, &'static str)],
    ) -> impl Fn(&str, &str) -> Option<(String, String)> {
        move |_, name| {
            list.iter()
                .find(|(n, _)| *n == name)
                .map(|(n, t)| (format!("lib/{n}"), t.to_string()))
        }
    }

    #[test]
    fn includes_expand_once_with_a_line_map() {
        let resolve = files(&[
            ("a.glsl", "float a() { return 1.0; }\n"),
            ("b.glsl", "#include \"a.glsl\"\nfloat b() { return a(); }\n"),
        ]);
        let src =
            "#version 100\n#include \"a.glsl\"\n#include \"b.glsl\" // b needs a\nvoid main() {}\n";
        let s = ShaderSource::expand("x.frag", src, &resolve).unwrap();
        assert_eq!(
            s.text,
            "#version 100\nfloat a() { return 1.0; }\n\nfloat b() { return a(); }\nvoid main() {}\n"
        );
        assert_eq!(s.text.matches("float a()").count(), 1, "a.glsl once");
        assert_eq!(s.lines.origin(1), Some(("x.frag", 1)));
        assert_eq!(s.lines.origin(2), Some(("lib/a.glsl", 1)));
        // The second include of a.glsl (inside b.glsl) is a blank line of b.glsl.
        assert_eq!(s.lines.origin(3), Some(("lib/b.glsl", 1)));
        assert_eq!(s.lines.origin(4), Some(("lib/b.glsl", 2)));
        assert_eq!(s.lines.origin(5), Some(("x.frag", 4)));
        assert_eq!(s.lines.origin(6), None);
        assert_eq!(s.label, "x.frag");
    }

    #[test]
    fn cycles_missing_files_and_conditional_includes_are_clear_errors() {
        let resolve = files(&[
            ("a.glsl", "// a\n#include \"b.glsl\"\n"),
            ("b.glsl", "#include \"a.glsl\"\n"),
        ]);
        let e = ShaderSource::expand("x.frag", "#include \"a.glsl\"\n", &resolve).unwrap_err();
        assert_eq!(
            e.to_string(),
            "lib/b.glsl:1: #include \"a.glsl\" makes a cycle: lib/a.glsl -> lib/b.glsl -> lib/a.glsl"
        );
        let e =
            ShaderSource::expand("x.frag", "\n\n#include \"nope.glsl\"\n", &resolve).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.frag:3: #include \"nope.glsl\": no such file"
        );
        let e = ShaderSource::expand("x.frag", "#include <a.glsl>\n", &resolve).unwrap_err();
        assert!(
            e.to_string().starts_with("x.frag:1: `#include <a.glsl>`"),
            "{e}"
        );
        let e = ShaderSource::expand(
            "x.frag",
            "#ifdef X\n#include \"a.glsl\"\n#endif\n",
            &resolve,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("x.frag:2: #include \"a.glsl\" inside #if"),
            "{e}"
        );
        // A file including itself.
        let own = files(&[("s.glsl", "#include \"s.glsl\"\n")]);
        let e = ShaderSource::expand("x.frag", "#include \"s.glsl\"\n", &own).unwrap_err();
        assert!(
            e.to_string().contains("cycle: lib/s.glsl -> lib/s.glsl"),
            "{e}"
        );
    }

    #[test]
    fn defines_are_their_own_pseudo_file() {
        let resolve = files(&[("a.glsl", "float a;\n")]);
        let s = ShaderSource::expand(
            "x.frag",
            "#version 100\n#include \"a.glsl\"\nvoid main() {}",
            &resolve,
        )
        .unwrap()
        .with_defines(&[("N", "4".into()), ("M", "1".into())]);
        assert_eq!(
            s.text,
            "#version 100\n#define N 4\n#define M 1\nfloat a;\nvoid main() {}"
        );
        assert_eq!(s.lines.origin(1), Some(("x.frag", 1)));
        assert_eq!(s.lines.origin(2), Some((DEFINES_LABEL, 1)));
        assert_eq!(s.lines.origin(3), Some((DEFINES_LABEL, 2)));
        assert_eq!(s.lines.origin(4), Some(("lib/a.glsl", 1)));
        assert_eq!(s.lines.origin(5), Some(("x.frag", 3)));
        // Without a #version line they go first.
        let s = ShaderSource::expand("y.frag", "void main() {}\n", &resolve)
            .unwrap()
            .with_defines(&[("N", "4".into())]);
        assert_eq!(s.text, "#define N 4\nvoid main() {}\n");
        assert_eq!(s.lines.origin(2), Some(("y.frag", 1)));
    }

    #[test]
    fn compiler_logs_are_rewritten_to_original_lines() {
        let resolve = files(&[("a.glsl", "one\ntwo\n")]);
        let s = ShaderSource::expand(
            "x.frag",
            "#version 100\n#include \"a.glsl\"\nthree\n",
            &resolve,
        )
        .unwrap();
        let angle = "WARNING: 0:1: 'x' : something\nERROR: 0:3: 'y' : undeclared identifier\nERROR: 0:4: '' : compilation terminated\n";
        assert_eq!(
            s.lines.rewrite_log(angle),
            "WARNING: x.frag:1: 'x' : something\nERROR: lib/a.glsl:2: 'y' : undeclared identifier\nERROR: x.frag:3: '' : compilation terminated\n"
        );
        let mesa = "0:2(7): error: `q' undeclared\n0:9(1): error: beyond the source";
        assert_eq!(
            s.lines.rewrite_log(mesa),
            "lib/a.glsl:1(7): error: `q' undeclared\n0:9(1): error: beyond the source"
        );
        assert_eq!(
            s.lines.rewrite_log("error: linking failed"),
            "error: linking failed"
        );
    }

    #[test]
    fn link_messages_name_original_lines() {
        let resolve = files(&[("a.glsl", "one\ntwo\n")]);
        let s = ShaderSource::expand(
            "x.vert",
            "#version 100\n#include \"a.glsl\"\nvarying vec3 v;\n",
            &resolve,
        )
        .unwrap()
        .with_defines(&[("N", "1".into())]);
        // Expanded: 1 #version, 2 define, 3-4 a.glsl, 5 varying.
        let m =
            "varying 'v' is vec3 in x.vert (line 5) but vec2 in y.frag (line 5); x.vert (line 3)";
        assert_eq!(
            rewrite_labelled_lines(m, &s),
            "varying 'v' is vec3 in x.vert (line 3) but vec2 in y.frag (line 5); x.vert (line 1 of lib/a.glsl)"
        );
        assert_eq!(
            rewrite_leading_line("2: bad token", &s),
            "line 1 of <defines>: bad token"
        );
        assert_eq!(s.describe_line(5), "line 3");
    }

    #[test]
    fn declared_uniforms_are_found_with_or_without_precision() {
        let text = "uniform vec4 uSize;   // (w, h, 1/w, 1/h)\nuniform highp float uA, uB[2];\n#ifdef X\nuniform sampler2D uS;\n#endif\n// uniform vec4 uNot;\nvoid main() {}\n";
        assert_eq!(declared_uniforms(text), ["uSize", "uA", "uB", "uS"]);
    }
}
