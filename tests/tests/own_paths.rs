//! A user's clone holds only the repository: no tracked file may cite a file outside it. Facts the project uses are
//! stated in its own docs (`docs/PROTOCOLS.md`, `docs/ERRATA.md`, `docs/GYMNASIUM-V4.md`) and cited by relative path
//! and section; this test fails on any tracked text file that names the development machine's root folder, the
//! sibling folder of reference notes beside the checkout, or those notes' own file names.
//!
//! The patterns are assembled from pieces at run time, so that this file itself holds none of them and is scanned
//! like every other.

use std::path::{Path, PathBuf};
use std::process::Command;

use workspace_tests::workspace_root;

/// What a citation of a file outside the repository looks like, in pieces (see the module docs). Case-sensitive:
/// the project's own `docs/PROTOCOLS.md` and `docs/ERRATA.md` are upper case, the outside notes were lower case.
const FORBIDDEN_PARTS: [&[&str]; 6] = [
    &["/wo", "rk/"],
    &["../", "shared"],
    &["shared/", "docs/"],
    &["gym-v4", "-spec"],
    &["protocols", ".md"],
    &["errata", ".md"],
];

/// The forbidden patterns, assembled.
fn forbidden() -> Vec<String> {
    FORBIDDEN_PARTS.iter().map(|parts| parts.concat()).collect()
}

/// The repository's tracked files (`git ls-files`), relative to the root; or, where git or its metadata is missing
/// (an unpacked source archive), every file under the root except build output and run results.
fn tracked_files(root: &Path) -> Vec<PathBuf> {
    let listed = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output();
    match listed {
        Ok(out) if out.status.success() => out
            .stdout
            .split(|&b| b == 0)
            .filter(|name| !name.is_empty())
            .map(|name| PathBuf::from(String::from_utf8_lossy(name).into_owned()))
            .collect(),
        _ => {
            let mut files = Vec::new();
            walk(root, Path::new(""), &mut files);
            files
        }
    }
}

fn walk(root: &Path, relative: &Path, files: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(root.join(relative)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let path = relative.join(&name);
        let skipped = name == ".git" || (name == "results" && relative.as_os_str().is_empty());
        let is_target = name.to_string_lossy().starts_with("target");
        match entry.file_type() {
            Ok(t) if t.is_dir() && !skipped && !is_target => walk(root, &path, files),
            Ok(t) if t.is_file() => files.push(path),
            _ => {}
        }
    }
}

#[test]
fn no_tracked_file_cites_a_path_outside_the_repository() {
    let root = workspace_root();
    let files = tracked_files(&root);
    // The repository has over a thousand tracked files; a listing this short means the scan saw the wrong folder.
    assert!(
        files.len() > 100,
        "only {} files found under {}",
        files.len(),
        root.display()
    );
    let forbidden = forbidden();
    let mut offences = Vec::new();
    for file in &files {
        let Ok(bytes) = std::fs::read(root.join(file)) else {
            continue; // listed by git but deleted in the work tree
        };
        // Binary files (figures, checkpoints) hold no citations; a NUL byte or invalid UTF-8 marks them.
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        if text.contains('\0') {
            continue;
        }
        for (number, line) in text.lines().enumerate() {
            if let Some(pattern) = forbidden.iter().find(|p| line.contains(p.as_str())) {
                offences.push(format!(
                    "{}:{}: `{pattern}` in: {}",
                    file.display(),
                    number + 1,
                    line.trim()
                ));
            }
        }
    }
    assert!(
        offences.is_empty(),
        "cite the project's own docs by relative path instead (docs/PROTOCOLS.md, docs/ERRATA.md, \
         docs/GYMNASIUM-V4.md):\n{}",
        offences.join("\n")
    );
}

/// The scan itself: a line with a forbidden citation is found, a relative citation of the project's docs is not.
#[test]
fn the_patterns_tell_an_outside_citation_from_an_own_one() {
    let forbidden = forbidden();
    let [root, notes, docs, spec, protocols, errata] = forbidden.as_slice() else {
        unreachable!("six patterns")
    };
    let outside = [
        format!("see {root}{docs}{protocols}"),
        format!("(`{notes}/docs/{spec}.md`)"),
        format!("{errata} §3"),
    ];
    let own = [
        "see docs/PROTOCOLS.md §1.2",
        "(docs/GYMNASIUM-V4.md §3.3)",
        "docs/ERRATA.md §3",
    ];
    for line in &outside {
        assert!(
            forbidden.iter().any(|p| line.contains(p.as_str())),
            "{line}"
        );
    }
    for line in own {
        assert!(
            !forbidden.iter().any(|p| line.contains(p.as_str())),
            "{line}"
        );
    }
}
