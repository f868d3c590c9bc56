//! Units: the components assembled into models that the solver can run.
//! Model "paper" is MODEL.md section 3 as written; later models sit beside it.

pub mod paper;

pub use paper::{PaperSystem, PaperUnit};
