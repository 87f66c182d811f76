//! # aerodeck
//!
//! A bridge-deck section in the wind. Aerodynamic forces from the nonlinear corrected
//! quasi-steady theory (QSTC) plus rheological-model (RM) auxiliary states, integrated in
//! one shot; packaged as FMI 2.0 co-simulation FMUs.
//!
//! Architecture (physics knows nothing of FMI):
//! - [`config`] the TOML run configuration; [`dataset`] aerodynamic data with provenance;
//! - [`aero`] static coefficients, QSTC forces, flutter derivatives; [`rheology`] RMs;
//!   [`aero_state`] the aerodynamic state model (QSTC + slow angle + RM states);
//! - [`structure`] sectional mass/damping/stiffness; [`section`] the assembled model;
//! - [`integrate`] RK4 and Dormand–Prince; [`least_squares`] Levenberg–Marquardt; [`simulation`] a stateful run; [`force_element`]
//!   the aerodynamic states alone, driven by prescribed motion;
//! - [`wind`] wind inputs; [`signal`] spectra and statistics; [`table`] the CSV reader;
//! - [`analysis`] linearisation, modal and flutter analysis; [`batch`] many sections
//!   advanced together; [`bridge`] a multimode bridge deck; [`diagnose`] the discrepancy
//!   workflow; [`cases`] the built-in cases; [`report`] output files and plots;
//! - [`fmi2`] the FMI 2.0 layer (the only `unsafe` code).

// Unsafe code is refused everywhere but in the C ABI (`fmi2::ffi`, which allows it).
#![deny(unsafe_code)]

pub mod aero;
pub mod aero_state;
pub mod analysis;
pub mod batch;
pub mod bridge;
pub mod cases;
pub mod cli;
pub mod config;
pub mod dataset;
pub mod diagnose;
pub mod fixtures;
pub mod fmi2;
pub mod force_element;
pub mod integrate;
pub mod least_squares;
pub mod report;
pub mod rheology;
pub mod run;
pub mod section;
pub mod signal;
pub mod simulation;
pub mod structure;
pub mod table;
pub mod textfile;
pub mod wind;
