//! No import cycles between the modules of any crate: the grader's crates (`crates/*/src`) and
//! the harness (`harness/src`). Cargo forbids cycles between crates, not between the modules of
//! one; a cycle there means two files that cannot be read, tested or moved apart (the issue that
//! split the grader into crates counted seven). A module `a` uses `b` when its code (not its
//! comments or strings) names `crate::b`, `super::b` or `b` in a `use crate::{...}` group; the
//! edges are compared between siblings (`interface::check` using `plan` is `interface` using
//! `plan`; a child using its parent, or a parent its child, is not a cycle).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The folders whose `.rs` files form one crate's module tree each.
fn crate_sources(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/ is there")
        .flatten()
        .map(|e| e.path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    dirs.push(root.join("harness/src"));
    dirs.sort();
    dirs
}

/// Every `.rs` file under `dir`, as its path relative to `dir` (`/`-separated) and its text.
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let relative = path.strip_prefix(dir).unwrap().to_string_lossy();
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((relative.replace('\\', "/"), text));
            }
        }
    }
    out.sort();
    out
}

/// The module path of a file: `grade.rs` is `[grade]`, `interface/mod.rs` is `[interface]`,
/// the crate roots (`lib.rs`, `main.rs`) are `[]`.
fn module_of(relative: &str) -> Vec<String> {
    let stem = relative.strip_suffix(".rs").unwrap_or(relative);
    let mut parts: Vec<String> = stem.split('/').map(str::to_string).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
        parts.clear();
    }
    parts
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    /// `::`
    Path,
    Open,
    Close,
    Comma,
    Star,
    Other,
}

/// The tokens of `text` that matter for paths, without comments, strings and characters: a
/// `crate::x` in a doc comment or a message is no use of `x`.
fn tokens(text: &str) -> Vec<Token> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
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
        } else if ch == 'r' && (next == Some('"') || next == Some('#')) && raw_string(&c, i) {
            // r"..." or r#"..."#: skip to the closing quote and as many hashes.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            j += 1;
            while j < c.len() {
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            i = j;
            out.push(Token::Other);
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push(Token::Other);
        } else if ch == '\'' {
            // A character ('x', '\n', '"') or a lifetime ('a): only a character closes.
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
            out.push(Token::Other);
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(Token::Ident(c[start..i].iter().collect()));
        } else if ch == ':' && next == Some(':') {
            out.push(Token::Path);
            i += 2;
        } else {
            out.push(match ch {
                '{' => Token::Open,
                '}' => Token::Close,
                ',' => Token::Comma,
                '*' => Token::Star,
                c if c.is_whitespace() => {
                    i += 1;
                    continue;
                }
                _ => Token::Other,
            });
            i += 1;
        }
    }
    out
}

/// Whether `r` at `i` starts a raw string (`r"`, `r#"`), not an identifier ending in `r`.
fn raw_string(c: &[char], i: usize) -> bool {
    if i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_') {
        return false;
    }
    let mut j = i + 1;
    while c.get(j) == Some(&'#') {
        j += 1;
    }
    c.get(j) == Some(&'"')
}

/// The paths of a use tree starting at `tokens[*at]` (after a `::`), each under `prefix`:
/// `a::b` is one, `{a, b::{c, d}}` three.
fn use_tree(tokens: &[Token], at: &mut usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    match tokens.get(*at) {
        Some(Token::Open) => {
            *at += 1;
            loop {
                match tokens.get(*at) {
                    None => return,
                    Some(Token::Close) => {
                        *at += 1;
                        return;
                    }
                    Some(Token::Comma) => *at += 1,
                    Some(_) => {
                        let before = *at;
                        use_tree(tokens, at, prefix.clone(), out);
                        if *at == before {
                            *at += 1;
                        }
                    }
                }
            }
        }
        Some(Token::Ident(name)) => {
            *at += 1;
            let mut path = prefix;
            if name != "self" {
                path.push(name.clone());
            }
            if tokens.get(*at) == Some(&Token::Path) {
                *at += 1;
                use_tree(tokens, at, path, out);
            } else {
                out.push(path);
            }
        }
        _ => out.push(prefix),
    }
}

