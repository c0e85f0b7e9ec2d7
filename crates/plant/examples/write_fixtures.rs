//! Writes `fixtures/` (the same files as `cargo xtask fixtures`) from this crate alone.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    std::fs::create_dir_all(&dir)?;
    for (name, text) in forcegen_plant::fixture_files()? {
        motion::write_atomic(&dir.join(&name), text.as_bytes())?;
        println!("wrote fixtures/{name}");
    }
    Ok(())
}
