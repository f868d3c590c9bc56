//! The unit's parameters under their public dotted names (docs/physics.md section 4),
//! in SI, with the checks that make them describe a physical unit.

use crate::error::{human, Error};
use std::collections::BTreeMap;

mod extended;
mod gas;
pub use extended::{ExtendedParameters, ValveParameters, EXTENDED_PARAMETERS, VALVE_PARAMETERS};
pub use gas::{GasParameters, GAS_MODELS, GAS_PARAMETERS};

/// What a parameter may be, for its validation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// Finite and strictly positive.
    Positive,
    /// Finite and zero or positive.
    NonNegative,
    /// A whole number of at least one.
    Count,
    /// Finite, above `lo` (or at it, when `lo_closed`) and at most `hi`.
    Within { lo: f64, hi: f64, lo_closed: bool },
}

/// One entry of the parameter table.
#[derive(Clone, Copy, Debug)]
pub struct ParameterSpec {
    pub key: &'static str,
    pub symbol: &'static str,
    /// SI unit, as a unit string the Python layer understands.
    pub unit: &'static str,
    pub kind: Kind,
    pub description: &'static str,
}

impl ParameterSpec {
    /// The largest value the parameter may take (`inf` where there is none).
    pub fn upper_limit(&self) -> f64 {
        let kind = match self.kind {
            Kind::Within { hi, .. } => hi,
            _ => f64::INFINITY,
        };
        kind.min(plausible_range(self.key, self.unit).map_or(f64::INFINITY, |r| r.1))
    }
}

pub(crate) const fn spec(key: &'static str, symbol: &'static str, unit: &'static str, kind: Kind, description: &'static str) -> ParameterSpec {
    ParameterSpec { key, symbol, unit, kind, description }
}

/// Every parameter of the paper model, in docs/physics.md order.
pub const PAPER_PARAMETERS: &[ParameterSpec] = &[
    spec("orifice.area", "A_o", "m^2", Kind::Positive, "area of one piston orifice (flow area n A_o)"),
    spec("orifice.count", "n", "1", Kind::Count, "number of equal piston orifices, each of area A_o"),
    spec("orifice.discharge_coefficient", "C_d", "1", Kind::Within { lo: 0.0, hi: 1.0, lo_closed: false }, "discharge coefficient"),
    spec("oil.density", "rho", "kg/m^3", Kind::Positive, "oil density"),
    spec("oil.bulk_modulus", "beta", "Pa", Kind::Positive, "oil bulk modulus"),
    spec("piston.area", "A_p", "m^2", Kind::Positive, "main piston (bore) area"),
    spec("piston.rod_area", "A_r", "m^2", Kind::Positive, "piston rod area"),
    spec("piston.mass", "m_p", "kg", Kind::NonNegative, "piston and rod mass"),
    spec("piston.friction", "C_v", "N*s/m", Kind::NonNegative, "viscous friction of the piston"),
    spec("floating_piston.area", "A_f", "m^2", Kind::Positive, "floating piston area"),
    spec("floating_piston.mass", "m_f", "kg", Kind::Positive, "floating piston mass"),
    spec("floating_piston.friction", "f_f", "N*s/m", Kind::NonNegative, "viscous friction of the floating piston"),
    spec("gas.pressure", "P_o", "Pa", Kind::Positive, "gas pressure at the static position (absolute)"),
    spec("gas.volume", "V_o", "m^3", Kind::Positive, "gas volume at the static position"),
    spec("gas.polytropic_index", "kappa", "1", Kind::Within { lo: 1.0, hi: 1.67, lo_closed: true }, "polytropic exponent of the gas"),
    spec("chambers.rebound_volume", "V_1", "m^3", Kind::Positive, "rebound (annular) chamber volume at mid-stroke"),
    spec("chambers.compression_volume", "V_2", "m^3", Kind::Positive, "compression (full-bore) chamber volume at mid-stroke"),
    spec("gravity", "g", "m/s^2", Kind::NonNegative, "gravitational acceleration along the unit's axis"),
];

