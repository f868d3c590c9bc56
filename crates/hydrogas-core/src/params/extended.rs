//! The extended model's parameters: the paper's, plus the oil's air and
//! vapour, the orifices' laminar transition, named valves and end stops.
//! Every extra is optional and its default is the neutral value that gives
//! back the paper's model.

use super::{check, spec, Kind, PaperParameters, ParameterSpec, PAPER_PARAMETERS};
use crate::error::Error;
use std::collections::BTreeMap;

/// The extras, with their neutral defaults.
pub const EXTENDED_PARAMETERS: &[(ParameterSpec, f64)] = &[
    (spec("oil.air_fraction", "alpha", "1", Kind::Within { lo: 0.0, hi: 0.5, lo_closed: true }, "entrained air volume fraction at atmospheric pressure"), 0.0),
    (spec("oil.air_polytropic_index", "n_a", "1", Kind::Within { lo: 1.0, hi: 1.4, lo_closed: true }, "polytropic index of the entrained air"), 1.0),
    (spec("oil.vapour_pressure", "p_v", "Pa", Kind::NonNegative, "vapour pressure: the floor no chamber falls below (with air)"), 0.0),
    (spec("oil.atmospheric_pressure", "p_atm", "Pa", Kind::Positive, "pressure at which the air fraction is stated"), 101_325.0),
    (spec("oil.kinematic_viscosity", "nu", "m^2/s", Kind::Positive, "kinematic viscosity, for the laminar transition"), 3.2e-5),
    (spec("orifice.critical_reynolds", "Re_cr", "1", Kind::NonNegative, "Reynolds number of the laminar-turbulent transition (0: none)"), 0.0),
    (spec("end_stop.compression_travel", "Z_c", "m", Kind::Positive, "compression travel at which the end stop touches (none if absent)"), f64::INFINITY),
    (spec("end_stop.rebound_travel", "Z_r", "m", Kind::Positive, "rebound travel at which the end stop touches (none if absent)"), f64::INFINITY),
    (spec("end_stop.stiffness", "k_s", "N/m", Kind::NonNegative, "end-stop contact stiffness"), 0.0),
    (spec("end_stop.damping", "c_s", "N*s/m^2", Kind::NonNegative, "end-stop damping per metre of penetration (Hunt-Crossley)"), 0.0),
];

/// The keys of one valve, `valve.<name>.<key>`, with their defaults (NaN: required).
pub const VALVE_PARAMETERS: &[(ParameterSpec, f64)] = &[
    (spec("direction", "", "1", Kind::Within { lo: -1.0, hi: 1.0, lo_closed: true }, "\"compression\" (flow to the rebound chamber) or \"rebound\""), f64::NAN),
    (spec("area", "A_v", "m^2", Kind::Positive, "area fully open"), f64::NAN),
    (spec("discharge_coefficient", "C_dv", "1", Kind::Within { lo: 0.0, hi: 1.0, lo_closed: false }, "discharge coefficient"), 0.7),
    (spec("cracking_pressure", "p_crack", "Pa", Kind::NonNegative, "pressure drop at which it starts to open"), 0.0),
    (spec("full_open_pressure", "p_full", "Pa", Kind::Positive, "pressure drop at which it is fully open"), f64::NAN),
    (spec("leak_fraction", "", "1", Kind::Within { lo: 0.0, hi: 1.0, lo_closed: true }, "fraction of the area always open"), 0.0),
];

/// One named valve between the chambers.
#[derive(Clone, Debug, PartialEq)]
pub struct ValveParameters {
    pub name: String,
    /// +1: opens in compression (flow to the rebound chamber); -1: in rebound.
    pub direction: f64,
    pub area: f64,
    pub discharge_coefficient: f64,
    pub cracking_pressure: f64,
    pub full_open_pressure: f64,
    pub leak_fraction: f64,
}

/// The extended model's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtendedParameters {
    pub base: PaperParameters,
    pub air_fraction: f64,
    pub air_index: f64,
    pub vapour_pressure: f64,
    pub atmospheric_pressure: f64,
    pub kinematic_viscosity: f64,
    pub critical_reynolds: f64,
    pub compression_stop: f64,
    pub rebound_stop: f64,
    pub stop_stiffness: f64,
    pub stop_damping: f64,
    pub valves: Vec<ValveParameters>,
}

fn lookup(values: &BTreeMap<String, f64>, spec: &ParameterSpec, key: &str, default: f64) -> Result<f64, Error> {
    match values.get(key) {
        Some(v) => {
            check(key, spec.kind, *v)?;
            Ok(*v)
        }
        None if default.is_nan() => Err(Error::parameter(key, "missing")),
        None => Ok(default),
    }
}

