//! The FMU's variables: the unit's parameters under their dotted names
//! (the core's tables, `hydrogas_core::params`), the two inputs, the
//! outputs, and the two structural parameters; with the value references
//! the model description and the binary share. The list depends only on the
//! unit's valve names, so the description and the running binary agree.

use hydrogas_core::params::{Kind, EXTENDED_PARAMETERS, GAS_PARAMETERS, PAPER_PARAMETERS, VALVE_PARAMETERS};

pub const VR_TIME: u32 = 0;
pub const VR_DISPLACEMENT: u32 = 1;
pub const VR_VELOCITY: u32 = 2;
pub const VR_MODEL: u32 = 50;
pub const VR_GAS_MODEL: u32 = 51;
/// The first parameter's value reference; the others follow in table order.
pub const VR_PARAMETERS: u32 = 100;

/// The outputs, value references 10 onwards: name, unit, description.
pub const OUTPUTS: &[(&str, &str, &str)] = &[
    ("force", "N", "force of the unit, tension positive (docs/physics.md section 2)"),
    ("damping_force", "N", "force minus the static (gas-spring) force at the same displacement, positive in rebound"),
    ("p1", "Pa", "rebound chamber pressure (absolute)"),
    ("p2", "Pa", "compression chamber pressure (absolute)"),
    ("p_gas", "Pa", "gas pressure (absolute)"),
    ("x_float", "m", "floating piston travel, gas compression positive"),
    ("gas_temperature", "K", "gas temperature (a polytropic charge: the polytropic relation from gas.temperature at gas.pressure)"),
    ("valid", "", "true while the run has stayed inside the model's validity (no pressure below its floor, no volume at zero)"),
];
pub const VR_OUTPUTS: u32 = 10;
pub const VR_VALID: u32 = VR_OUTPUTS + 7;

/// Which table a parameter comes from, and so which models use it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Group {
    Paper,
    Extended,
    Gas,
    Valve,
}

/// One parameter of the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub key: String,
    pub unit: &'static str,
    pub kind: Kind,
    pub description: String,
    /// The core's default (NaN: none, the value must be given).
    pub default: f64,
    pub group: Group,
}

/// The parameters of a unit with valves `valves`, in value-reference order.
pub fn parameters(valves: &[String]) -> Vec<Param> {
    let mut out = Vec::new();
    for s in PAPER_PARAMETERS {
        out.push(Param { key: s.key.into(), unit: s.unit, kind: s.kind, description: s.description.into(), default: f64::NAN, group: Group::Paper });
    }
    for (s, d) in EXTENDED_PARAMETERS {
        let description = format!("{} (extended model)", s.description);
        out.push(Param { key: s.key.into(), unit: s.unit, kind: s.kind, description, default: *d, group: Group::Extended });
    }
    for (s, d) in GAS_PARAMETERS {
        let default = match s.key {
            "gas.time_constant" => f64::INFINITY,
            _ => *d,
        };
        out.push(Param { key: s.key.into(), unit: s.unit, kind: s.kind, description: s.description.into(), default, group: Group::Gas });
    }
    for name in valves {
        for (s, d) in VALVE_PARAMETERS {
            let description = if s.key == "direction" {
                format!("valve {name}: +1 opens in compression (flow to the rebound chamber), -1 in rebound (extended model)")
            } else {
                format!("valve {name}: {} (extended model)", s.description)
            };
            let key = format!("valve.{name}.{}", s.key);
            out.push(Param { key, unit: s.unit, kind: s.kind, description, default: *d, group: Group::Valve });
        }
    }
    out
}

/// Why `value` cannot be parameter `p`, if it cannot.
pub fn check(p: &Param, value: f64) -> Option<String> {
    // Infinity is a value for the open-ended keys (an end stop that is absent).
    let open_ended = value == f64::INFINITY && matches!(p.kind, Kind::Positive | Kind::NonNegative);
    if !value.is_finite() && !open_ended {
        return Some(format!("must be a number, got {value}"));
    }
    match p.kind {
        Kind::Positive if value <= 0.0 => Some(format!("must be positive, got {value}")),
        Kind::NonNegative if value < 0.0 => Some(format!("must not be negative, got {value}")),
        Kind::Count if value < 1.0 || value.fract() != 0.0 => Some(format!("must be a whole number of at least 1, got {value}")),
        Kind::Within { lo, hi, lo_closed } if value < lo || (value == lo && !lo_closed) || value > hi => {
            Some(format!("must lie in {}{lo}, {hi}], got {value}", if lo_closed { "[" } else { "(" }))
        }
        _ => None,
    }
}

/// The SI base-unit exponents `(kg, m, s, K)` of a unit string of the core's tables.
pub fn base_units(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "m" => [0, 1, 0, 0],
        "m^2" => [0, 2, 0, 0],
        "m^3" => [0, 3, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "m/s^2" => [0, 1, -2, 0],
        "m^2/s" => [0, 2, -1, 0],
        "s" => [0, 0, 1, 0],
        "kg" => [1, 0, 0, 0],
        "kg/m^3" => [1, -3, 0, 0],
        "Pa" => [1, -1, -2, 0],
        "N" => [1, 1, -2, 0],
        "N/m" => [1, 0, -2, 0],
        "N*s/m" => [1, 0, -1, 0],
        "N*s/m^2" => [1, -1, -1, 0],
        "K" => [0, 0, 0, 1],
        _ => return None,
    })
}

/// Is `unit` a dimensionless one (no `unit` attribute)?
pub fn dimensionless(unit: &str) -> bool {
    unit.is_empty() || unit == "1"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_unit_of_the_tables_has_its_base_units() {
        for p in parameters(&["blow".to_string()]) {
            assert!(dimensionless(p.unit) || base_units(p.unit).is_some(), "{}: {}", p.key, p.unit);
        }
        for (_, unit, _) in OUTPUTS {
            assert!(dimensionless(unit) || base_units(unit).is_some());
        }
    }
}
