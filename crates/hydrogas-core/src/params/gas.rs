//! The gas charge's model and its parameters: `polytropic` (the paper's,
//! `gas.polytropic_index`), `thermal` (an ideal gas with its temperature as a
//! state and heat exchange with the wall) and `real` (real-gas nitrogen, the
//! same energy equation with the reference equation of state). Either
//! thermal model takes the charge as `gas.pressure` and `gas.volume` at
//! `gas.temperature`, all at the static position.

use super::{check, spec, Kind, ParameterSpec};
use crate::components::nitrogen;
use crate::components::thermal_gas::Equation;
use crate::error::{human, Error};
use std::collections::BTreeMap;

/// The names `gas.model` takes.
pub const GAS_MODELS: &[&str] = &["polytropic", "thermal", "real"];

/// The thermal models' keys with their defaults (NaN: see [`GasParameters::from_map`]).
pub const GAS_PARAMETERS: &[(ParameterSpec, f64)] = &[
    (spec("gas.temperature", "T_o", "K", Kind::Positive, "gas temperature at the static position (thermal, real)"), 293.15),
    (spec("gas.wall_temperature", "T_w", "K", Kind::Positive, "temperature of the wall heat flows to (thermal, real; default gas.temperature)"), f64::NAN),
    (spec("gas.time_constant", "tau", "s", Kind::Positive, "thermal time constant, inf for none (thermal: required; real: default inf)"), f64::NAN),
    (spec("gas.heat_capacity_ratio", "gamma", "1", Kind::Within { lo: 1.0, hi: 1.67, lo_closed: false }, "heat capacity ratio of the ideal gas (thermal)"), 1.4),
];

/// The charge's model, checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GasParameters {
    /// `P_N = P_o (V_o / V_N)^kappa` (docs/physics.md eqs. 5-6).
    Polytropic,
    /// The energy equation with heat exchange (`components::thermal_gas`).
    Thermal { equation: Equation, temperature: f64, wall_temperature: f64, time_constant: f64 },
}

impl GasParameters {
    pub fn is_key(key: &str) -> bool {
        GAS_PARAMETERS.iter().any(|(s, _)| s.key == key)
    }

    /// Reads gas model `model` from `values` (which hold the whole unit's
    /// keys); the thermal keys belong to the thermal models alone.
    pub fn from_map(values: &BTreeMap<String, f64>, model: &str) -> Result<Self, Error> {
        let given = |key: &str| values.get(key).copied();
        match model {
            "polytropic" => {
                if let Some((s, _)) = GAS_PARAMETERS.iter().find(|(s, _)| values.contains_key(s.key)) {
                    return Err(Error::parameter(s.key, "belongs to gas.model \"thermal\" or \"real\", not \"polytropic\""));
                }
                Ok(GasParameters::Polytropic)
            }
            "thermal" | "real" => {
                let real = model == "real";
                let kind = |key: &str| GAS_PARAMETERS.iter().find(|(s, _)| s.key == key).expect("keys of the table").0.kind;
                let read = |key: &str, default: f64| -> Result<f64, Error> {
                    let v = given(key).unwrap_or(default);
                    check(key, kind(key), v)?;
                    Ok(v)
                };
                let temperature = read("gas.temperature", 293.15)?;
                let wall_temperature = read("gas.wall_temperature", temperature)?;
                let time_constant = match given("gas.time_constant") {
                    Some(v) if v == f64::INFINITY => v,
                    Some(v) => read("gas.time_constant", v)?,
                    None if real => f64::INFINITY,
                    None => return Err(Error::parameter("gas.time_constant", "missing (gas.model \"thermal\" needs it; inf for no heat transfer)")),
                };
                let equation = if real {
                    if given("gas.heat_capacity_ratio").is_some() {
                        return Err(Error::parameter("gas.heat_capacity_ratio", "belongs to gas.model \"thermal\": real nitrogen's follows from its equation of state"));
                    }
                    check_nitrogen(values, temperature, wall_temperature)?;
                    Equation::Nitrogen
                } else {
                    Equation::Ideal { gamma: read("gas.heat_capacity_ratio", 1.4)? }
                };
                Ok(GasParameters::Thermal { equation, temperature, wall_temperature, time_constant })
            }
            other => Err(Error::parameter("gas.model", format!("unknown gas model \"{other}\" (known: {})", GAS_MODELS.join(", ")))),
        }
    }
}

/// The charge must sit where the equation of state is taken (gas, well above
/// the critical point) and inside its pressure range.
fn check_nitrogen(values: &BTreeMap<String, f64>, temperature: f64, wall_temperature: f64) -> Result<(), Error> {
    let (t_lo, t_hi) = nitrogen::TEMPERATURE_RANGE;
    for (key, t) in [("gas.temperature", temperature), ("gas.wall_temperature", wall_temperature)] {
        if !(t_lo..=t_hi).contains(&t) {
            return Err(Error::parameter(key, format!("must lie in [{t_lo}, {t_hi}] K for real-gas nitrogen (below it the charge nears condensation), got {} K", human(t))));
        }
    }
    let (p_lo, p_hi) = nitrogen::PRESSURE_RANGE;
    if let Some(&p) = values.get("gas.pressure") {
        if !(p_lo..=p_hi).contains(&p) {
            return Err(Error::parameter("gas.pressure", format!("must lie in [{}, {}] Pa for real-gas nitrogen, got {} Pa", human(p_lo), human(p_hi), human(p))));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PaperParameters;

    fn read(model: &str, extra: &[(&str, f64)]) -> Result<GasParameters, Error> {
        let mut m = PaperParameters::bmr().to_map();
        for (k, v) in extra {
            m.insert(k.to_string(), *v);
        }
        GasParameters::from_map(&m, model)
    }

    #[test]
    fn defaults_and_what_each_model_refuses() {
        assert_eq!(read("polytropic", &[]).unwrap(), GasParameters::Polytropic);
        let real = read("real", &[]).unwrap();
        assert_eq!(real, GasParameters::Thermal { equation: Equation::Nitrogen, temperature: 293.15, wall_temperature: 293.15, time_constant: f64::INFINITY });
        let err = |model: &str, extra: &[(&str, f64)]| read(model, extra).unwrap_err().to_string();
        assert!(err("thermal", &[]).contains("'gas.time_constant': missing"));
        assert!(err("thermal", &[("gas.time_constant", 0.0)]).contains("positive"));
        assert!(err("thermal", &[("gas.time_constant", 1.0), ("gas.temperature", -3.0)]).contains("gas.temperature"));
        assert!(err("polytropic", &[("gas.time_constant", 1.0)]).contains("belongs to"));
        assert!(err("real", &[("gas.temperature", 100.0)]).contains("condensation"));
        assert!(err("real", &[("gas.pressure", 300e6)]).contains("gas.pressure"));
        assert!(err("real", &[("gas.heat_capacity_ratio", 1.3)]).contains("equation of state"));
        assert!(err("isentropic", &[]).contains("gas.model"));
        assert!(read("thermal", &[("gas.time_constant", f64::INFINITY)]).is_ok());
    }
}
