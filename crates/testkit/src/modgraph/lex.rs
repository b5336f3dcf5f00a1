//! The small lexer behind [`super::crate_graph`]: comments, strings and character literals blanked
//! out, tokens, use trees expanded, and what one file says (child modules, uses, code paths).

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Ident(String),
    Punct(char),
    /// `::`
    Sep,
}

/// Source with comments, strings and character literals blanked out.
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let prev_ident = i > 0 && ident(c[i - 1]);
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if !prev_ident && (c[i] == 'r' || (c[i] == 'b' && c.get(i + 1) == Some(&'r'))) && {
            let j = if c[i] == 'b' { i + 2 } else { i + 1 };
            let mut k = j;
            while c.get(k) == Some(&'#') {
                k += 1;
            }
            c.get(k) == Some(&'"')
        } {
            // Raw string: r"…", r#"…"#, br"…".
            let mut j = if c[i] == 'b' { i + 2 } else { i + 1 };
            let mut hashes = 0;
            while c[j] == '#' {
                hashes += 1;
                j += 1;
            }
            j += 1;
            'raw: while j < c.len() {
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break 'raw;
                }
                j += 1;
            }
            i = j;
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            if c.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
            } else {
                // A lifetime or a label.
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn tokens(code: &str) -> Vec<Tok> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch.is_alphabetic() || ch == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[s..i].iter().collect();
            // Raw identifiers: r#name.
            if word == "r" && c.get(i) == Some(&'#') && c.get(i + 1).is_some_and(|n| n.is_alphabetic() || *n == '_') {
                let s = i + 1;
                i = s;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
                out.push(Tok::Ident(c[s..i].iter().collect()));
            } else {
                out.push(Tok::Ident(word));
            }
        } else if ch.is_ascii_digit() {
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_' || c[i] == '.') {
                i += 1;
            }
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(Tok::Sep);
            i += 2;
        } else if ch.is_whitespace() {
            i += 1;
        } else {
            out.push(Tok::Punct(ch));
            i += 1;
        }
    }
    out
}

/// One path of a use tree; `alias` is the name it binds (`None` for globs).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct UsePath {
    pub segments: Vec<String>,
    pub glob: bool,
    pub alias: Option<String>,
}

/// Expands a use tree from `toks[*i]` up to its end (`;`, `,` or `}` at this level).
fn use_tree(toks: &[Tok], i: &mut usize, prefix: &[String], out: &mut Vec<UsePath>) {
    let mut segs = prefix.to_vec();
    loop {
        match toks.get(*i) {
            Some(Tok::Ident(w)) if w != "as" => {
                segs.push(w.clone());
                *i += 1;
            }
            Some(Tok::Sep) => *i += 1,
            Some(Tok::Punct('*')) => {
                *i += 1;
                out.push(UsePath { segments: segs, glob: true, alias: None });
                return;
            }
            Some(Tok::Punct('{')) => {
                *i += 1;
                loop {
                    match toks.get(*i) {
                        Some(Tok::Punct('}')) => {
                            *i += 1;
                            return;
                        }
                        Some(Tok::Punct(',')) => *i += 1,
                        None => return,
                        _ => use_tree(toks, i, &segs, out),
                    }
                }
            }
            _ => break,
        }
    }
    // `self` inside braces names the prefix itself.
    if segs.last().map(String::as_str) == Some("self") {
        segs.pop();
    }
    let mut alias = segs.last().cloned();
    if toks.get(*i) == Some(&Tok::Ident("as".into())) {
        alias = match toks.get(*i + 1) {
            Some(Tok::Ident(a)) if a != "_" => Some(a.clone()),
            _ => None,
        };
        *i += 2;
    }
    if !segs.is_empty() {
        out.push(UsePath { segments: segs, glob: false, alias });
    }
}

/// What one file says: child modules, use items and code paths (each with its logical module).
#[derive(Debug, Default)]
pub(super) struct FileItems {
    pub children: Vec<String>,
    /// `(logical module, path, is pub)`.
    pub uses: Vec<(Vec<String>, UsePath, bool)>,
    /// `(logical module, path)` of paths in code.
    pub paths: Vec<(Vec<String>, Vec<String>)>,
}

pub(super) fn read_items(code: &str, module: &[String]) -> FileItems {
    let toks = tokens(&strip(code));
    let mut items = FileItems::default();
    // Inline modules: (name, brace depth at which it opened).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let logical = |inline: &[(String, usize)]| {
        let mut m = module.to_vec();
        m.extend(inline.iter().map(|(n, _)| n.clone()));
        m
    };
    let mut i = 0;
    while i < toks.len() {
        match &toks[i] {
            Tok::Punct('{') => {
                depth += 1;
                i += 1;
            }
            Tok::Punct('}') => {
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
                i += 1;
            }
            Tok::Ident(w) if w == "mod" => {
                if let Some(Tok::Ident(name)) = toks.get(i + 1) {
                    match toks.get(i + 2) {
                        Some(Tok::Punct(';')) if inline.is_empty() => items.children.push(name.clone()),
                        Some(Tok::Punct('{')) => {
                            depth += 1;
                            inline.push((name.clone(), depth));
                            i += 3;
                            continue;
                        }
                        _ => {}
                    }
                }
                i += 1;
            }
            Tok::Ident(w) if w == "use" => {
                // `pub use` / `pub(crate) use`: look back over the visibility.
                let mut j = i;
                if j > 0 && toks[j - 1] == Tok::Punct(')') {
                    while j > 0 && toks[j - 1] != Tok::Punct('(') {
                        j -= 1;
                    }
                    j = j.saturating_sub(1);
                }
                let is_pub = j > 0 && toks[j - 1] == Tok::Ident("pub".into());
                i += 1;
                let mut found = Vec::new();
                // A leading `::` means an external crate.
                if toks.get(i) == Some(&Tok::Sep) {
                    i += 1;
                }
                use_tree(&toks, &mut i, &[], &mut found);
                let here = logical(&inline);
                for p in found {
                    items.uses.push((here.clone(), p, is_pub));
                }
                while i < toks.len() && toks[i] != Tok::Punct(';') {
                    i += 1;
                }
            }
            Tok::Ident(first) if toks.get(i + 1) == Some(&Tok::Sep) && !(i > 0 && toks[i - 1] == Tok::Sep) => {
                let mut segs = vec![first.clone()];
                let mut j = i + 1;
                while toks.get(j) == Some(&Tok::Sep) {
                    match toks.get(j + 1) {
                        Some(Tok::Ident(w)) => segs.push(w.clone()),
                        _ => break,
                    }
                    j += 2;
                }
                items.paths.push((logical(&inline), segs));
                i = j;
            }
            _ => i += 1,
        }
    }
    items
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn use_trees_aliases_and_globs() {
        let toks = tokens("crate::a::{b, c::{d as e, self}, f::*};");
        let mut out = Vec::new();
        let mut i = 0;
        use_tree(&toks, &mut i, &[], &mut out);
        let segs: Vec<String> = out.iter().map(|u| u.segments.join("::")).collect();
        assert_eq!(segs, ["crate::a::b", "crate::a::c::d", "crate::a::c", "crate::a::f"]);
        assert_eq!(out[1].alias.as_deref(), Some("e"));
        assert!(out[3].glob);
    }

    #[test]
    fn strings_chars_and_lifetimes_are_blanked_correctly() {
        let s = strip("let a = '\"'; let b: &'static str = r#\"crate::x\"#; /* crate::y /* nested */ */ crate::z");
        assert!(!s.contains("crate::x") && !s.contains("crate::y") && s.contains("crate::z") && s.contains("'static"));
    }
}
