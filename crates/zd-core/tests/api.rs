//! What a user of the crate meets first: names, messages, parsing.

use zd_core::{
    catalogue, CoreError, Derivative, Formula, LimitPolicy, StabilityPolicy, UnknownName,
};

#[test]
fn parsed_formulas_take_their_catalogue_names() {
    let zd3 = Formula::parse("8/18, 1/18, -6/18, -5/18, 2/18").unwrap();
    assert_eq!(zd3.name(), "lzlm-2018");
    assert_eq!(zd3, catalogue("ZD-III").unwrap());
    assert!(zd3.reference().contains("IEEE"));
    let euler = Formula::from_integers(&[1, -1], 1).unwrap();
    assert_eq!(euler.name(), "euler");
    let other = Formula::parse("3/2, -2, 1/2").unwrap();
    assert_eq!(other.name(), "user");
}

#[test]
fn a_formula_takes_any_short_name_and_refuses_a_long_one() {
    let run_time = String::from("ours-") + &7.to_string();
    let f = catalogue("ZD-II").unwrap().with_name(&run_time).unwrap();
    assert_eq!(f.name(), "ours-7");
    assert_eq!(f.to_string(), "ours-7 (1, -3/2, 1, -1/2)");
    let long = "x".repeat(zd_core::MAX_NAME_LEN + 1);
    assert_eq!(
        f.with_name(&long).unwrap_err().to_string(),
        "a formula name has 1 to 32 bytes, got 33"
    );
}

#[test]
fn a_word_for_a_coefficient_is_named_as_such() {
    let e = Formula::parse("one, -1").unwrap_err();
    assert_eq!(
        e.to_string(),
        "coefficient a_0 is not a number: unexpected character (use integers, decimals or a/b)"
    );
    assert_eq!(
        Formula::parse("1e, -1").unwrap_err().to_string(),
        "coefficient a_0 is not a number: malformed exponent"
    );
}

#[test]
fn a_formula_without_a_stable_gain_says_so() {
    // 0-unstable: a parasitic root outside the unit circle at every gain.
    let bad = Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
    let a = bad.analyze().unwrap();
    assert!(a.gain_range().is_none());
    let e = a.check_gain(0.1).unwrap_err();
    assert!(matches!(e, CoreError::NoStableGain { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "formula user has no stable gain: no h > 0 keeps its roots inside the unit circle (h = 0.1 asked for)"
    );
    let zd3 = catalogue("ZD-III").unwrap().analyze().unwrap();
    assert!(zd3.check_gain(0.5).unwrap_err().to_string().starts_with(
        "gain h = 0.5 is outside the stable range (0, 0.280776) of formula lzlm-2018"
    ));
}

#[test]
fn choices_parse_ignoring_case_and_list_the_valid_names() {
    assert_eq!("Known".parse::<Derivative>(), Ok(Derivative::Known));
    assert_eq!("UNKNOWN".parse::<Derivative>(), Ok(Derivative::Estimated));
    assert_eq!(
        " estimated ".parse::<Derivative>(),
        Ok(Derivative::Estimated)
    );
    assert_eq!("Clamp".parse::<LimitPolicy>(), Ok(LimitPolicy::Clamp));
    let e: UnknownName = "clip".parse::<LimitPolicy>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown limit policy \"clip\": expected one of ignore, clamp, error"
    );
    for d in [Derivative::Known, Derivative::Estimated] {
        assert_eq!(d.to_string().parse::<Derivative>(), Ok(d));
    }
    for p in [LimitPolicy::Ignore, LimitPolicy::Clamp, LimitPolicy::Error] {
        assert_eq!(p.to_string().parse::<LimitPolicy>(), Ok(p));
    }
    assert_eq!(
        StabilityPolicy::default(),
        StabilityPolicy::RequireZeroStable
    );
}

#[test]
fn solver_settings_build_from_the_default() {
    use zd_core::{Damping, SolverConfig};
    let c = SolverConfig::default()
        .with_tau(0.01)
        .with_h(0.2)
        .with_derivative(Derivative::Estimated)
        .with_damping(Damping::NONE);
    assert_eq!(
        (c.tau, c.h, c.derivative),
        (0.01, 0.2, Derivative::Estimated)
    );
    assert_eq!(c.damping, Damping::NONE);
    assert_eq!(SolverConfig::default(), SolverConfig::new(1e-3, 0.1));
}
