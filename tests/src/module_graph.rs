//! The import graph between the top-level modules of one crate, read from the source text, and its cycles.
//!
//! A file `src/a.rs`, `src/a/mod.rs` or anything under `src/a/` belongs to the top-level module `a`; the crate root
//! (`lib.rs`, `main.rs`) belongs to none. A reference from module `a` to module `b` is any path `crate::b…` (also
//! `$crate::b…` and inside `use crate::{b::X, …}` groups) or a `super::…` chain that climbs to the crate root and
//! names `b`, in code (comments and string literals are skipped), counting the file's own depth and the inline
//! `mod name { … }` blocks it sits in. Test-only modules (`#[cfg(test)] mod name { … }`) are skipped: a unit test may
//! build its inputs with a higher module, as an integration test would, without that being a dependency of the code.
//! A name the root re-exports (`pub use b::{X, Y};`) counts as `b`.
//!
//! A hand-written scanner rather than a Rust parser (`syn`): the check needs only paths that start with `crate` or
//! `super`, which a small lexer finds without pulling a parser into the workspace.

use std::collections::{BTreeMap, BTreeSet};

/// One reference from a module to another: where it is written.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Evidence {
    /// The file, relative to `src/`.
    pub file: String,
    /// 1-based line.
    pub line: usize,
}

/// The graph of one crate: for each top-level module, the modules it references and where.
#[derive(Debug, Clone, Default)]
pub struct ModuleGraph {
    edges: BTreeMap<String, BTreeMap<String, Evidence>>,
}

impl ModuleGraph {
    /// The graph of a crate given as its source files (path relative to `src/`, text). The root file is
    /// `lib.rs` or `main.rs`.
    pub fn from_sources<'a>(files: impl IntoIterator<Item = (&'a str, &'a str)>) -> ModuleGraph {
        let files: Vec<(&str, &str)> = files.into_iter().collect();
        let modules: BTreeSet<String> = files
            .iter()
            .filter_map(|(path, _)| top_module(path))
            .collect();
        let root = files
            .iter()
            .find(|(path, _)| matches!(*path, "lib.rs" | "main.rs"));
        let reexports = root
            .map(|(_, text)| root_reexports(&strip(text), &modules))
            .unwrap_or_default();
        let resolve = |name: &str| -> Option<String> {
            if modules.contains(name) {
                Some(name.to_owned())
            } else {
                reexports.get(name).cloned()
            }
        };
        let mut graph = ModuleGraph::default();
        for (path, text) in &files {
            let Some(from) = top_module(path) else {
                continue;
            };
            let depth = file_depth(path);
            for reference in references(&strip(text), depth) {
                let Some(to) = resolve(&reference.name) else {
                    continue;
                };
                if to != from {
                    graph
                        .edges
                        .entry(from.clone())
                        .or_default()
                        .entry(to)
                        .or_insert(Evidence {
                            file: (*path).to_owned(),
                            line: reference.line,
                        });
                }
            }
        }
        graph
    }

    /// The modules `module` references.
    pub fn targets(&self, module: &str) -> Vec<&str> {
        self.edges
            .get(module)
            .map(|t| t.keys().map(String::as_str).collect())
            .unwrap_or_default()
    }

    /// Every cycle, one per strongly connected component of more than one module, as the path `a → b → … → a`
    /// with the file and line of each step.
    pub fn cycles(&self) -> Vec<String> {
        let mut reported = Vec::new();
        let mut seen: BTreeSet<String> = BTreeSet::new();
        for start in self.edges.keys() {
            if seen.contains(start) {
                continue;
            }
            // The shortest way back to `start`, breadth first: the smallest cycle through it.
            let mut previous: BTreeMap<&str, &str> = BTreeMap::new();
            let mut queue = std::collections::VecDeque::from([start.as_str()]);
            let mut closing = None;
            while let Some(at) = queue.pop_front() {
                for next in self.targets(at) {
                    if next == start {
                        closing = Some(at);
                        break;
                    }
                    if !previous.contains_key(next) {
                        previous.insert(next, at);
                        queue.push_back(next);
                    }
                }
                if closing.is_some() {
                    break;
                }
            }
            let Some(last) = closing else {
                continue;
            };
            let mut path = vec![last];
            while let Some(&p) = previous.get(path[path.len() - 1]) {
                path.push(p);
            }
            path.reverse();
            if path[0] != start.as_str() {
                path.insert(0, start.as_str());
            }
            path.push(start.as_str());
            let steps: Vec<String> = path
                .windows(2)
                .map(|w| {
                    let e = &self.edges[w[0]][w[1]];
                    format!("{} → {} ({}:{})", w[0], w[1], e.file, e.line)
                })
                .collect();
            seen.extend(path.iter().map(|m| (*m).to_owned()));
            reported.push(steps.join(", "));
        }
        reported
    }
}

