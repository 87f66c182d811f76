//! The files of an FMU archive besides the shared library: `modelDescription.xml`, the
//! `resources/` (default configuration and the dataset TOMLs) and
//! `documentation/index.html`. `fmu-build` zips them; the tests unpack the same list.

use super::error::FmuError;
use super::model_description::{default_config, model_description};
use super::variables::{Fmu, Role, DEFAULT_CONFIG_FILE};

/// Archive path of the shared library (`binaries/linux64/<modelIdentifier>.so`).
pub fn binary_path(fmu: Fmu) -> String {
    format!("binaries/linux64/{}.so", fmu.model_identifier())
}

/// The file in `resources/` naming the FMU of the archive: both FMUs ship the same shared
/// library, and it instantiates only the FMU whose archive it was unpacked from.
pub const GUID_FILE: &str = "aerodeck-guid.txt";

/// Whether `resources` (the unpacked FMU's resources folder) belongs to `fmu`: its
/// [`GUID_FILE`] holds `fmu`'s GUID.
pub fn check_unpacked_from(fmu: Fmu, resources: &std::path::Path) -> Result<(), FmuError> {
    let path = resources.join(GUID_FILE);
    let found = crate::textfile::read(&path).map_err(|e| {
        FmuError::Instantiate(format!(
            "{}: {e} (is fmuResourceLocation the resources folder of the unpacked {}.fmu?)",
            path.display(),
            fmu.model_identifier()
        ))
    })?;
    if found.trim() != fmu.guid() {
        return Err(FmuError::Instantiate(format!(
            "GUID {} requested, but the FMU at {} is another one (GUID {}): \
             the shared library serves only the FMU it was unpacked with",
            fmu.guid(),
            resources.display(),
            found.trim()
        )));
    }
    Ok(())
}

/// The file in `resources/` of a strip's archive naming it, `<modelIdentifier> <N>`:
/// fmi2Instantiate reads it to know which strip's GUID to expect (each N is its own FMU).
pub const STRIP_FILE: &str = "aerodeck-strip.txt";

/// The strip whose archive was unpacked at `resources`, if it is a strip's.
pub fn unpacked_strip(resources: &std::path::Path) -> Option<Fmu> {
    let text = crate::textfile::read(&resources.join(STRIP_FILE)).ok()?;
    let (id, n) = text.trim().split_once(' ')?;
    let n = n.parse().ok()?;
    match id {
        "AeroDeckStrip" => Fmu::strip(n).ok(),
        "AeroDeckForcesStrip" => Fmu::forces_strip(n).ok(),
        _ => None,
    }
}

