//! No two modules of one crate import each other, directly or through others: every crate's top-level modules form
//! a layered graph (see `workspace_tests::module_graph` for what counts as an import). A cycle is reported as the
//! path that closes it, with the file and line of each step.

use std::path::Path;

use workspace_tests::module_graph::ModuleGraph;
use workspace_tests::workspace_root;

/// Every `.rs` file under `src` as (path relative to `src` with `/` separators, text).
fn sources(src: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("source folder is readable") {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let relative = path.strip_prefix(src).expect("under src");
                let name: Vec<String> = relative
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                let text = std::fs::read_to_string(&path).expect("source is UTF-8");
                files.push((name.join("/"), text));
            }
        }
    }
    files.sort();
    files
}

/// The `src` folder of every workspace crate (`crates/*`, `xtask`, `tests`).
fn crate_sources() -> Vec<(String, std::path::PathBuf)> {
    let root = workspace_root();
    let mut crates: Vec<(String, std::path::PathBuf)> = std::fs::read_dir(root.join("crates"))
        .expect("crates folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("src").is_dir())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                p.join("src"),
            )
        })
        .collect();
    crates.push(("xtask".into(), root.join("xtask/src")));
    crates.push(("workspace-tests".into(), root.join("tests/src")));
    crates.sort();
    crates
}

#[test]
fn no_crate_has_an_import_cycle() {
    let mut cycles = Vec::new();
    let mut modules_seen = 0;
    for (name, src) in crate_sources() {
        let files = sources(&src);
        modules_seen += files.len();
        let graph = ModuleGraph::from_sources(files.iter().map(|(p, t)| (p.as_str(), t.as_str())));
        cycles.extend(graph.cycles().into_iter().map(|c| format!("{name}: {c}")));
    }
    assert!(modules_seen > 50, "only {modules_seen} source files found");
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

/// The check sees real imports: agents' objectives use the error module, xtask's commands use the grid.
#[test]
fn the_graph_sees_known_imports() {
    let root = workspace_root();
    let agents = sources(&root.join("crates/agents/src"));
    let graph = ModuleGraph::from_sources(agents.iter().map(|(p, t)| (p.as_str(), t.as_str())));
    assert!(
        graph.targets("objective").contains(&"error"),
        "{:?}",
        graph.targets("objective")
    );
    let xtask = sources(&root.join("xtask/src"));
    let graph = ModuleGraph::from_sources(xtask.iter().map(|(p, t)| (p.as_str(), t.as_str())));
    assert!(
        graph.targets("reproduce").contains(&"grid"),
        "{:?}",
        graph.targets("reproduce")
    );
}

/// A constructed three-module cycle (through a `use` group, a `super::` path and a root re-export) is reported,
/// step by step.
#[test]
fn a_constructed_cycle_is_reported() {
    let files = [
        ("lib.rs", "mod a; mod b; mod c;\npub use c::Shared;"),
        ("a.rs", "use crate::{b::Thing, x};\n"),
        ("b/mod.rs", "mod leaf;\n"),
        ("b/leaf.rs", "fn f() -> super::super::c::Other { todo() }\n"),
        (
            "c.rs",
            "// crate::b is only a comment\n\nfn g() { crate::Shared; super::a::h(); }\n",
        ),
    ];
    let cycles = ModuleGraph::from_sources(files).cycles();
    assert_eq!(
        cycles,
        ["a → b (a.rs:1), b → c (b/leaf.rs:1), c → a (c.rs:3)"],
        "{cycles:?}"
    );
    // Two modules importing each other directly.
    let pair = [
        ("main.rs", ""),
        ("p.rs", "use crate::q::X;"),
        ("q.rs", "use super::p::Y;"),
    ];
    assert_eq!(
        ModuleGraph::from_sources(pair).cycles(),
        ["p → q (p.rs:1), q → p (q.rs:1)"]
    );
}