/// The top-level module a file under `src/` belongs to (`None` for the crate root).
fn top_module(path: &str) -> Option<String> {
    let first = path.split('/').next()?;
    if path == "lib.rs" || path == "main.rs" {
        return None;
    }
    Some(first.strip_suffix(".rs").unwrap_or(first).to_owned())
}

/// How many `super::` climb from the file's module to the crate root: 1 for `a.rs` and `a/mod.rs`, 2 for `a/b.rs`.
fn file_depth(path: &str) -> usize {
    let parts: Vec<&str> = path.split('/').collect();
    if parts.last() == Some(&"mod.rs") {
        parts.len() - 1
    } else {
        parts.len()
    }
}

/// `text` with comments removed and string and character literals emptied (newlines kept, so lines still count).
fn strip(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if chars[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c == 'r'
            && (next == Some('"') || next == Some('#'))
            && !chars[..i]
                .last()
                .is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while chars.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if chars.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                match chars.get(j) {
                    None => break,
                    Some('"') if (1..=hashes).all(|h| chars.get(j + h) == Some(&'#')) => {
                        j += 1 + hashes;
                        break;
                    }
                    Some('\n') => out.push('\n'),
                    _ => {}
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    i += 1;
                }
                if chars.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            out.push_str("\"\"");
            i += 1;
        } else if c == '\'' {
            // A character literal ('x', '\n', '\''); a lifetime ('a) is left as it is.
            if next == Some('\\') {
                let mut j = i + 2;
                j += 1;
                while j < chars.len() && chars[j] != '\'' {
                    j += 1;
                }
                out.push_str("' '");
                i = j + 1;
            } else if chars.get(i + 2) == Some(&'\'') {
                out.push_str("' '");
                i += 3;
            } else {
                out.push(c);
                i += 1;
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// A token of the stripped text.
#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    /// `::`
    Path,
    Punct(char),
}

fn tokens(text: &str) -> Vec<(Token, usize)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_alphanumeric() || c == '_' || c == '$' {
            let start = i;
            while i < chars.len()
                && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '$')
            {
                i += 1;
            }
            let word: String = chars[start..i].iter().collect();
            out.push((Token::Ident(word.trim_start_matches('$').to_owned()), line));
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push((Token::Path, line));
            i += 2;
        } else {
            out.push((Token::Punct(c), line));
            i += 1;
        }
    }
    out
}

/// A name a path reaches at the crate root.
#[derive(Debug, Clone, PartialEq)]
struct Reference {
    name: String,
    line: usize,
}

/// The crate-root names the paths of a file (at `depth` below the root) reach.
fn references(text: &str, depth: usize) -> Vec<Reference> {
    let toks = tokens(text);
    let ident = |k: usize| match toks.get(k) {
        Some((Token::Ident(w), _)) => Some(w.as_str()),
        _ => None,
    };
    let is = |k: usize, t: &Token| toks.get(k).is_some_and(|(x, _)| x == t);
    let mut found = Vec::new();
    // Brace depths at which inline `mod name {` blocks opened.
    let mut inline_mods: Vec<usize> = Vec::new();
    let mut braces = 0usize;
    // `#[cfg(test)]` was just seen; the brace depth of the test-only module being skipped.
    let mut test_attribute = false;
    let mut skipping: Option<usize> = None;
    let mut k = 0;
    while k < toks.len() {
        match &toks[k].0 {
            Token::Punct('{') => {
                braces += 1;
                test_attribute = false;
            }
            Token::Punct(';') => test_attribute = false,
            Token::Punct('}') => {
                if inline_mods.last() == Some(&braces) {
                    inline_mods.pop();
                }
                if skipping == Some(braces) {
                    skipping = None;
                }
                braces = braces.saturating_sub(1);
            }
            Token::Punct('#') if is_cfg_test(&toks[k + 1..]) => {
                test_attribute = true;
                k += 7;
                continue;
            }
            Token::Ident(w)
                if w == "mod" && ident(k + 1).is_some() && is(k + 2, &Token::Punct('{')) =>
            {
                inline_mods.push(braces + 1);
                if test_attribute && skipping.is_none() {
                    skipping = Some(braces + 1);
                }
                test_attribute = false;
            }
            Token::Ident(w) if skipping.is_some() && (w == "crate" || w == "super") => {}
            Token::Ident(w)
                if (w == "crate" || w == "super")
                    && is(k + 1, &Token::Path)
                    // Not the tail of a longer path (`a::crate` does not occur; `self::super` is not written).
                    && !(k > 0 && is(k - 1, &Token::Path)) =>
            {
                let mut j = k;
                let at_root = if w == "crate" {
                    j += 2;
                    true
                } else {
                    let mut climbs = 0;
                    while ident(j) == Some("super") && is(j + 1, &Token::Path) {
                        climbs += 1;
                        j += 2;
                    }
                    climbs >= depth + inline_mods.len()
                };
                if at_root {
                    collect_heads(&toks, j, &mut found);
                }
                k = j;
                continue;
            }
            _ => {}
        }
        k += 1;
    }
    found
}

