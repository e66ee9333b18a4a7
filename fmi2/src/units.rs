//! The one unit catalogue of every FMU we generate.
//!
//! FMI 2.0 lets each FMU define its units (`<Unit name>` with a `BaseUnit`
//! of SI exponents, factor and offset), and masters such as OMSimulator
//! compare those definitions on every connection: `m/s` with a BaseUnit in
//! one FMU and without one in another is a unit mismatch. So a unit name in
//! any configuration gets its definition from this table, and only from
//! here; a configuration may define a unit the table lacks by spelling out
//! its `base_unit`, but never redefine a known one.
//!
//! Display units are catalogue units of the same dimension; their FMI
//! factor and offset follow from the two definitions
//! (`display = factor * value + offset`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::config::ConfigError;
use crate::description::{BaseUnit, DisplayUnit, Unit};

const PI: f64 = std::f64::consts::PI;

/// The catalogue: name, exponents of kg, m, s, A, K, mol, cd, rad, and the
/// factor and offset to the SI base (`base = factor * value + offset`).
const CATALOGUE: &[(&str, [i32; 8], f64, f64)] = &[
    ("1", [0, 0, 0, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("%", [0, 0, 0, 0, 0, 0, 0, 0], 0.01, 0.0),
    ("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("ms", [0, 0, 1, 0, 0, 0, 0, 0], 1e-3, 0.0),
    ("min", [0, 0, 1, 0, 0, 0, 0, 0], 60.0, 0.0),
    ("h", [0, 0, 1, 0, 0, 0, 0, 0], 3600.0, 0.0),
    ("Hz", [0, 0, -1, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("1/s", [0, 0, -1, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("m", [0, 1, 0, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("km", [0, 1, 0, 0, 0, 0, 0, 0], 1e3, 0.0),
    ("ft", [0, 1, 0, 0, 0, 0, 0, 0], 0.3048, 0.0),
    ("nmi", [0, 1, 0, 0, 0, 0, 0, 0], 1852.0, 0.0),
    ("m/s", [0, 1, -1, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("km/h", [0, 1, -1, 0, 0, 0, 0, 0], 1.0 / 3.6, 0.0),
    ("ft/s", [0, 1, -1, 0, 0, 0, 0, 0], 0.3048, 0.0),
    ("kt", [0, 1, -1, 0, 0, 0, 0, 0], 1852.0 / 3600.0, 0.0),
    ("m/s2", [0, 1, -2, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("ft/s2", [0, 1, -2, 0, 0, 0, 0, 0], 0.3048, 0.0),
    ("rad", [0, 0, 0, 0, 0, 0, 0, 1], 1.0, 0.0),
    ("deg", [0, 0, 0, 0, 0, 0, 0, 1], PI / 180.0, 0.0),
    ("rad/s", [0, 0, -1, 0, 0, 0, 0, 1], 1.0, 0.0),
    ("deg/s", [0, 0, -1, 0, 0, 0, 0, 1], PI / 180.0, 0.0),
    ("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1], 1.0, 0.0),
    ("deg/s2", [0, 0, -2, 0, 0, 0, 0, 1], PI / 180.0, 0.0),
    ("kg", [1, 0, 0, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("lb", [1, 0, 0, 0, 0, 0, 0, 0], 0.45359237, 0.0),
    ("N", [1, 1, -2, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("kN", [1, 1, -2, 0, 0, 0, 0, 0], 1e3, 0.0),
    ("lbf", [1, 1, -2, 0, 0, 0, 0, 0], 4.4482216152605, 0.0),
    ("N.m", [1, 2, -2, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("Pa", [1, -1, -2, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("kPa", [1, -1, -2, 0, 0, 0, 0, 0], 1e3, 0.0),
    ("kg/m3", [1, -3, 0, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("W", [1, 2, -3, 0, 0, 0, 0, 0], 1.0, 0.0),
    ("A", [0, 0, 0, 1, 0, 0, 0, 0], 1.0, 0.0),
    ("V", [1, 2, -3, -1, 0, 0, 0, 0], 1.0, 0.0),
    ("K", [0, 0, 0, 0, 1, 0, 0, 0], 1.0, 0.0),
    ("degC", [0, 0, 0, 0, 1, 0, 0, 0], 1.0, 273.15),
];

/// The names of the catalogue's units, for messages.
pub fn known() -> Vec<&'static str> {
    CATALOGUE.iter().map(|u| u.0).collect()
}

/// The catalogue's definition of `name`.
pub fn lookup(name: &str) -> Option<BaseUnit> {
    CATALOGUE
        .iter()
        .find(|u| u.0 == name)
        .map(|&(_, exponents, factor, offset)| BaseUnit {
            exponents,
            factor,
            offset,
        })
}

/// A unit a configuration defines itself: the SI exponents, factor and
/// offset of FMI's `BaseUnit` (all optional, 0 or 1 when absent).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct BaseUnitSpec {
    /// Exponent of kg.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    /// Exponent of m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub m: i32,
    /// Exponent of s.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub s: i32,
    /// Exponent of A.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub A: i32,
    /// Exponent of K.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub K: i32,
    /// Exponent of mol.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    /// Exponent of cd.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    /// Exponent of rad.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rad: i32,
    /// Factor to the SI base (1 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// Offset to the SI base (0 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

fn is_zero(v: &i32) -> bool {
    *v == 0
}

impl BaseUnitSpec {
    fn to_base(&self) -> BaseUnit {
        BaseUnit {
            exponents: [
                self.kg, self.m, self.s, self.A, self.K, self.mol, self.cd, self.rad,
            ],
            factor: self.factor.unwrap_or(1.0),
            offset: self.offset.unwrap_or(0.0),
        }
    }
}

/// One place a configuration names a unit: its key (for errors, e.g.
/// `channels[2]`), the unit, the display unit, and a definition of its own.
#[derive(Debug, Clone)]
pub struct Use<'a> {
    /// The key of the signal, e.g. `inputs[0]`.
    pub key: String,
    /// The unit name.
    pub unit: Option<&'a str>,
    /// The display unit name.
    pub display_unit: Option<&'a str>,
    /// The configuration's own definition of the unit.
    pub base_unit: Option<&'a BaseUnitSpec>,
}

impl<'a> Use<'a> {
    /// The use of a configuration item's three unit fields under `key`.
    pub fn new(
        key: String,
        unit: &'a Option<String>,
        display_unit: &'a Option<String>,
        base_unit: &'a Option<BaseUnitSpec>,
    ) -> Self {
        Use {
            key,
            unit: unit.as_deref(),
            display_unit: display_unit.as_deref(),
            base_unit: base_unit.as_ref(),
        }
    }
}

fn describe(b: &BaseUnit) -> String {
    let names = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
    let mut parts: Vec<String> = names
        .iter()
        .zip(b.exponents)
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| format!("{n}={e}"))
        .collect();
    if b.factor != 1.0 {
        parts.push(format!("factor={}", b.factor));
    }
    if b.offset != 0.0 {
        parts.push(format!("offset={}", b.offset));
    }
    if parts.is_empty() {
        "dimensionless".to_string()
    } else {
        parts.join(", ")
    }
}

/// The `UnitDefinitions` of an FMU from every unit use of its
/// configuration: each unit once, in first-use order, with its display
/// units. Errors name the file and key: an unknown unit (listing the known
/// ones), a redefinition of a catalogue unit, two definitions of one name,
/// a display unit without a unit, of another dimension, or unknown.
pub fn definitions<'a>(
    file: &str,
    uses: impl IntoIterator<Item = Use<'a>>,
) -> Result<Vec<Unit>, ConfigError> {
    let mut units: Vec<Unit> = Vec::new();
    let mut first_key: BTreeMap<String, String> = BTreeMap::new();
    for u in uses {
        let Some(name) = u.unit else {
            if u.display_unit.is_some() {
                return Err(ConfigError::new(
                    file,
                    &format!("{}.display_unit", u.key),
                    "a display unit needs a unit",
                ));
            }
            if u.base_unit.is_some() {
                return Err(ConfigError::new(
                    file,
                    &format!("{}.base_unit", u.key),
                    "a base unit needs a unit name",
                ));
            }
            continue;
        };
        let base = match (lookup(name), u.base_unit) {
            (Some(b), None) => b,
            (Some(b), Some(spec)) => {
                if spec.to_base() != b {
                    return Err(ConfigError::new(
                        file,
                        &format!("{}.base_unit", u.key),
                        format!(
                            "'{name}' is a known unit ({}) and cannot be redefined as {}",
                            describe(&b),
                            describe(&spec.to_base())
                        ),
                    ));
                }
                b
            }
            (None, Some(spec)) => {
                let b = spec.to_base();
                if !(b.factor.is_finite() && b.factor != 0.0 && b.offset.is_finite()) {
                    return Err(ConfigError::new(
                        file,
                        &format!("{}.base_unit", u.key),
                        format!(
                            "factor must be finite and non-zero and offset finite, got {} and {}",
                            b.factor, b.offset
                        ),
                    ));
                }
                b
            }
            (None, None) => match units.iter().find(|x| x.name == name) {
                // Defined by an earlier use of this configuration.
                Some(x) => x.base_unit.clone().unwrap_or_default(),
                None => return Err(ConfigError::new(
                    file,
                    &format!("{}.unit", u.key),
                    format!(
                        "'{name}' is not a known unit (known: {}); give its base_unit (SI exponents kg, m, s, A, K, mol, cd, rad, and factor, offset) to define it",
                        known().join(", ")
                    ),
                )),
            },
        };
        let pos = match units.iter().position(|x| x.name == name) {
            Some(p) => {
                if units[p].base_unit.as_ref() != Some(&base) {
                    return Err(ConfigError::new(
                        file,
                        &format!("{}.base_unit", u.key),
                        format!(
                            "'{name}' is defined as {} here but as {} at {}",
                            describe(&base),
                            units[p]
                                .base_unit
                                .as_ref()
                                .map(describe)
                                .unwrap_or_default(),
                            first_key.get(name).map(String::as_str).unwrap_or("?")
                        ),
                    ));
                }
                p
            }
            None => {
                first_key.insert(name.to_string(), u.key.clone());
                units.push(Unit {
                    name: name.to_string(),
                    base_unit: Some(base.clone()),
                    display_units: Vec::new(),
                });
                units.len() - 1
            }
        };
        if let Some(d) = u.display_unit {
            let same: Vec<&str> = CATALOGUE
                .iter()
                .filter(|c| c.1 == base.exponents && c.0 != name)
                .map(|c| c.0)
                .collect();
            let Some(db) = lookup(d).filter(|db| db.exponents == base.exponents) else {
                return Err(ConfigError::new(
                    file,
                    &format!("{}.display_unit", u.key),
                    format!(
                        "'{d}' is not a known unit of the dimension of '{name}' (known: {})",
                        if same.is_empty() {
                            "none".to_string()
                        } else {
                            same.join(", ")
                        }
                    ),
                ));
            };
            if !units[pos].display_units.iter().any(|x| x.name == d) {
                units[pos].display_units.push(DisplayUnit {
                    name: d.to_string(),
                    factor: base.factor / db.factor,
                    offset: (base.offset - db.offset) / db.factor,
                });
            }
        }
    }
    Ok(units)
}
