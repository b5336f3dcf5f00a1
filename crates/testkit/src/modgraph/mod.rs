//! A crate's module graph, read from its source, and the import cycles between its files.
//!
//! Each file is a module: `lib.rs`/`main.rs` is the root, `a.rs` or `a/mod.rs` is `a`, `a/b.rs` is
//! `a::b` (found through `mod` declarations from the root). Inline modules (`mod tests { … }`)
//! belong to their file. An edge `A → B` means a file uses something that lives in another file:
//!
//! * a `use` item, or a path in code that starts with `crate::`, `super::`, `self::` or the name of
//!   one of the module's child modules, resolved to the file of the module it names;
//! * names re-exported by a facade are followed to where they come from (`use crate::Foo` where
//!   `lib.rs` says `pub use bar::Foo` is an edge to `bar`);
//! * `mod` declarations and the `pub use` items of facades (`lib.rs`, `main.rs`, `mod.rs`) are the
//!   crate's structure, not uses: they are not edges. A `pub use` in any other file is a use.
//!
//! Comments, strings and character literals are ignored. The reader is a small lexer, not a Rust
//! parser: it understands use trees (`a::{b, c::{d as e}, self, *}`), visibility (`pub(crate)`),
//! attributes and nested inline modules, which is what modnav's sources use.

mod lex;

use lex::{read_items, FileItems};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One file of the crate.
#[derive(Debug, Clone)]
pub struct Module {
    /// Module path below the crate root (`[]` for the root).
    pub path: Vec<String>,
    /// The source file.
    pub file: PathBuf,
    /// Whether the file is a facade (`lib.rs`, `main.rs` or `mod.rs`).
    pub facade: bool,
}

/// The modules of a crate and the uses between their files.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    /// Every file reached from the root through `mod` declarations.
    pub modules: Vec<Module>,
    /// `(from, to)` indices into `modules`: `from` uses something that lives in `to`.
    pub edges: BTreeSet<(usize, usize)>,
}

/// Reads the crate whose root file is `root` (`src/lib.rs` or `src/main.rs`).
pub fn crate_graph(root: &Path) -> Result<Graph, String> {
    let mut g = Graph::default();
    let mut items: Vec<FileItems> = Vec::new();
    // (module path, file, directory its children live in)
    let mut todo =
        vec![(Vec::<String>::new(), root.to_path_buf(), root.parent().unwrap_or(Path::new(".")).to_path_buf())];
    while let Some((path, file, child_dir)) = todo.pop() {
        let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        let it = read_items(&text, &path);
        for c in &it.children {
            let flat = child_dir.join(format!("{c}.rs"));
            let nested = child_dir.join(c).join("mod.rs");
            let mut p = path.clone();
            p.push(c.clone());
            if flat.is_file() {
                todo.push((p, flat, child_dir.join(c)));
            } else if nested.is_file() {
                todo.push((p, nested, child_dir.join(c)));
            } else {
                return Err(format!(
                    "{}: `mod {c};` has no file {} or {}",
                    file.display(),
                    flat.display(),
                    nested.display()
                ));
            }
        }
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let facade = matches!(name, "lib.rs" | "main.rs" | "mod.rs");
        g.modules.push(Module { path, file, facade });
        items.push(it);
    }
    let index: BTreeMap<Vec<String>, usize> = g.modules.iter().enumerate().map(|(i, m)| (m.path.clone(), i)).collect();
    // Re-exports: module → (bound name → absolute path).
    let mut reexports: BTreeMap<usize, BTreeMap<String, Vec<String>>> = BTreeMap::new();
    for (mi, it) in items.iter().enumerate() {
        for (here, u, is_pub) in &it.uses {
            if !*is_pub || u.glob {
                continue;
            }
            if let (Some(abs), Some(alias)) = (absolute(&index, here, &u.segments), &u.alias) {
                reexports.entry(mi).or_default().insert(alias.clone(), abs);
            }
        }
    }
    for (mi, it) in items.iter().enumerate() {
        let facade = g.modules[mi].facade;
        let mut targets: Vec<Vec<String>> = Vec::new();
        for (here, u, is_pub) in &it.uses {
            if *is_pub && facade {
                continue;
            }
            if let Some(abs) = absolute(&index, here, &u.segments) {
                targets.push(abs);
            }
        }
        for (here, p) in &it.paths {
            let first = p[0].as_str();
            let child = {
                let mut c = here.clone();
                c.push(p[0].clone());
                index.contains_key(&c)
            };
            if matches!(first, "crate" | "super" | "self") || child {
                if let Some(abs) = absolute(&index, here, p) {
                    targets.push(abs);
                }
            }
        }
        for t in targets {
            if let Some(to) = resolve(&index, &reexports, &t, 0) {
                if to != mi {
                    g.edges.insert((mi, to));
                }
            }
        }
    }
    Ok(g)
}

