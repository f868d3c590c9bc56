//! One physical component a module, each with the equation it implements
//! beside the code (docs/physics.md section 3). The unit (`crate::unit`) assembles them.

pub mod chamber;
pub mod end_stop;
pub mod floating_piston;
pub mod gas;
pub mod nitrogen;
pub mod nitrogen_table;
pub mod oil;
pub mod orifice;
pub mod thermal_gas;
pub mod valve;
