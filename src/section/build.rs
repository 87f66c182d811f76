//! Build a [`SectionModel`] from a configuration: dataset → QSTC → RM bank → structure →
//! static equilibrium (then the optional linearisations at the static angle: of the coefficients, or of the
//! whole aerodynamic model).

use super::{equilibrium, ModelError, SectionModel, StateLayout};
use crate::aero::{B1Lengths, Qstc, StaticCoefficients};
use crate::aero_state::AeroModel;
use crate::config::Config;
use crate::dataset::{self, Dataset};
use crate::rheology::{self, RmBank, RmParameters};
use crate::structure::Structure;
use crate::wind::WindSample;

/// Build the model of `cfg`, with the static equilibrium at `cfg.wind.mean_speed`.
pub fn build_model(cfg: &Config) -> Result<SectionModel, ModelError> {
    let ds = dataset::load(&cfg.aero.dataset)?;
    build_with_dataset(cfg, &ds)
}

/// Build with an already loaded dataset.
pub fn build_with_dataset(cfg: &Config, ds: &Dataset) -> Result<SectionModel, ModelError> {
    let chord = cfg.section.chord.unwrap_or(ds.chord);
    let mut qstc = Qstc {
        coefficients: StaticCoefficients::from_table(&ds.static_coefficients),
        b1: B1Lengths::from_table(&ds.b1, chord),
        air_density: cfg.section.air_density,
        chord,
        length: cfg.section.length,
        b1_correction: cfg.aero.qstc.b1_correction,
    };
    let structure = Structure::from_config(&cfg.structure, cfg.section.length);
    let wind = WindSample {
        mean_speed: cfg.wind.mean_speed,
        u: 0.0,
        w: 0.0,
    };
    let eq = equilibrium::solve(&structure, &qstc, &wind, structure.rest)?;
    if cfg.aero.static_coefficients.linearized {
        qstc.coefficients.linearize_about(eq.angle);
    }
    let rm = if cfg.aero.rm.self_excited || cfg.aero.rm.buffeting {
        let params = rm_parameters(cfg, ds)?;
        RmBank::new(
            &params,
            cfg.section.air_density,
            chord,
            cfg.section.length,
            cfg.aero.rm.self_excited,
            cfg.aero.rm.buffeting,
        )?
    } else {
        RmBank::empty()
    };
    let mut aero = AeroModel {
        qstc,
        rm,
        slow_angle_vstar: cfg.aero.rm.slow_angle_vstar,
        schedule_on_slow_angle: cfg.aero.rm.schedule_on_slow_angle,
        static_angle: eq.angle,
        linear: None,
    };
    if cfg.aero.linearized {
        aero.linear = Some(aero.qstc.tangent(eq.angle));
    }
    let layout = StateLayout {
        aero: aero.n_states(),
    };
    Ok(SectionModel {
        structure,
        aero,
        layout,
        equilibrium: eq,
    })
}

/// The RM parameters of a run: the file named by `aero.rm.parameters`, else the identified
/// parameters shipped for a built-in dataset (`data/rm/`), else the cached identification
/// of the dataset's tables (`rheology::cache`), identified now if not cached.
pub fn rm_parameters(cfg: &Config, ds: &Dataset) -> Result<RmParameters, ModelError> {
    if let Some(path) = &cfg.aero.rm.parameters {
        return load_rm_parameters(path);
    }
    // the shipped parameters hold for a dataset equal to a built-in one, whether it was
    // named or loaded from an exported file (as the FMUs do from their resources/)
    if let Some(text) = rheology::builtin_parameters(&ds.name) {
        if dataset::load(&ds.name).is_ok_and(|builtin| builtin == *ds) {
            let file = format!("the shipped RM parameters of {}", ds.name);
            return Ok(RmParameters::from_toml_in(&file, text)?);
        }
    }
    // a user dataset: identified once, then from the cache (rheology::cache)
    let dir = rheology::cache::default_dir();
    let (params, _) = rheology::cache::identify_cached_in(
        dir.as_deref(),
        ds,
        &Default::default(),
        &mut |_, _| {},
    )?;
    Ok(params)
}

/// The RM parameter file `path`; errors name the file and the line, never quote its text
/// (a wrong path may name any file the process can read).
fn load_rm_parameters(path: &std::path::Path) -> Result<RmParameters, ModelError> {
    Ok(RmParameters::load(path)?)
}