/// Whether the tokens after a `#` are `[cfg(test)]`.
fn is_cfg_test(toks: &[(Token, usize)]) -> bool {
    let want = [
        Token::Punct('['),
        Token::Ident("cfg".into()),
        Token::Punct('('),
        Token::Ident("test".into()),
        Token::Punct(')'),
        Token::Punct(']'),
    ];
    toks.len() >= want.len() && toks.iter().zip(&want).all(|((t, _), w)| t == w)
}

/// The first segment of the path at `toks[j]`, or of every item of a `{ … }` group there.
fn collect_heads(toks: &[(Token, usize)], j: usize, found: &mut Vec<Reference>) {
    match toks.get(j) {
        Some((Token::Ident(name), line)) => found.push(Reference {
            name: name.clone(),
            line: *line,
        }),
        Some((Token::Punct('{'), _)) => {
            let mut depth = 0;
            let mut item_start = true;
            for (t, line) in &toks[j..] {
                match t {
                    Token::Punct('{') => {
                        depth += 1;
                        item_start = depth == 1;
                    }
                    Token::Punct('}') => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    Token::Punct(',') if depth == 1 => item_start = true,
                    Token::Ident(name) if depth == 1 && item_start => {
                        found.push(Reference {
                            name: name.clone(),
                            line: *line,
                        });
                        item_start = false;
                    }
                    _ => {}
                }
            }
        }
        _ => {}
    }
}

/// The names the crate root re-exports from a module (`pub use m::{X, Y as Z};` gives X → m, Z → m).
fn root_reexports(text: &str, modules: &BTreeSet<String>) -> BTreeMap<String, String> {
    let toks = tokens(text);
    let mut map = BTreeMap::new();
    let mut k = 0;
    while k + 2 < toks.len() {
        let is_pub_use = matches!(&toks[k].0, Token::Ident(w) if w == "pub")
            && matches!(&toks[k + 1].0, Token::Ident(w) if w == "use");
        if !is_pub_use {
            k += 1;
            continue;
        }
        let mut j = k + 2;
        if matches!(&toks[j].0, Token::Ident(w) if w == "crate" || w == "self") {
            j += 2;
        }
        let Some((Token::Ident(module), _)) = toks.get(j) else {
            k += 1;
            continue;
        };
        let module = module.clone();
        let end = toks[j..]
            .iter()
            .position(|(t, _)| *t == Token::Punct(';'))
            .map_or(toks.len(), |p| j + p);
        if modules.contains(&module) {
            // The last identifier of each item: the name the root exports (after `as`, the alias).
            let mut last: Option<&str> = None;
            for (t, _) in &toks[j..=end.min(toks.len() - 1)] {
                match t {
                    Token::Ident(w) => last = Some(w),
                    Token::Punct(',' | '}' | ';') => {
                        if let Some(name) = last.take() {
                            map.insert(name.to_owned(), module.clone());
                        }
                    }
                    _ => {}
                }
            }
        }
        k = end + 1;
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_and_strings_hide_paths() {
        let text = "// crate::a::x\nlet s = \"crate::b\"; let r = r#\"crate::c\"#; let c = '\"'; crate::d::f();";
        let found = references(&strip(text), 1);
        let names: Vec<&str> = found.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["d"]);
        assert_eq!(found[0].line, 2);
    }

    #[test]
    fn super_counts_the_file_depth_and_inline_modules() {
        // In `a.rs`, `super::b` is the root's `b`; inside `mod tests { }` it is `a`'s own `b`.
        let text = "use super::b::X;\nmod tests { use super::c; use super::super::d; }";
        let names: Vec<String> = references(&strip(text), 1)
            .into_iter()
            .map(|r| r.name)
            .collect();
        assert_eq!(names, ["b", "d"]);
        // In `a/b.rs`, one `super` stays in `a`.
        assert!(references(&strip("use super::c;"), 2).is_empty());
    }

    #[test]
    fn test_only_modules_are_skipped() {
        let text = "#[cfg(test)]\nuse crate::x;\nmod inner { use crate::y; }\n#[cfg(test)]\nmod tests { use crate::z; }\nuse crate::w;";
        let names: Vec<String> = references(&strip(text), 1)
            .into_iter()
            .map(|r| r.name)
            .collect();
        assert_eq!(names, ["x", "y", "w"]);
    }

    #[test]
    fn groups_and_reexports_resolve_to_modules() {
        let files = [
            (
                "lib.rs",
                "mod a; mod b; mod c;\npub use c::{Thing, Other as Renamed};",
            ),
            ("a.rs", "use crate::{b::X, Renamed};"),
            ("b/mod.rs", "mod inner;"),
            ("b/inner.rs", "fn f() { $crate::Thing; }"),
            ("c.rs", ""),
        ];
        let graph = ModuleGraph::from_sources(files);
        assert_eq!(graph.targets("a"), ["b", "c"]);
        assert_eq!(graph.targets("b"), ["c"]);
        assert!(graph.cycles().is_empty());
    }
}