/// The paper model's parameters, SI, as named in docs/physics.md section 3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperParameters {
    pub orifice_area: f64,
    pub orifice_count: f64,
    pub discharge_coefficient: f64,
    pub oil_density: f64,
    pub bulk_modulus: f64,
    pub piston_area: f64,
    pub rod_area: f64,
    pub piston_mass: f64,
    pub piston_friction: f64,
    pub float_area: f64,
    pub float_mass: f64,
    pub float_friction: f64,
    pub gas_pressure: f64,
    pub gas_volume: f64,
    pub polytropic_index: f64,
    pub rebound_volume: f64,
    pub compression_volume: f64,
    pub gravity: f64,
}

/// Plausibility bounds, by the SI unit a parameter is measured in (a key of
/// its own first): `(key or unit, lowest positive, highest, what it is)`. A
/// value outside is taken for a slip (a unit or a few zeros off) and refused
/// with the bound named, before any work: past them the equations lose their
/// digits (a 1e13 Pa charge gave NaN forces) or describe nothing a
/// suspension unit can be. The lowest bound applies to positive values (zero,
/// where a key allows it, stays allowed).
pub const PLAUSIBLE: &[(&str, f64, f64, &str)] = &[
    ("oil.bulk_modulus", 1e5, 1e16, "a bulk modulus"), // stiff-oil limits are asked for on purpose
    ("orifice.count", 1.0, 1e6, "a number of orifices"),
    ("orifice.critical_reynolds", 0.0, 1e7, "a Reynolds number"),
    ("gas.pressure", 1e3, 1e9, "a pressure"),
    ("Pa", 0.0, 1e9, "a pressure"),
    ("K", 1.0, 5000.0, "a temperature"),
    ("m^3", 1e-12, 1.0, "a volume"),
    ("m^2", 1e-12, 1.0, "an area"),
    ("m", 1e-9, 10.0, "a travel"),
    ("kg", 1e-6, 1e4, "a mass"),
    ("kg/m^3", 1.0, 2e4, "a density"),
    ("N*s/m", 1e-12, 1e9, "a viscous friction"),
    ("N/m", 1e-12, 1e13, "a stiffness"),
    ("N*s/m^2", 1e-12, 1e15, "a contact damping"),
    ("m/s^2", 1e-12, 1e4, "an acceleration"),
    ("m^2/s", 1e-12, 1.0, "a kinematic viscosity"),
    ("s", 1e-9, 1e9, "a time"),
];

/// The plausible `(lowest positive, highest, what)` of a parameter `key` measured in `unit`.
pub fn plausible_range(key: &str, unit: &str) -> Option<(f64, f64, &'static str)> {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    let by_key = PLAUSIBLE.iter().find(|(k, ..)| *k == key || (key.starts_with("valve.") && *k == leaf));
    by_key.or_else(|| PLAUSIBLE.iter().find(|(u, ..)| *u == unit)).map(|(_, lo, hi, what)| (*lo, *hi, *what))
}

/// The SI unit of a parameter, from the tables.
fn unit_of(key: &str) -> &'static str {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    PAPER_PARAMETERS
        .iter()
        .chain(EXTENDED_PARAMETERS.iter().map(|(s, _)| s))
        .chain(GAS_PARAMETERS.iter().map(|(s, _)| s))
        .find(|s| s.key == key)
        .or_else(|| key.starts_with("valve.").then(|| VALVE_PARAMETERS.iter().map(|(s, _)| s).find(|s| s.key == leaf)).flatten())
        .map_or("", |s| s.unit)
}

