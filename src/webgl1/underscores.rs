//! Identifiers with `__`, which WebGL allows and the ANGLE in mozangle still refuses.
//!
//! GLSL ES 1.00 §3.8 reserves identifiers containing two consecutive underscores; WebGL 1.0
//! §6.44 "Double-Underscore in Shader Identifiers" lifts that (the conformance suite's
//! `shader-with-double-underscore.html` must compile since 1.0.4, and Chromium 156 compiles it),
//! but the older ANGLE that mozangle builds rejects them. So before ANGLE sees a source, every
//! identifier and macro name with `__` is given a name of the same length without it (`__`
//! becomes `_` + a character that follows `_` in no identifier of the source, so the new names
//! cannot meet any other), and everything ANGLE returns — its translation, its name maps, its
//! log — gets the page's names back. The same length keeps ANGLE's length limit (WebGL 1.0 §6.23)
//! judging the page's own names. The predefined macros `__LINE__`, `__FILE__` and `__VERSION__`
//! are left alone.

use std::collections::BTreeSet;

const PREDEFINED: [&str; 3] = ["__LINE__", "__FILE__", "__VERSION__"];

/// The renaming applied to one source: (page's name, name given to ANGLE).
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Renaming {
    names: Vec<(String, String)>,
}

/// Whether `c` may appear in a GLSL identifier.
fn ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The identifier tokens of `text` with their byte ranges (numbers skipped whole, so the `e` of
/// `1e5` or the `x` of `0x1F` is no identifier).
fn identifiers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if ident_char(c) {
            let start = i;
            while i < bytes.len() && ident_char(bytes[i]) {
                i += 1;
            }
            if !c.is_ascii_digit() {
                out.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    out
}

impl Renaming {
    /// `source` with every `__` name renamed, and the renaming; None when no character is free
    /// to stand for the second `_` (every one follows a `_` somewhere in the source).
    pub fn hide(source: &str) -> Option<(String, Renaming)> {
        let tokens = identifiers(source);
        let renamed: BTreeSet<&str> = tokens
            .iter()
            .map(|&(s, e)| &source[s..e])
            .filter(|t| t.contains("__") && !PREDEFINED.contains(t))
            .collect();
        if renamed.is_empty() {
            return Some((source.to_string(), Renaming::default()));
        }
        let used: BTreeSet<u8> = tokens
            .iter()
            .flat_map(|&(s, e)| source.as_bytes()[s..e].windows(2))
            .filter(|w| w[0] == b'_')
            .map(|w| w[1])
            .collect();
        let free = (b'A'..=b'Z')
            .chain(b'a'..=b'z')
            .chain(b'0'..=b'9')
            .find(|c| !used.contains(c))? as char;
        let stand_in = format!("_{free}");
        let names: Vec<(String, String)> = renamed
            .into_iter()
            .map(|n| (n.to_string(), n.replace("__", &stand_in)))
            .collect();
        let renaming = Renaming { names };
        let hidden = renaming.replace_tokens(source, |r, t| {
            r.names
                .iter()
                .find(|(page, _)| page == t)
                .map(|(_, given)| given.clone())
        });
        Some((hidden, renaming))
    }

    /// `text` (ANGLE's translation, a name, its log) with the page's names back, also where
    /// ANGLE prefixed them (`_u` + name in its output).
    pub fn restore(&self, text: &str) -> String {
        if self.names.is_empty() {
            return text.to_string();
        }
        self.replace_tokens(text, |r, t| {
            let (prefix, bare) = match t.strip_prefix("_u") {
                Some(bare) if r.page_name(bare).is_some() => ("_u", bare),
                _ => ("", t),
            };
            r.page_name(bare).map(|page| format!("{prefix}{page}"))
        })
    }

    fn page_name(&self, given: &str) -> Option<&str> {
        self.names
            .iter()
            .find(|(_, g)| g == given)
            .map(|(page, _)| page.as_str())
    }

    /// `text` with each identifier token `t` replaced by `with(self, t)` where that is Some.
    fn replace_tokens(&self, text: &str, with: impl Fn(&Self, &str) -> Option<String>) -> String {
        let mut out = String::with_capacity(text.len());
        let mut last = 0;
        for (s, e) in identifiers(text) {
            if let Some(new) = with(self, &text[s..e]) {
                out.push_str(&text[last..s]);
                out.push_str(&new);
                last = e;
            }
        }
        out.push_str(&text[last..]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_underscore_names_are_hidden_with_the_same_length_and_restored() {
        let src = "attribute vec4 foo__bar;\n#define M__X 1.0\nvoid main(){ gl_Position = foo__bar * M__X; int l = __LINE__; }";
        let (hidden, r) = Renaming::hide(src).unwrap();
        assert!(
            !hidden.contains("foo__bar") && !hidden.contains("M__X"),
            "{hidden}"
        );
        assert!(
            hidden.contains("__LINE__"),
            "predefined macros stay: {hidden}"
        );
        assert_eq!(hidden.len(), src.len());
        assert_eq!(r.restore(&hidden), src);
        // ANGLE's prefix is kept and the page's name put back behind it.
        let given = &r
            .names
            .iter()
            .find(|(page, _)| page == "foo__bar")
            .unwrap()
            .1;
        assert_eq!(r.restore(&format!("_u{given} = 1;")), "_ufoo__bar = 1;");
    }

    #[test]
    fn the_stand_in_meets_no_name_of_the_source() {
        // `_A` and `_B` already follow an underscore: the stand-in must be another character,
        // or `a__b` would become the existing `a_Ab`.
        let src = "float a_Ab; float x_B; float a__b;";
        let (hidden, r) = Renaming::hide(src).unwrap();
        assert_eq!(hidden, "float a_Ab; float x_B; float a_Cb;");
        assert_eq!(r.restore("a_Ab a_Cb"), "a_Ab a__b");
    }

    #[test]
    fn runs_of_underscores_and_numbers() {
        let (hidden, _) = Renaming::hide("float a___b = 1e5; float __c; int d = 0x1F;").unwrap();
        assert_eq!(hidden, "float a_A_b = 1e5; float _Ac; int d = 0x1F;");
        let (same, r) = Renaming::hide("void main(){}").unwrap();
        assert_eq!(r, Renaming::default());
        assert_eq!(same, "void main(){}");
    }
}
