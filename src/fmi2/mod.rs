//! The FMI 2.0 co-simulation layer: the FMUs of one cdylib, following the split of the
//! FMI Reference FMUs (`model.c` vs `fmi2Functions.c`):
//!
//! - [`variables`] one table of variables per FMU; it drives get/set, the generated
//!   `modelDescription.xml`, the documentation and the tests;
//! - [`strip`] the table of a strip of N sections, made from the single section's;
//! - [`state_machine`] the FMI 2.0 CS state machine as data (allowed-state bit masks);
//! - [`instance`] the instance in safe Rust: parameters, inputs, time, status, FMU states;
//! - `engine` the one trait over the four physics engines an instance may hold, the
//!   outputs cache;
//! - [`error`] the layer's errors and the fmi2Status of each;
//! - [`resources`] the resource location URI and the configuration file;
//! - [`saved_state`] fmi2GetFMUstate's state and its serialised bytes;
//! - [`model_description`] `modelDescription.xml` generated from the table;
//! - [`package`] the files of an FMU archive besides the binary;
//! - `ffi` the exported `fmi2*` C functions and [`lane_kernel`], the CPU check that lets a
//!   batch run its AVX2 build (the only `unsafe` code of the crate).
//!
//! The physics ([`crate::simulation`], [`crate::force_element`]) knows nothing of FMI.

mod engine;
pub mod error;
#[allow(unsafe_code)]
mod ffi;
pub mod instance;
pub mod model_description;
pub mod package;
pub mod resources;
pub mod saved_state;
pub mod state_machine;
pub mod strip;
pub mod variables;

pub use error::FmuError;
pub use ffi::lane_kernel;
pub use instance::Instance;
pub use variables::Fmu;
