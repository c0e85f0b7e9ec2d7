//! The committed `fixtures/` are exactly what the plant generates today.

#[test]
fn committed_fixtures_are_up_to_date() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    for (name, text) in forcegen_plant::fixture_files().unwrap() {
        let committed = std::fs::read(dir.join(&name))
            .unwrap_or_else(|e| panic!("fixtures/{name}: {e}; run `cargo xtask fixtures`"));
        assert!(
            committed == text.as_bytes(),
            "fixtures/{name} differs from a fresh generation; run `cargo xtask fixtures`"
        );
    }
}