pub(crate) fn check(key: &str, kind: Kind, value: f64) -> Result<(), Error> {
    let fail = |reason: String| Err(Error::parameter(key, reason));
    if !value.is_finite() {
        return fail(format!("must be a finite number, got {}", human(value)));
    }
    let v = human(value);
    match kind {
        Kind::Positive if value <= 0.0 => return fail(format!("must be positive, got {v}")),
        Kind::NonNegative if value < 0.0 => return fail(format!("must not be negative, got {v}")),
        Kind::Count if value < 1.0 || value.fract() != 0.0 => return fail(format!("must be a whole number of at least 1, got {v}")),
        Kind::Within { lo, hi, lo_closed } if value < lo || (value == lo && !lo_closed) || value > hi => {
            let open = if lo_closed { "[" } else { "(" };
            return fail(format!("must lie in {open}{}, {}], got {v}", human(lo), human(hi)));
        }
        _ => {}
    }
    let unit = unit_of(key);
    if let Some((lo, hi, what)) = plausible_range(key, unit) {
        let u = if unit == "1" { String::new() } else { format!(" {unit}") };
        if value > hi {
            return fail(format!("must be at most {}{u} (the plausibility bound of {what}), got {v}{u}", human(hi)));
        }
        if value > 0.0 && value < lo {
            return fail(format!("must be at least {}{u} (the plausibility bound of {what}), got {v}{u}", human(lo)));
        }
    }
    Ok(())
}

impl PaperParameters {
    /// Builds and checks the parameters from dotted keys; every key of
    /// [`PAPER_PARAMETERS`] must be present and no other but the gas model's
    /// ([`GasParameters`] reads those).
    pub fn from_map(values: &BTreeMap<String, f64>) -> Result<Self, Error> {
        for key in values.keys() {
            if !PAPER_PARAMETERS.iter().any(|s| s.key == key) && !GasParameters::is_key(key) {
                return Err(Error::parameter(key, "unknown parameter"));
            }
        }
        Self::from_known(values)
    }

    /// As [`Self::from_map`], ignoring keys that are not the paper model's.
    pub(crate) fn from_known(values: &BTreeMap<String, f64>) -> Result<Self, Error> {
        let get = |key: &str| -> Result<f64, Error> {
            let spec = PAPER_PARAMETERS.iter().find(|s| s.key == key).expect("keys of the table");
            let value = *values.get(key).ok_or_else(|| Error::parameter(key, "missing"))?;
            check(spec.key, spec.kind, value)?;
            Ok(value)
        };
        let p = PaperParameters {
            orifice_area: get("orifice.area")?,
            orifice_count: get("orifice.count")?,
            discharge_coefficient: get("orifice.discharge_coefficient")?,
            oil_density: get("oil.density")?,
            bulk_modulus: get("oil.bulk_modulus")?,
            piston_area: get("piston.area")?,
            rod_area: get("piston.rod_area")?,
            piston_mass: get("piston.mass")?,
            piston_friction: get("piston.friction")?,
            float_area: get("floating_piston.area")?,
            float_mass: get("floating_piston.mass")?,
            float_friction: get("floating_piston.friction")?,
            gas_pressure: get("gas.pressure")?,
            gas_volume: get("gas.volume")?,
            polytropic_index: get("gas.polytropic_index")?,
            rebound_volume: get("chambers.rebound_volume")?,
            compression_volume: get("chambers.compression_volume")?,
            gravity: get("gravity")?,
        };
        if p.rod_area >= p.piston_area {
            return Err(Error::parameter(
                "piston.rod_area",
                format!("must be below piston.area ({} m^2), got {} m^2", human(p.piston_area), human(p.rod_area)),
            ));
        }
        Ok(p)
    }

    /// The parameters back under their dotted keys.
    pub fn to_map(&self) -> BTreeMap<String, f64> {
        let values = [
            self.orifice_area,
            self.orifice_count,
            self.discharge_coefficient,
            self.oil_density,
            self.bulk_modulus,
            self.piston_area,
            self.rod_area,
            self.piston_mass,
            self.piston_friction,
            self.float_area,
            self.float_mass,
            self.float_friction,
            self.gas_pressure,
            self.gas_volume,
            self.polytropic_index,
            self.rebound_volume,
            self.compression_volume,
            self.gravity,
        ];
        PAPER_PARAMETERS.iter().zip(values).map(|(s, v)| (s.key.to_string(), v)).collect()
    }

