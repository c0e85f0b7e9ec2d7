//! Plant families: every preset checks, round-trips through serde and records accepted
//! demonstrations; the default preset is today's plant bit for bit.

use forcegen_plant::{
    DemonstratorParams, DepthCoupling, Medium, PRESETS, Plant, PlantConfig, PlantParams,
    Plasticine, PlasticineParams, RateLaw, Recording, acceptance, demo_seed,
    standard_demonstrations,
};

#[test]
fn every_preset_checks_and_round_trips_through_serde() {
    let presets = PlantConfig::presets();
    assert_eq!(presets.len(), PRESETS.len());
    for c in &presets {
        c.check().unwrap_or_else(|e| panic!("preset {}: {e}", c.name));
        let json = serde_json::to_string(c).unwrap();
        let back: PlantConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(&back, c, "preset {}", c.name);
    }
    let names: std::collections::BTreeSet<_> = presets.iter().map(|c| c.name.clone()).collect();
    assert_eq!(names.len(), presets.len(), "preset names are unique");
}

#[test]
fn the_default_preset_is_todays_plant_bit_for_bit() {
    let c = PlantConfig::preset("default").unwrap();
    assert_eq!(c, PlantConfig::default());
    assert_eq!(c.plant_params(), PlantParams::default());
    assert_eq!(c.demonstrator, DemonstratorParams::default());
    // Today's parameters serialize as they did: the new fields are absent when unused.
    let json = serde_json::to_string(&PlantParams::default().medium).unwrap();
    assert!(!json.contains("cutting_law") && !json.contains("depth_coupling"), "{json}");
    let (today, preset) = (Plant::new(PlantParams::default()).unwrap(), c.plant().unwrap());
    let spec = &standard_demonstrations()[1];
    let a = today.demonstrate(spec, demo_seed(spec.index, 0)).unwrap();
    let b = preset.demonstrate_with(spec, &c.demonstrator, demo_seed(spec.index, 0), false);
    assert_eq!(a, b.unwrap());
}

#[test]
fn every_presets_demonstrations_pass_the_acceptance_checks() {
    for c in PlantConfig::presets() {
        let plant = c.plant().unwrap();
        let specs = standard_demonstrations();
        let recs: Vec<Recording> = specs
            .iter()
            .map(|s| plant.demonstrate_with(s, &c.demonstrator, demo_seed(s.index, 0), false))
            .collect::<Result<_, _>>()
            .unwrap();
        let report = acceptance(&recs.try_into().unwrap(), &specs);
        assert!(report.passed(), "preset {}:\n{report}", c.name);
    }
}

#[test]
fn a_rate_law_keeps_todays_force_at_its_match_speed_and_changes_it_elsewhere() {
    // v_ε tiny, so |v|ε is |v| to rounding and the match is exact (the medium alone: such a
    // creep slope would make the device's loop unstable).
    let sharp = PlasticineParams { v_eps: 1e-9, ..Default::default() };
    let changed = PlasticineParams { cutting_law: Some(RateLaw::cutting(2.0)), ..sharp.clone() };
    let (today, changed) = (Plasticine::new(sharp).unwrap(), Plasticine::new(changed).unwrap());
    let (x, at_match) = ([10.5e-3, 30e-3], [0.0, 20e-3]);
    let (f0, f1) = (today.force(x, at_match), changed.force(x, at_match));
    assert!((f0[1] - f1[1]).abs() < 1e-9 * f0[1].abs(), "{f0:?} {f1:?}");
    // At a quarter of the match speed, force ∝ v^(1/2) gives half; v^(1/7) gives 0.82.
    let slow = [0.0, 5e-3];
    let ratio = changed.force(x, slow)[1] / f1[1];
    assert!((ratio - 0.5).abs() < 1e-6, "{ratio}");
    let ratio_today = today.force(x, slow)[1] / f0[1];
    assert!((ratio_today - 0.25f64.powf(1.0 / 7.0)).abs() < 1e-6, "{ratio_today}");
    // The bearing law is untouched by the cutting law.
    let plunge = ([8e-3, 0.0], [10e-3, 0.0]);
    assert_eq!(today.force(plunge.0, plunge.1)[0], changed.force(plunge.0, plunge.1)[0]);
}

#[test]
fn a_depth_coupling_keeps_todays_force_at_its_depth_and_scales_its_slope() {
    let today = Plasticine::new(PlasticineParams::default()).unwrap();
    let coupled =
        PlasticineParams { depth_coupling: Some(DepthCoupling::gain(0.5)), ..Default::default() };
    let coupled = Plasticine::new(coupled).unwrap();
    let v = [0.0, 20e-3];
    let f = |m: &Plasticine, d: f64| m.force([d, 30e-3], v)[1];
    // At 10.5 mm only the contact gate (d/(d + δ), 0.995) separates the two.
    let r = f(&coupled, 10.5e-3) / f(&today, 10.5e-3);
    assert!((r - 1.0).abs() < 6e-3, "{r}");
    let slope = |m: &Plasticine| (f(m, 10.5e-3 + 1e-6) - f(m, 10.5e-3 - 1e-6)) / 2e-6;
    let ratio = slope(&coupled) / slope(&today);
    assert!((ratio - 0.5).abs() < 0.01, "{ratio}");
    // Out of contact it is as small as today's.
    assert!(f(&coupled, -1e-3).abs() < 1e-6);
}
