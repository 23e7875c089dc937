//! The README's language tour is a valid file: it checks with no diagnostic at all.

#[test]
fn readme_example_checks_clean() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let start = readme
        .find("```\nworld hopper")
        .expect("the tour's code block")
        + 4;
    let end = start + readme[start..].find("```").expect("the block ends");
    let checked = egc::check::check_source(&readme[start..end]);
    let codes: Vec<_> = checked.diagnostics.iter().map(|d| d.code).collect();
    assert!(codes.is_empty(), "the README example reports {codes:?}");
    assert!(checked.program.is_some());
}
