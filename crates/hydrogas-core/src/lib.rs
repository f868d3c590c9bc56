//! hydrogas-core: the physics of hydro-gas suspension units and the stiff
//! integrator that runs them. No Python here; `hydrogas-py` binds it.
//!
//! - [`components`]: one physical component a module (orifice, chamber, floating piston,
//!   gas and its energy equation, real-gas nitrogen, oil, valves, end stops).
//! - [`unit`]: the components assembled into models (the paper's, docs/physics.md section 3, and
//!   the extended one), each with a polytropic or a thermal gas charge.
//! - [`excitation`]: what the rig imposes (a sine, a tabulated motion).
//! - [`solver`]: RODAS4, generic over any small stiff system.
//! - [`simulate`]: a unit, an excitation and solver settings in; named traces out.

pub mod chebyshev;
pub mod components;
pub mod error;
pub mod excitation;
pub mod params;
pub mod road;
pub mod simulate;
pub mod solver;
pub mod unit;
pub mod vehicle;

pub use error::Error;
