//! The parameter tables (`learner_params!`): keys, `set`, the one check per parameter, the
//! help text, and the stored layout that model files depend on.

use forcegen_regress::{
    Centres, Error, FitOrder, LwprKey, LwprParams, LwprValidParams, LwrKey, LwrParams,
    LwrValidParams, ParamGuard, ParamTable, ParamValue, RfwrKey, RfwrParams, RfwrValidParams,
};

#[test]
fn keys_are_the_key_enums_and_parse_back() {
    let names = |all: &[&'static str]| all.to_vec();
    assert_eq!(names(LwprParams::KEYS), LwprKey::ALL.iter().map(|k| k.name()).collect::<Vec<_>>());
    assert_eq!(names(RfwrParams::KEYS), RfwrKey::ALL.iter().map(|k| k.name()).collect::<Vec<_>>());
    assert_eq!(LwrParams::KEYS, &["fields", "bandwidth", "ridge"]);
    for k in LwprKey::ALL {
        assert_eq!(k.name().parse::<LwprKey>().unwrap(), *k);
    }
    let e = "epochs".parse::<LwprKey>().unwrap_err();
    assert!(
        matches!(&e, Error::InvalidParameter { name: "key", value, .. } if value == "epochs"),
        "{e}"
    );
    assert!(e.to_string().contains("unknown LWPR parameter; expected one of init_d,"), "{e}");
}

#[test]
fn lwr_is_set_by_key_and_checked_once() {
    let mut p = LwrParams::default();
    p.set("fields", "12").unwrap();
    p.set("bandwidth", "0.25").unwrap();
    p.set_key(LwrKey::ridge, "0.01").unwrap();
    let c = p.clone().check().unwrap();
    assert_eq!((c.fields(), c.bandwidth(), c.ridge()), (12, 0.25, 0.01));
    let e = p.set("bandwidth", "wide").unwrap_err();
    assert_eq!(e.to_string(), "invalid parameter `bandwidth` = wide: not a number");
    p.set("bandwidth", "-1").unwrap();
    let e = p.check_key(LwrKey::bandwidth).unwrap_err();
    assert_eq!(e.to_string(), "invalid parameter `bandwidth` = -1: must be finite and > 0");
    assert!(p.check_key(LwrKey::fields).is_ok(), "one key alone");
    // Explicit centres say how many fields there are: `fields` is not checked then.
    let explicit =
        LwrParams::default().fields(0).centres(Centres::Explicit { raw: vec![vec![1.0]] });
    assert!(explicit.check().is_ok());
    assert!(LwrParams::default().fields(0).check().is_err());
}

#[test]
fn a_domain_reading_another_parameter_checks_against_its_value() {
    let e = RfwrParams::default().w_gen(0.5).w_prune(0.4).check().unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter `w_prune` = 0.4: must be finite and > w_gen = 0.5"
    );
    assert!(LwprParams::default().w_gen(0.3).w_prune(0.4).check().is_ok());
    let e = LwprParams::default().cutoff(1.0).check().unwrap_err();
    assert_eq!(e.to_string(), "invalid parameter `cutoff` = 1: must lie in [0, 1)");
    let e = LwprParams::default().norm_in(vec![1.0, -2.0]).check().unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter `norm_in` = -2: every entry must be finite and > 0"
    );
}

#[test]
fn help_lists_every_key_once_with_its_domain_and_default() {
    for (help, keys) in [
        (LwprParams::help(), LwprParams::KEYS),
        (RfwrParams::help(), RfwrParams::KEYS),
        (LwrParams::help(), LwrParams::KEYS),
    ] {
        assert_eq!(help.lines().count(), keys.len(), "{help}");
        for (line, key) in help.lines().zip(keys) {
            assert_eq!(line.split_whitespace().next(), Some(*key), "{line}");
        }
    }
    let help = LwprParams::help();
    let cutoff = help.lines().find(|l| l.trim_start().starts_with("cutoff")).unwrap();
    assert!(cutoff.ends_with("([0, 1); default 0.001)"), "{cutoff}");
    let fields = help.lines().find(|l| l.trim_start().starts_with("max_fields")).unwrap();
    assert!(fields.ends_with("(1 to 10000; default 10000)"), "{fields}");
    assert!(LwrParams::help().contains("(> 0; default 1)"), "{}", LwrParams::help());
}

