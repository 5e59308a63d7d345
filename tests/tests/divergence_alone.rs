//! `divergence` is meant to be depended on alone (no MuJoCo, no networks), and `runs` (the run-folder contract) is
//! meant to be read without `agents`, `nn` or MuJoCo: their normal dependencies include no other workspace crate
//! (`runs` none but `durable`, the one atomic write, which depends on nothing).

use workspace_tests::workspace_dependencies;

#[test]
fn divergence_depends_on_no_other_workspace_crate() {
    assert_eq!(workspace_dependencies("divergence"), Vec::<String>::new());
}

#[test]
fn runs_depends_on_no_other_workspace_crate_but_the_atomic_write() {
    assert_eq!(workspace_dependencies("runs"), ["durable"]);
    assert_eq!(workspace_dependencies("durable"), Vec::<String>::new());
}

/// The helper sees a workspace dependency where there is one (`agents` depends on `runs`), so the two tests above can
/// fail.
#[test]
fn a_workspace_dependency_is_seen() {
    assert!(workspace_dependencies("agents").contains(&"runs".to_owned()));
}
