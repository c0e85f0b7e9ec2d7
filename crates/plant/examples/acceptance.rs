//! Prints the acceptance report of the standard demonstrations (seed set 0 or the one given).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let set: u32 = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let plant = forcegen_plant::Plant::new(Default::default())?;
    let specs = forcegen_plant::standard_demonstrations();
    let recs = [0, 1, 2]
        .map(|i| plant.demonstrate(&specs[i], forcegen_plant::demo_seed(specs[i].index, set)));
    let [a, b, c] = recs;
    let report = forcegen_plant::acceptance(&[a?, b?, c?], &specs);
    print!("{report}");
    for n in &plant.diagnostics().notes {
        println!("note: {n}");
    }
    Ok(())
}