/// The stored form is the fields in the table's order, as before the tables: a model file
/// of the current format written before them loads, and one written now is the same bytes.
#[test]
fn the_stored_layout_is_the_fields_in_order() {
    let lwpr: LwprValidParams = LwprParams::default().norm_in(vec![2.0]).check().unwrap();
    let order = FitOrder::Shuffled { seed: 0, stream: 0 };
    let want = postcard::to_allocvec(&(
        (25.0f64, 50.0f64, 0.1f64, 1.0f64, 1e-6f64, true, true, false, 250.0f64),
        (0.999f64, 0.99999f64, 0.9999f64, 1e-10f64, 0.5f64, vec![2.0f64], 0.001f64),
        (10_000usize, 10usize, order),
    ))
    .unwrap();
    assert_eq!(postcard::to_allocvec(&lwpr).unwrap(), want);
    assert_eq!(postcard::from_bytes::<LwprValidParams>(&want).unwrap(), lwpr);

    // RFWR's format 2: the metric's `update_d`, `init_alpha` and `penalty` after `init_d`.
    let rfwr: RfwrValidParams = RfwrParams::default().check().unwrap();
    let want = postcard::to_allocvec(&(
        (25.0f64, true, 50.0f64, 1e-6f64),
        (0.1f64, 1.0f64, 1e4f64, 0.999f64, 0.99999f64, 0.9999f64),
        (Vec::<f64>::new(), 0.001f64, 10_000usize, 10usize, order),
    ))
    .unwrap();
    assert_eq!(postcard::to_allocvec(&rfwr).unwrap(), want);

    let lwr: LwrValidParams = LwrParams::default().check().unwrap();
    let want =
        postcard::to_allocvec(&(30usize, 1.0f64, 1e-6f64, Centres::default(), false)).unwrap();
    assert_eq!(postcard::to_allocvec(&lwr).unwrap(), want);
    let json = serde_json::to_string(&lwr).unwrap();
    assert_eq!(
        json,
        r#"{"fields":30,"bandwidth":1.0,"ridge":1e-6,"centres":{"KMeansPlusPlus":{"seed":0}},"odd":false}"#
    );

    // A stored value is checked on the way in.
    let bad = postcard::to_allocvec(&(0usize, 1.0f64, 1e-6f64, Centres::default(), false)).unwrap();
    assert!(postcard::from_bytes::<LwrValidParams>(&bad).is_err());
    let reason = forcegen_regress::take_refusal().unwrap();
    assert!(reason.contains("`fields` = 0"), "{reason}");
}

#[test]
fn specs_are_the_table_rows_with_their_defaults_and_set_value_fills_them() {
    let specs = LwprParams::specs();
    let names: Vec<_> = specs.iter().filter(|s| s.keyed).map(|s| s.name).collect();
    assert_eq!(names, LwprParams::KEYS, "keyed rows are the keys, in order");
    let defaults = LwprParams::default().check().unwrap();
    let by = |n: &str| specs.iter().find(|s| s.name == n).unwrap().clone();
    assert_eq!(by("init_d").default, ParamValue::Real(defaults.init_d()));
    assert_eq!(by("w_prune").domain, "> w_gen");
    assert_eq!(by("epochs").range, Some((1, 100_000)));
    assert!(!by("epochs").keyed && by("epochs").doc.starts_with("Passes over the training rows"));
    assert_eq!(by("norm_in").default, ParamValue::Reals(Vec::new()));
    assert_eq!(by("order").default, ParamValue::Order(defaults.order()));
    assert_eq!(by("cutoff").range, None);
    let lwr = LwrParams::specs();
    assert_eq!(
        lwr.iter().map(|s| s.name).collect::<Vec<_>>(),
        ["fields", "bandwidth", "ridge", "centres", "odd"]
    );
    assert_eq!(lwr[0].range, Some((1, 10_000)));
    assert_eq!(lwr[3].default, ParamValue::Centres(Centres::KMeansPlusPlus { seed: 0 }));

    // Every row is set by value as by its builder setter; the domain is checked by `check`.
    let mut p = RfwrParams::default();
    p.set_value("init_p", ParamValue::Real(2.0)).unwrap();
    p.set_value("epochs", ParamValue::Count(3)).unwrap();
    p.set_value("order", ParamValue::Order(FitOrder::File)).unwrap();
    assert_eq!(p, RfwrParams::default().init_p(2.0).epochs(3).order(FitOrder::File));
    p.set_value("w_gen", ParamValue::Real(1.5)).unwrap();
    let e = p.check().unwrap_err();
    assert_eq!(e.to_string(), "invalid parameter `w_gen` = 1.5: must lie in (0, 1)");
    let mut p = RfwrParams::default();
    let e = p.set_value("epochs", ParamValue::Real(3.0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidParameter { name: "epochs", .. }), "{e}");
    let e = p.set_value("diag_only", ParamValue::Flag(true)).unwrap_err();
    assert!(e.to_string().contains("unknown RFWR parameter; expected one of init_d,"), "{e}");
    assert_eq!(p, RfwrParams::default(), "a refused value changes nothing");
}