/// The absolute module paths `text` (the file of module `module`) names through `crate::` and
/// `super::`, with the module each use is made from (an inline `mod tests { ... }` is a module
/// of its own, so its `super::` is the file's module).
fn references(module: &[String], text: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let tokens = tokens(text);
    let mut out = Vec::new();
    // The inline modules open at this point, with the brace depth each opened at.
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < tokens.len() {
        let here: Vec<String> = module
            .iter()
            .cloned()
            .chain(inline.iter().map(|(n, _)| n.clone()))
            .collect();
        match &tokens[i] {
            Token::Open => depth += 1,
            Token::Close => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            Token::Ident(kw) if kw == "mod" => {
                if let (Some(Token::Ident(name)), Some(Token::Open)) =
                    (tokens.get(i + 1), tokens.get(i + 2))
                {
                    inline.push((name.clone(), depth));
                    depth += 1;
                    i += 3;
                    continue;
                }
            }
            Token::Ident(kw) if kw == "crate" || kw == "super" => {
                let previous_is_path = i > 0 && tokens[i - 1] == Token::Path;
                if !previous_is_path && tokens.get(i + 1) == Some(&Token::Path) {
                    let mut base = if kw == "crate" {
                        Vec::new()
                    } else {
                        here[..here.len().saturating_sub(1)].to_vec()
                    };
                    let mut at = i + 2;
                    while kw == "super"
                        && tokens.get(at) == Some(&Token::Ident("super".into()))
                        && tokens.get(at + 1) == Some(&Token::Path)
                    {
                        base.pop();
                        at += 2;
                    }
                    let mut paths = Vec::new();
                    use_tree(&tokens, &mut at, base, &mut paths);
                    out.extend(paths.into_iter().map(|p| (here.clone(), p)));
                    i = at;
                    continue;
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// One import cycle: its modules in order (`[a, b, a]`), and where each step is named
/// (`a.rs: crate::b::f`).
#[derive(Debug)]
struct Cycle {
    path: Vec<String>,
    steps: Vec<String>,
}

impl Cycle {
    /// Its modules, sorted: the same cycle whichever module the search started from.
    fn members(&self) -> Vec<String> {
        let set: BTreeSet<&String> = self.path.iter().collect();
        set.into_iter().cloned().collect()
    }
}

impl std::fmt::Display for Cycle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.path.join(" -> "), self.steps.join("; "))
    }
}

/// The import cycles between sibling modules of one crate. `files` are the crate's sources as
/// [`sources`] gives them.
fn cycles(files: &[(String, String)]) -> Vec<Cycle> {
    // Every module: the files' and the inline ones (found as references are made from them).
    let mut modules: BTreeSet<Vec<String>> = files.iter().map(|(f, _)| module_of(f)).collect();
    let mut uses = Vec::new();
    for (file, text) in files {
        for (from, to) in references(&module_of(file), text) {
            modules.insert(from.clone());
            uses.push((file.clone(), from, to));
        }
    }
    // Edges between siblings, under their common parent: parent -> (a -> (b -> an example)).
    type Siblings = BTreeMap<String, BTreeMap<String, String>>;
    let mut graphs: BTreeMap<Vec<String>, Siblings> = BTreeMap::new();
    for (file, from, to) in uses {
        // The module named: the longest prefix of the path that is one.
        let Some(target) = (0..=to.len())
            .rev()
            .map(|n| to[..n].to_vec())
            .find(|p| modules.contains(p))
        else {
            continue;
        };
        let common = from.iter().zip(&target).take_while(|(a, b)| a == b).count();
        if common == from.len() || common == target.len() {
            continue; // a module and its ancestor or descendant
        }
        let example = format!("{file}: crate::{}", to.join("::"));
        graphs
            .entry(from[..common].to_vec())
            .or_default()
            .entry(from[common].clone())
            .or_default()
            .entry(target[common].clone())
            .or_insert(example);
    }
    let mut found = Vec::new();
    for (parent, graph) in &graphs {
        let prefix: String = parent.iter().map(|p| format!("{p}::")).collect();
        let mut reported: BTreeSet<BTreeSet<String>> = BTreeSet::new();
        for start in graph.keys() {
            if let Some(cycle) = cycle_from(graph, start) {
                let members: BTreeSet<String> = cycle.iter().cloned().collect();
                if !reported.insert(members) {
                    continue;
                }
                let names: Vec<String> = cycle.iter().map(|m| format!("{prefix}{m}")).collect();
                let steps: Vec<String> = cycle
                    .windows(2)
                    .map(|w| graph[&w[0]][&w[1]].clone())
                    .collect();
                found.push(Cycle { path: names, steps });
            }
        }
    }
    found
}

/// A cycle through `start` (`[start, .., start]`), by depth-first search, or `None`.
fn cycle_from(
    graph: &BTreeMap<String, BTreeMap<String, String>>,
    start: &str,
) -> Option<Vec<String>> {
    fn walk(
        graph: &BTreeMap<String, BTreeMap<String, String>>,
        start: &str,
        path: &mut Vec<String>,
        seen: &mut BTreeSet<String>,
    ) -> bool {
        let last = path.last().unwrap().clone();
        for next in graph.get(&last).into_iter().flat_map(|m| m.keys()) {
            if next == start {
                path.push(next.clone());
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if walk(graph, start, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    let mut seen = BTreeSet::from([start.to_string()]);
    walk(graph, start, &mut path, &mut seen).then_some(path)
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut found = Vec::new();
    let dirs = crate_sources(&root);
    assert!(dirs.len() >= 10, "{dirs:?}");
    for dir in dirs {
        let name = dir.strip_prefix(&root).unwrap().display().to_string();
        for cycle in cycles(&sources(&dir)) {
            found.push(format!("{name}: {cycle}"));
        }
    }
    assert!(
        found.is_empty(),
        "import cycles between modules (move what both use to a module below them):\n{}",
        found.join("\n")
    );
}

fn files(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(f, t)| (f.to_string(), t.to_string()))
        .collect()
}

#[test]
fn a_cycle_between_two_modules_is_found_and_named() {
    let found: Vec<String> = cycles(&files(&[
        ("lib.rs", "pub mod a; pub mod b;"),
        ("a.rs", "use crate::b::Thing;\npub fn f() {}"),
        ("b.rs", "pub struct Thing;\nfn g() { super::a::f() }"),
    ]))
    .iter()
    .map(ToString::to_string)
    .collect();
    assert_eq!(
        found,
        ["a -> b -> a (a.rs: crate::b::Thing; b.rs: crate::a::f)"]
    );
}

#[test]
fn a_longer_cycle_inside_a_folder_module_and_use_groups_are_found() {
    let found = cycles(&files(&[
        ("lib.rs", "pub mod x;"),
        ("x/mod.rs", "mod p; mod q; mod r;"),
        ("x/p.rs", "use crate::{x::q::Q, plan};"),
        ("x/q.rs", "pub struct Q; fn f() { super::r::g(); }"),
        ("x/r.rs", "use super::{p::{self}, q};"),
    ]));
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].members(), ["x::p", "x::q", "x::r"]);
    assert!(
        found[0]
            .to_string()
            .starts_with("x::p -> x::q -> x::r -> x::p ("),
        "{found:?}"
    );
}

#[test]
fn comments_strings_tests_of_the_parent_and_layered_uses_are_no_cycle() {
    let found = cycles(&files(&[
        ("lib.rs", "pub mod low; pub mod high;"),
        (
            "low.rs",
            "//! Used by [`crate::high`].\n/* crate::high::x */\npub fn f() -> &'static str { \
             \"crate::high::g\" }\nfn c() -> char { '\"' }\n\
             #[cfg(test)]\nmod tests { use super::f; use crate::low::f as g; }",
        ),
        (
            "high.rs",
            "use crate::low::f;\nconst R: &str = r#\"crate::low\"#;",
        ),
    ]));
    assert!(found.is_empty(), "{found:?}");
}
