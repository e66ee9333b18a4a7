//! The unit catalogue: definitions, display-unit conversions, and the
//! errors a configuration gets for units it cannot use.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::units::{definitions, known, lookup, BaseUnitSpec, Use};

fn one<'a>(
    key: &str,
    unit: Option<&'a str>,
    display: Option<&'a str>,
    base: Option<&'a BaseUnitSpec>,
) -> Use<'a> {
    Use {
        key: key.to_string(),
        unit,
        display_unit: display,
        base_unit: base,
    }
}

#[test]
fn catalogue_units_are_si_with_exact_conversions() {
    let ms = lookup("m/s").unwrap();
    assert_eq!(ms.exponents, [0, 1, -1, 0, 0, 0, 0, 0]);
    assert_eq!((ms.factor, ms.offset), (1.0, 0.0));
    assert_eq!(lookup("N").unwrap().exponents, [1, 1, -2, 0, 0, 0, 0, 0]);
    assert_eq!(lookup("kt").unwrap().factor, 1852.0 / 3600.0);
    assert_eq!(lookup("ft").unwrap().factor, 0.3048);
    assert_eq!(lookup("1").unwrap().exponents, [0; 8]);
    assert!(lookup("furlong").is_none());
    for name in known() {
        let b = lookup(name).unwrap();
        assert!(
            b.factor.is_finite() && b.factor > 0.0 && b.offset.is_finite(),
            "{name}"
        );
    }
}

#[test]
fn each_unit_once_with_its_display_units() {
    let units = definitions(
        "f.toml",
        [
            one("a[0]", Some("rad"), Some("deg"), None),
            one("a[1]", Some("m/s"), None, None),
            one("a[2]", Some("rad"), Some("deg"), None),
            one("a[3]", Some("m/s"), Some("kt"), None),
            one("a[4]", None, None, None),
            one("a[5]", Some("K"), Some("degC"), None),
        ],
    )
    .unwrap();
    let names: Vec<&str> = units.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, ["rad", "m/s", "K"]);
    let deg = &units[0].display_units[0];
    assert_eq!(
        (deg.name.as_str(), deg.factor, deg.offset),
        ("deg", 180.0 / std::f64::consts::PI, 0.0)
    );
    // display = factor * value + offset: 1 m/s is 3600/1852 kt.
    assert!((units[1].display_units[0].factor - 3600.0 / 1852.0).abs() < 1e-15);
    // 300 K is 26.85 degC.
    let c = &units[2].display_units[0];
    assert!((c.factor * 300.0 + c.offset - 26.85).abs() < 1e-12);
    assert!(units.iter().all(|u| u.base_unit.is_some()));
}

#[test]
fn a_config_defines_what_the_catalogue_lacks_but_never_redefines() {
    let slug = BaseUnitSpec {
        kg: 1,
        factor: Some(14.593903),
        ..BaseUnitSpec::default()
    };
    let u = definitions(
        "f.toml",
        [one("m[0]", Some("slug"), Some("kg"), Some(&slug))],
    )
    .unwrap();
    assert_eq!(
        u[0].base_unit.as_ref().unwrap().exponents,
        [1, 0, 0, 0, 0, 0, 0, 0]
    );
    assert_eq!(u[0].display_units[0].factor, 14.593903);
    // The catalogue's own definition spelled out is fine; another is not.
    let same = BaseUnitSpec {
        m: 1,
        s: -1,
        ..BaseUnitSpec::default()
    };
    assert!(definitions("f.toml", [one("x[0]", Some("m/s"), None, Some(&same))]).is_ok());
    let other = BaseUnitSpec {
        m: 1,
        ..BaseUnitSpec::default()
    };
    assert_eq!(
        definitions("f.toml", [one("x[0]", Some("m/s"), None, Some(&other))])
            .unwrap_err()
            .to_string(),
        "f.toml: x[0].base_unit: 'm/s' is a known unit (m=1, s=-1) and cannot be redefined as m=1"
    );
    // One name, two definitions in one config.
    let twice = BaseUnitSpec {
        kg: 1,
        factor: Some(2.0),
        ..BaseUnitSpec::default()
    };
    assert_eq!(
        definitions("f.toml", [one("a[0]", Some("slug"), None, Some(&slug)), one("a[1]", Some("slug"), None, Some(&twice))])
            .unwrap_err()
            .to_string(),
        "f.toml: a[1].base_unit: 'slug' is defined as kg=1, factor=2 here but as kg=1, factor=14.593903 at a[0]"
    );
    // A later use without a definition of its own takes the earlier one.
    let u = definitions(
        "f.toml",
        [
            one("a[0]", Some("slug"), None, Some(&slug)),
            one("a[1]", Some("slug"), None, None),
        ],
    )
    .unwrap();
    assert_eq!(u.len(), 1);
}

#[test]
fn unusable_units_name_the_key_and_what_would_be_accepted() {
    let e = definitions(
        "ADC.fmu:resources/config.toml",
        [one("channels[2]", Some("furlong"), None, None)],
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        format!(
            "ADC.fmu:resources/config.toml: channels[2].unit: 'furlong' is not a known unit (known: {}); give its base_unit (SI exponents kg, m, s, A, K, mol, cd, rad, and factor, offset) to define it",
            known().join(", ")
        )
    );
    assert!(e.contains("m/s, km/h, ft/s, kt"));
    assert_eq!(
        definitions("f.toml", [one("q[0]", Some("m"), Some("deg"), None)]).unwrap_err().to_string(),
        "f.toml: q[0].display_unit: 'deg' is not a known unit of the dimension of 'm' (known: km, ft, nmi)"
    );
    assert_eq!(
        definitions("f.toml", [one("q[0]", None, Some("deg"), None)])
            .unwrap_err()
            .to_string(),
        "f.toml: q[0].display_unit: a display unit needs a unit"
    );
    let zero = BaseUnitSpec {
        factor: Some(0.0),
        ..BaseUnitSpec::default()
    };
    assert_eq!(
        definitions("f.toml", [one("q[0]", Some("thing"), None, Some(&zero))])
            .unwrap_err()
            .to_string(),
        "f.toml: q[0].base_unit: factor must be finite and non-zero and offset finite, got 0 and 0"
    );
}
