//! The FMI 2.0 co-simulation layer: the FMUs of one cdylib, following the split of the
//! FMI Reference FMUs (`model.c` vs `fmi2Functions.c`):
//!
//! - [`variables`] one table of variables per FMU; it drives get/set, the generated
//!   `modelDescription.xml`, the documentation and the tests;
//! - [`strip`] the table of a strip of N sections, made from the single section's;
//! - [`state_machine`] the FMI 2.0 CS state machine as data (allowed-state bit masks);
//! - [`instance`] the instance in safe Rust: parameters, model, time, status, FMU states;
//! - [`model_description`] `modelDescription.xml` generated from the table;
//! - [`package`] the files of an FMU archive besides the binary;
//! - `ffi` the exported `fmi2*` C functions (the only `unsafe` code of the crate).
//!
//! The physics ([`crate::simulation`], [`crate::force_element`]) knows nothing of FMI.

#[allow(unsafe_code)]
mod ffi;
pub mod instance;
pub mod model_description;
pub mod package;
pub mod state_machine;
pub mod strip;
pub mod variables;

pub use instance::{FmuError, Instance};
pub use variables::Fmu;
