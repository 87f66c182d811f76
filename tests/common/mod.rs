//! Shared helpers of the FMI integration tests: pack an FMU around the cdylib cargo built
//! for this test run (`target/debug/libaerodeck.so`), import it with the `fmi` crate, and
//! look variables up by name in the FMU's own table.
#![allow(dead_code)] // each test binary uses a different subset

use aerodeck::fmi2::{package, Fmu};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{Common, InstanceCS};
use fmi::traits::FmiInstance;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

/// The cdylib cargo built with the lib for this test run: `target/<profile>/deps/` (cargo
/// does not copy a dependency's cdylib up to `target/<profile>/`).
pub fn library() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let so = exe
        .parent()
        .expect("target/<profile>/deps")
        .join("libaerodeck.so");
    assert!(
        so.exists(),
        "{} missing: the aerodeck cdylib is built by `cargo test` with the lib",
        so.display()
    );
    so
}

/// Path of a packed `<file stem>.fmu` (packed once per test process). The FMUs go to
/// `target/tmp/<test binary>/`, overwritten by the next run and removed by `cargo clean`: a
/// `TempDir` held in a static is never dropped, so each run would leave its FMUs behind.
/// The single-section FMUs are packed on first use, a strip when first asked for.
pub fn fmu_file(fmu: Fmu) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    static PACKED: Mutex<Vec<Fmu>> = Mutex::new(Vec::new());
    let dir = DIR.get_or_init(|| {
        let exe = std::env::current_exe().expect("test binary path");
        let binary = exe.file_stem().expect("test binary name");
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(binary);
        std::fs::create_dir_all(&dir).expect("create target/tmp dir");
        for f in Fmu::ALL {
            pack(f, &dir);
        }
        PACKED.lock().unwrap().extend(Fmu::ALL);
        dir
    });
    let mut packed = PACKED.lock().unwrap();
    if !packed.contains(&fmu) {
        pack(fmu, dir);
        packed.push(fmu);
    }
    dir.join(format!("{}.fmu", fmu.file_stem()))
}

fn pack(f: Fmu, dir: &std::path::Path) {
    let so = std::fs::read(library()).expect("read cdylib");
    let path = dir.join(format!("{}.fmu", f.file_stem()));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).expect("create fmu"));
    let mut files = package::files(f).expect("FMU files");
    files.push((package::binary_path(f), so));
    for (name, data) in files {
        zip.start_file(name, zip::write::SimpleFileOptions::default())
            .expect("zip entry");
        zip.write_all(&data).expect("zip write");
    }
    zip.finish().expect("zip finish");
}

/// Import (unpack) an FMU into its own temp dir.
pub fn import(fmu: Fmu) -> Fmi2Import {
    fmi::import::from_path(fmu_file(fmu)).expect("import FMU")
}

/// Value reference of `name` in the table of `fmu`.
pub fn vr(fmu: Fmu, name: &str) -> u32 {
    fmu.variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name} in {fmu:?}")) as u32
}

/// Setup + enter + exit initialisation at t = 0.
pub fn initialize(inst: &mut InstanceCS) {
    FmiInstance::enter_initialization_mode(inst, None, 0.0, None).expect("enter initialization");
    Common::exit_initialization_mode(inst).expect("exit initialization");
}

pub fn get(inst: &mut InstanceCS, fmu: Fmu, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(fmu, n)).collect();
    let mut v = vec![0.0; vrs.len()];
    inst.get_real(&vrs, &mut v).expect("get_real");
    v
}

pub fn set(
    inst: &mut InstanceCS,
    fmu: Fmu,
    names: &[&str],
    values: &[f64],
) -> Result<(), fmi::fmi2::Fmi2Error> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(fmu, n)).collect();
    inst.set_real(&vrs, values).map(|_| ())
}

/// The vertical gust of the default case at time t [m/s].
pub fn gust(t: f64) -> f64 {
    use aerodeck::wind::WindField;
    static WIND: OnceLock<aerodeck::wind::Wind> = OnceLock::new();
    let wind = WIND.get_or_init(|| {
        let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
        aerodeck::wind::Wind::from_config(&cfg.wind, cfg.run.duration, cfg.run.dt).unwrap()
    });
    wind.at(t).w
}

/// Section outputs recorded by [`run_section`].
pub const SECTION_OUTPUTS: [&str; 8] = [
    "z",
    "theta",
    "zdot",
    "thetadot",
    "Fz",
    "Ftheta",
    "alpha",
    "slow_angle",
];

/// Drive an initialised section instance from `t0` for `n` steps of `h` with the default
/// case's gust sampled at each communication point; returns the outputs after each step.
pub fn run_section(inst: &mut InstanceCS, t0: f64, n: usize, h: f64) -> Vec<Vec<f64>> {
    let f = Fmu::Section;
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * h;
            set(inst, f, &["w"], &[gust(t)]).unwrap();
            fmi::fmi2::instance::CoSimulation::do_step(inst, t, h, true).expect("do_step");
            get(inst, f, &SECTION_OUTPUTS)
        })
        .collect()
}