/// (archive path, contents) of every file but the binary.
pub fn files(fmu: Fmu) -> Result<Vec<(String, Vec<u8>)>, FmuError> {
    let mut cfg = crate::cases::get(crate::cases::DEFAULT_CASE)?;
    cfg.aero.dataset = format!("{}.toml", cfg.aero.dataset);
    let header = format!(
        "# Default configuration of the {} FMU (built-in case {}).\n\
         # The FMU takes the wind from its inputs (wind.* other than the initial mean speed is\n\
         # ignored) and integrates with RK4 at the `internal_step` parameter (run.dt,\n\
         # run.substeps, run.integrator and run.duration are ignored). Parameters not set\n\
         # through the FMI take their values from this file.\n\n",
        fmu.model_identifier(),
        crate::cases::DEFAULT_CASE
    );
    let mut out = vec![
        (
            "modelDescription.xml".to_string(),
            model_description(fmu)?.into_bytes(),
        ),
        (
            format!("resources/{DEFAULT_CONFIG_FILE}"),
            (header + &cfg.to_toml()).into_bytes(),
        ),
        (
            "documentation/index.html".to_string(),
            documentation(fmu)?.into_bytes(),
        ),
    ];
    out.push((
        format!("resources/{GUID_FILE}"),
        format!("{}\n", fmu.guid()).into_bytes(),
    ));
    if fmu.is_strip() {
        let text = format!("{} {}\n", fmu.model_identifier(), fmu.sections());
        out.push((format!("resources/{STRIP_FILE}"), text.into_bytes()));
    }
    for name in crate::dataset::builtin_names() {
        let text = crate::dataset::builtin(name).expect("listed built-in dataset");
        out.push((format!("resources/{name}.toml"), text.as_bytes().to_vec()));
    }
    Ok(out)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The HTML documentation: the equations and the variable table.
pub fn documentation(fmu: Fmu) -> Result<String, FmuError> {
    let cfg = default_config()?;
    let mut rows = String::new();
    for (vr, v) in fmu.variables().iter().enumerate() {
        let start = v.start(&cfg).map(|s| format!("{s:?}")).unwrap_or_default();
        let key = match v.role {
            Role::Param(super::variables::Param::Config(k)) => k,
            _ => "",
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td><code>{key}</code></td><td>{}</td></tr>\n",
            v.name,
            v.causality,
            v.variability,
            v.ty,
            v.unit.unwrap_or("-"),
            escape(&start),
            escape(v.description)
        ));
    }
    let model = match fmu {
        Fmu::Section => "<p>The section: M ẍ + R ẋ + K x = F<sub>aero</sub>(x, ẋ, ẍ, V, u, w; α<sub>s</sub>, rm), \
             x = (y, z, θ), M = diag(m, m, I<sub>θ</sub>) L, K = M ω², R = 2ζ M ω, restrained DOFs held at zero. \
             The structure, the slow angle α<sub>s</sub> and the RM states are integrated together (one shot).</p>",
        Fmu::Forces => "<p>The force element: wind (V, u, w) and motion (y, z, θ and rates) are inputs; \
             the slow angle α<sub>s</sub> and the RM states are integrated with the motion held over each step. \
             The accelerations (ydd, zdd, thetadd; default 0) only enter the RM added-mass feed-through \
             F += A<sub>m</sub> ẍ; with the RMs off they have no effect. Forces are on the section length L.</p>",
        Fmu::Strip(_) => "<p>The strip: N sections of one deck model, each the AeroDeckSection model \
             (M ẍ + R ẋ + K x = F<sub>aero</sub>, structure, slow angle and RM states integrated together), \
             advanced together by one fmi2DoStep. Section i has its own gusts <code>u[i]</code>, <code>w[i]</code> \
             and outputs <code>z[i]</code>, <code>Fz[i]</code>, …; the mean speed <code>V</code> and every \
             parameter are the deck's. Each channel is one contiguous block of value references, so a master \
             sets or gets all N values of it in one call. The sections are not coupled: each gives what an \
             AeroDeckSection instance gives with the same inputs, bit for bit. A section that diverges makes \
             the step fmi2Discard for the whole strip, every section kept at the last successful time.</p>",
        Fmu::ForcesStrip(_) => "<p>The force-element strip: N force elements of one deck model, each the \
             AeroDeckForces model (wind and motion in, slow angle and RM states integrated with the motion \
             extrapolated over each step, forces out), advanced together by one fmi2DoStep: what a global bridge \
             model (modes) couples per deck section. Section i has its own gusts and motion \
             (<code>w[i]</code>, <code>z[i]</code>, <code>thetadot[i]</code>, …) and forces <code>Fz[i]</code>, …; \
             the mean speed <code>V</code> and every parameter are the deck's. Each channel is one contiguous \
             block of value references. Each element gives what an AeroDeckForces instance gives with the same \
             inputs, bit for bit.</p>",
    };
    Ok(format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}</p>\n{model}\n\
         <h2>Aerodynamics</h2>\n\
         <p>Nonlinear corrected quasi-steady forces per component i: \
         ψ<sub>i</sub> = atan2(w − ż − B1<sub>i</sub> θ̇, V + u − ẏ), α<sub>i</sub> = θ + ψ<sub>i</sub>, \
         V<sub>r</sub>² = (V + u − ẏ)² + (w − ż − B1<sub>i</sub> θ̇)², \
         F<sub>y</sub> = ½ρBL V<sub>r</sub>² (C<sub>D</sub> cos ψ − C<sub>L</sub> sin ψ), \
         F<sub>z</sub> = ½ρBL V<sub>r</sub>² (C<sub>D</sub> sin ψ + C<sub>L</sub> cos ψ), \
         F<sub>θ</sub> = ½ρB²L V<sub>r</sub>² C<sub>M</sub>, plus the rheological-model (RM) forces. \
         Slow angle: α̇<sub>s</sub> = 2π V/(B V*<sub>LF</sub>) (α − α<sub>s</sub>).</p>\n\
         <h2>Co-simulation</h2>\n<p>Inputs are held over each communication step H, integrated by \
         n = ⌈H / internal_step⌉ equal RK4 steps. A diverging response (|θ| above divergence_angle or a \
         non-finite state) makes fmi2DoStep return fmi2Discard: the state stays at the last successful time \
         (fmi2GetRealStatus fmi2LastSuccessfulTime), fmi2GetBooleanStatus fmi2Terminated is true and the \
         output <code>status</code> is 1. Parameters are applied to the configuration <code>config_file</code> \
         at fmi2ExitInitializationMode (the static equilibrium is solved at the input V then).</p>\n\
         <h2>Variables</h2>\n<table border=\"1\"><tr><th>name</th><th>vr</th><th>causality</th><th>variability</th>\
         <th>type</th><th>unit</th><th>start</th><th>config key</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        id = fmu.model_identifier(),
        desc = escape(fmu.description()),
    ))
}