/// `segments` as an absolute path below the crate root, seen from module `here`; `None` for
/// paths into other crates.
fn absolute(index: &BTreeMap<Vec<String>, usize>, here: &[String], segments: &[String]) -> Option<Vec<String>> {
    let first = segments.first()?;
    let mut base: Vec<String> = match first.as_str() {
        "crate" => Vec::new(),
        "self" => here.to_vec(),
        "super" => {
            let mut b = here.to_vec();
            b.pop()?;
            b
        }
        _ => {
            let mut c = here.to_vec();
            c.push(first.clone());
            // Only a child module (or an inline module of this file) is a relative path.
            if !index.contains_key(&c) && !index.keys().any(|k| k.starts_with(&c)) {
                return None;
            }
            let mut b = here.to_vec();
            b.push(first.clone());
            b
        }
    };
    let mut rest = &segments[1..];
    if first == "super" || first == "self" || first == "crate" {
        while rest.first().map(String::as_str) == Some("super") {
            base.pop()?;
            rest = &rest[1..];
        }
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// The module (file) an absolute path lives in, following re-exports.
fn resolve(
    index: &BTreeMap<Vec<String>, usize>,
    reexports: &BTreeMap<usize, BTreeMap<String, Vec<String>>>,
    path: &[String],
    depth: usize,
) -> Option<usize> {
    let mut n = path.len();
    let (module, rest) = loop {
        if let Some(&m) = index.get(&path[..n]) {
            break (m, &path[n..]);
        }
        if n == 0 {
            return None;
        }
        n -= 1;
    };
    if depth < 8 {
        if let Some(first) = rest.first() {
            if let Some(target) = reexports.get(&module).and_then(|r| r.get(first)) {
                let mut t = target.clone();
                t.extend(rest[1..].iter().cloned());
                if t != path {
                    return resolve(index, reexports, &t, depth + 1).or(Some(module));
                }
            }
        }
    }
    Some(module)
}

impl Graph {
    /// Groups of files that use each other in a cycle (strongly connected components of more than
    /// one file), each as its files' paths, sorted.
    pub fn cycles(&self) -> Vec<Vec<PathBuf>> {
        let n = self.modules.len();
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in &self.edges {
            adj[a].push(b);
        }
        // Tarjan's algorithm, iteratively.
        let (mut index, mut low, mut on) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
        let (mut stack, mut next, mut out) = (Vec::new(), 0usize, Vec::new());
        for s in 0..n {
            if index[s] != usize::MAX {
                continue;
            }
            let mut call: Vec<(usize, usize)> = vec![(s, 0)];
            index[s] = next;
            low[s] = next;
            next += 1;
            stack.push(s);
            on[s] = true;
            while let Some(&mut (v, ref mut k)) = call.last_mut() {
                if *k < adj[v].len() {
                    let w = adj[v][*k];
                    *k += 1;
                    if index[w] == usize::MAX {
                        index[w] = next;
                        low[w] = next;
                        next += 1;
                        stack.push(w);
                        on[w] = true;
                        call.push((w, 0));
                    } else if on[w] {
                        low[v] = low[v].min(index[w]);
                    }
                } else {
                    call.pop();
                    if let Some(&(u, _)) = call.last() {
                        low[u] = low[u].min(low[v]);
                    }
                    if low[v] == index[v] {
                        let mut comp = Vec::new();
                        while let Some(w) = stack.pop() {
                            on[w] = false;
                            comp.push(self.modules[w].file.clone());
                            if w == v {
                                break;
                            }
                        }
                        if comp.len() > 1 {
                            comp.sort();
                            out.push(comp);
                        }
                    }
                }
            }
        }
        out.sort();
        out
    }

    /// The file names of the modules `file` uses (for messages and tests).
    pub fn uses_of(&self, file: &Path) -> Vec<PathBuf> {
        let Some(i) = self.modules.iter().position(|m| m.file == file) else { return Vec::new() };
        self.edges.iter().filter(|(a, _)| *a == i).map(|(_, b)| self.modules[*b].file.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_crate(files: &[(&str, &str)]) -> (PathBuf, Graph) {
        let dir = std::env::temp_dir().join(format!(
            "modgraph-{}-{}",
            std::process::id(),
            std::thread::current().name().unwrap_or("t").replace("::", "_")
        ));
        let _ = std::fs::remove_dir_all(&dir);
        for (p, text) in files {
            let f = dir.join(p);
            std::fs::create_dir_all(f.parent().unwrap()).unwrap();
            std::fs::write(f, text).unwrap();
        }
        let g = crate_graph(&dir.join("lib.rs")).unwrap();
        (dir, g)
    }

    fn names(g: &Graph, dir: &Path) -> Vec<Vec<String>> {
        g.cycles()
            .into_iter()
            .map(|c| c.iter().map(|p| p.strip_prefix(dir).unwrap().display().to_string()).collect())
            .collect()
    }

    #[test]
    fn a_use_cycle_between_two_files_is_found() {
        let (dir, g) = write_crate(&[
            ("lib.rs", "pub mod a;\npub mod b;\npub use a::A;\n"),
            ("a.rs", "use crate::b::B;\npub struct A(B);\n"),
            ("b.rs", "pub struct B;\nfn f() -> crate::A { todo!() }\n"),
        ]);
        assert_eq!(names(&g, &dir), vec![vec!["a.rs".to_string(), "b.rs".to_string()]]);
    }

    #[test]
    fn facade_reexports_and_mod_declarations_are_not_uses() {
        let (dir, g) = write_crate(&[
            (
                "lib.rs",
                "//! crate::b::B in a comment\npub mod a;\npub mod b;\npub use a::A;\npub use b::{B, self as bee};\n",
            ),
            ("a.rs", "use crate::B;\nconst S: &str = \"crate::a::A\";\npub struct A(B);\n"),
            (
                "b.rs",
                "pub struct B;\n#[cfg(test)]\nmod tests {\n    use super::*;\n    #[test] fn t() { let _ = B; }\n}\n",
            ),
        ]);
        assert!(names(&g, &dir).is_empty(), "{:?}", g.edges);
        assert_eq!(g.uses_of(&dir.join("a.rs")), vec![dir.join("b.rs")]);
    }

    #[test]
    fn nested_modules_super_paths_and_child_paths() {
        let (dir, g) = write_crate(&[
            ("lib.rs", "pub mod habitat;\npub mod load;\n"),
            ("load.rs", "pub fn load() { crate::habitat::scene(); }\npub fn asset() {}\n"),
            ("habitat/mod.rs", "mod json;\nmod attrs;\npub fn scene() { attrs::read(); crate::load::asset(); }\n"),
            ("habitat/json.rs", "pub struct Obj;\n"),
            ("habitat/attrs.rs", "use super::json::Obj;\npub fn read() -> Option<Obj> { None }\n"),
        ]);
        assert_eq!(names(&g, &dir), vec![vec!["habitat/mod.rs".to_string(), "load.rs".to_string()]]);
        assert_eq!(g.uses_of(&dir.join("habitat/attrs.rs")), vec![dir.join("habitat/json.rs")]);
    }
}