    /// The BMR unit of the paper's Table 1, gaps resolved as in docs/physics.md section 4.
    pub fn bmr() -> Self {
        PaperParameters {
            orifice_area: 2.37583e-5,
            orifice_count: 1.0,
            discharge_coefficient: 0.65,
            oil_density: 870.0,
            bulk_modulus: 1.3e9,
            piston_area: 0.007697,
            rod_area: 0.005026,
            piston_mass: 2.248,
            piston_friction: 0.25,
            float_area: 0.003216,
            float_mass: 1.316,
            float_friction: 0.3,
            gas_pressure: 10e6,
            gas_volume: 0.001351,
            polytropic_index: 1.35,
            rebound_volume: 0.000520,
            compression_volume: 0.001039,
            gravity: 9.81,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_round_trips_and_every_key_is_checked() {
        let map = PaperParameters::bmr().to_map();
        assert_eq!(map.len(), PAPER_PARAMETERS.len());
        assert_eq!(PaperParameters::from_map(&map).unwrap(), PaperParameters::bmr());
        for spec in PAPER_PARAMETERS {
            let mut bad = map.clone();
            bad.insert(spec.key.to_string(), f64::NAN);
            let err = PaperParameters::from_map(&bad).unwrap_err();
            assert!(matches!(&err, Error::Parameter { key, .. } if key == spec.key), "{err}");
            let mut missing = map.clone();
            missing.remove(spec.key);
            assert_eq!(PaperParameters::from_map(&missing).unwrap_err(), Error::parameter(spec.key, "missing"));
        }
    }

    #[test]
    fn rejects_what_cannot_be_a_unit() {
        let with = |key: &str, v: f64| {
            let mut m = PaperParameters::bmr().to_map();
            m.insert(key.into(), v);
            PaperParameters::from_map(&m).unwrap_err().to_string()
        };
        assert!(with("piston.rod_area", 0.008).contains("below piston.area"));
        assert!(with("gas.volume", -1.0).contains("positive"));
        assert!(with("orifice.count", 1.5).contains("whole number"));
        assert!(with("orifice.discharge_coefficient", 0.0).contains("(0, 1]"));
        assert!(with("gas.polytropic_index", 0.9).contains("[1, 1.67]"));
        assert!(with("oil.densty", 1.0).contains("unknown"));
    }

    #[test]
    fn every_parameter_has_a_plausibility_bound_that_is_named() {
        let with = |key: &str, v: f64| {
            let mut m = PaperParameters::bmr().to_map();
            m.insert(key.into(), v);
            PaperParameters::from_map(&m).map(|_| ()).map_err(|e| e.to_string())
        };
        for spec in PAPER_PARAMETERS {
            let (_, hi, what) = plausible_range(spec.key, spec.unit).unwrap_or((0.0, spec.upper_limit(), ""));
            assert!(hi.is_finite(), "{} has no upper bound", spec.key);
            if !what.is_empty() {
                let err = with(spec.key, hi * 10.0).unwrap_err();
                assert!(err.contains(&format!("at most {}", human(hi))) && err.contains(what), "{err}");
            }
        }
        assert_eq!(
            with("gas.pressure", 1e13).unwrap_err(),
            "parameter 'gas.pressure': must be at most 1e9 Pa (the plausibility bound of a pressure), got 1e13 Pa"
        );
        assert!(with("gas.pressure", 1e300).unwrap_err().contains("got 1e300 Pa"));
        assert!(with("gas.volume", 1e-20).unwrap_err().contains("at least 1e-12 m^3"));
        assert!(with("piston.mass", 0.0).is_ok()); // zero stays allowed where the kind allows it
    }
}
