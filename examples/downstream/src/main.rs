use forcegen::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let opts = ReadOptions::default(); // derivatives recomputed from positions
    let demos = ["fixtures/demo1.csv", "fixtures/demo2.csv", "fixtures/demo3.csv"]
        .iter()
        .map(|p| read_demonstration(p.as_ref(), &opts))
        .collect::<Result<Vec<_>, _>>()?;

    // Align onto demonstration 3's timeline, then fit GWDL (Section 4.1).
    let params = PolicyParams::new(Method::Gwdl).reference(Reference::Index(2)).check()?;
    let policy = params.fit(&demos)?.policy;

    // A new motion: here demonstration 2's positions.
    let desired = read_trajectory("fixtures/demo2.csv".as_ref(), &opts)?;
    let profile = policy.force_profile(&desired)?;
    println!("first forces: n {:.3} N, p {:.3} N", profile.force[0][0], profile.force[1][0]);
    policy.save("gwdl.fgp".as_ref())?;
    Ok(())
}