impl ExtendedParameters {
    /// Builds and checks the parameters: every paper key, any extra, and
    /// `valve.<name>.<key>` for each valve.
    pub fn from_map(values: &BTreeMap<String, f64>) -> Result<Self, Error> {
        let mut valve_names: Vec<String> = Vec::new();
        for key in values.keys() {
            let known = PAPER_PARAMETERS.iter().any(|s| s.key == key)
                || EXTENDED_PARAMETERS.iter().any(|(s, _)| s.key == key)
                || super::GasParameters::is_key(key);
            if known {
                continue;
            }
            match key.strip_prefix("valve.").and_then(|rest| rest.rsplit_once('.')) {
                Some((name, leaf)) if !name.is_empty() && VALVE_PARAMETERS.iter().any(|(s, _)| s.key == leaf) => {
                    if !valve_names.iter().any(|n| n == name) {
                        valve_names.push(name.to_string());
                    }
                }
                _ => return Err(Error::parameter(key, "unknown parameter")),
            }
        }
        let base = PaperParameters::from_known(values)?;
        let extra = |key: &str| {
            let (spec, default) = EXTENDED_PARAMETERS.iter().find(|(s, _)| s.key == key).expect("keys of the table");
            lookup(values, spec, key, *default)
        };
        let p = ExtendedParameters {
            base,
            air_fraction: extra("oil.air_fraction")?,
            air_index: extra("oil.air_polytropic_index")?,
            vapour_pressure: extra("oil.vapour_pressure")?,
            atmospheric_pressure: extra("oil.atmospheric_pressure")?,
            kinematic_viscosity: extra("oil.kinematic_viscosity")?,
            critical_reynolds: extra("orifice.critical_reynolds")?,
            compression_stop: extra("end_stop.compression_travel")?,
            rebound_stop: extra("end_stop.rebound_travel")?,
            stop_stiffness: extra("end_stop.stiffness")?,
            stop_damping: extra("end_stop.damping")?,
            valves: valve_names.iter().map(|name| valve(values, name)).collect::<Result<_, _>>()?,
        };
        p.check_relations()?;
        Ok(p)
    }

    fn check_relations(&self) -> Result<(), Error> {
        let static_pressure = self.base.gas_pressure + self.base.float_mass * self.base.gravity / self.base.float_area;
        if self.vapour_pressure >= self.atmospheric_pressure.min(static_pressure) {
            return Err(Error::parameter(
                "oil.vapour_pressure",
                format!("must be below the atmospheric and the static pressure, got {} Pa", self.vapour_pressure),
            ));
        }
        let has_stop = self.compression_stop.is_finite() || self.rebound_stop.is_finite();
        if has_stop && self.stop_stiffness <= 0.0 {
            return Err(Error::parameter("end_stop.stiffness", "must be positive where an end stop is placed"));
        }
        Ok(())
    }

    /// The neutral extended parameters of a paper unit.
    pub fn neutral(base: PaperParameters) -> Self {
        ExtendedParameters::from_map(&base.to_map()).expect("the paper's parameters are checked")
    }
}

fn valve(values: &BTreeMap<String, f64>, name: &str) -> Result<ValveParameters, Error> {
    let get = |leaf: &str| {
        let (spec, default) = VALVE_PARAMETERS.iter().find(|(s, _)| s.key == leaf).expect("keys of the table");
        lookup(values, spec, &format!("valve.{name}.{leaf}"), *default)
    };
    let v = ValveParameters {
        name: name.to_string(),
        direction: get("direction")?,
        area: get("area")?,
        discharge_coefficient: get("discharge_coefficient")?,
        cracking_pressure: get("cracking_pressure")?,
        full_open_pressure: get("full_open_pressure")?,
        leak_fraction: get("leak_fraction")?,
    };
    if v.direction.abs() != 1.0 {
        return Err(Error::parameter(&format!("valve.{name}.direction"), "must be \"compression\" or \"rebound\""));
    }
    if v.full_open_pressure <= v.cracking_pressure {
        return Err(Error::parameter(
            &format!("valve.{name}.full_open_pressure"),
            format!("must be above the cracking pressure ({} Pa), got {} Pa", v.cracking_pressure, v.full_open_pressure),
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(extra: &[(&str, f64)]) -> Result<ExtendedParameters, Error> {
        let mut m = PaperParameters::bmr().to_map();
        for (k, v) in extra {
            m.insert(k.to_string(), *v);
        }
        ExtendedParameters::from_map(&m)
    }

    #[test]
    fn extras_default_to_the_neutral_values() {
        let p = with(&[]).unwrap();
        assert_eq!(p.air_fraction, 0.0);
        assert!(p.compression_stop.is_infinite() && p.valves.is_empty());
    }

    #[test]
    fn valves_are_read_by_name_and_checked() {
        let p = with(&[("valve.blow.direction", -1.0), ("valve.blow.area", 1e-5), ("valve.blow.cracking_pressure", 3e6), ("valve.blow.full_open_pressure", 5e6)]).unwrap();
        assert_eq!(p.valves.len(), 1);
        assert_eq!(p.valves[0].name, "blow");
        assert_eq!(p.valves[0].discharge_coefficient, 0.7);
        let err = with(&[("valve.blow.direction", -1.0), ("valve.blow.area", 1e-5)]).unwrap_err();
        assert_eq!(err, Error::parameter("valve.blow.full_open_pressure", "missing"));
        let err = with(&[("valve.b.direction", 0.5), ("valve.b.area", 1e-5), ("valve.b.full_open_pressure", 1e5)]).unwrap_err();
        assert!(err.to_string().contains("valve.b.direction"), "{err}");
        let err = with(&[("valve.b.direction", 1.0), ("valve.b.area", -1e-5), ("valve.b.full_open_pressure", 1e5)]).unwrap_err();
        assert!(err.to_string().contains("valve.b.area") && err.to_string().contains("positive"), "{err}");
        let err = with(&[("valve.b.colour", 1.0)]).unwrap_err();
        assert!(err.to_string().contains("unknown"), "{err}");
    }

    #[test]
    fn relations_between_extras_are_checked() {
        assert!(with(&[("oil.vapour_pressure", 2e5)]).unwrap_err().to_string().contains("below the atmospheric"));
        assert!(with(&[("end_stop.compression_travel", 0.1)]).unwrap_err().to_string().contains("end_stop.stiffness"));
        assert!(with(&[("oil.air_fraction", 0.6)]).unwrap_err().to_string().contains("oil.air_fraction"));
    }
}
