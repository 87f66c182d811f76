//! `cargo run --release -p fmu-build` builds the aerodeck cdylib in release, packs
//! `target/fmu/AeroDeckSection.fmu`, `target/fmu/AeroDeckForces.fmu` and the strips
//! `target/fmu/AeroDeckStrip<N>.fmu`, `AeroDeckForcesStrip<N>.fmu` (N = [`DEFAULT_STRIPS`],
//! or `--strips 8,100`), then
//! loads the section FMU through the FMI 2.0 API and runs the default case for a few seconds.
//!
//! `cargo run -p fmu-build -- --write-model-descriptions` regenerates the checked-in
//! `modelDescription/<modelIdentifier>.xml` files (a test fails when they drift).

use aerodeck::fmi2::{model_description::model_description, package, variables::Variable, Fmu};
use aerodeck::wind::{Wind, WindField};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiInstance;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

type Error = Box<dyn std::error::Error>;

/// Section counts of the strips built by default.
const DEFAULT_STRIPS: &str = "16,64,256";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build lives in the workspace")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target"))
}

/// Build the cdylib in release (the `-z nodelete` link flag comes from aerodeck's build.rs).
/// Selecting fmu-build too keeps the dependency features those of `cargo run -p fmu-build`,
/// so this reuses its compiled dependencies instead of building a second feature set.
fn build_library() -> Result<PathBuf, Error> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let args = ["build", "--release", "-p", "aerodeck", "-p", "fmu-build"];
    let status = Command::new(cargo)
        .current_dir(workspace())
        .args(args)
        .status()?;
    if !status.success() {
        return Err(format!("cargo build of the aerodeck cdylib failed ({status})").into());
    }
    Ok(target_dir().join("release").join("libaerodeck.so"))
}

/// Write `<out>/<file stem>.fmu` with the shared library `so`.
fn pack(fmu: Fmu, so: &Path, out: &Path) -> Result<PathBuf, Error> {
    let path = out.join(format!("{}.fmu", fmu.file_stem()));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path)?);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut files = package::files(fmu)?;
    files.push((package::binary_path(fmu), std::fs::read(so)?));
    for (name, data) in files {
        let options = if name.starts_with("binaries/") {
            options.unix_permissions(0o755)
        } else {
            options
        };
        zip.start_file(name, options)?;
        zip.write_all(&data)?;
    }
    zip.finish()?;
    Ok(path)
}

fn vr(fmu: Fmu, name: &str) -> u32 {
    fmu.variables()
        .iter()
        .position(|v: &Variable| v.name == name)
        .unwrap_or_else(|| panic!("{name} is not a variable of {fmu:?}")) as u32
}

/// Run the default case's wind through the section FMU for `duration` seconds.
fn smoke_run(fmu_path: &Path, duration: f64) -> Result<(), Error> {
    let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE)?;
    let (_, _, h) = aerodeck::fmi2::model_description::DEFAULT_EXPERIMENT;
    let wind = Wind::from_config(&cfg.wind, duration, h)?;
    let import: Fmi2Import = fmi::import::from_path(fmu_path)?;
    let mut inst = import.instantiate_cs("smoke", false, false)?;
    let f = Fmu::Section;
    let (v_u, v_w) = (vr(f, "u"), vr(f, "w"));
    let outs = ["z", "theta", "alpha", "Fz"].map(|n| vr(f, n));
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(duration))?;
    Common::exit_initialization_mode(&mut inst)?;
    let started = std::time::Instant::now();
    let n = (duration / h).round() as usize;
    let (mut theta_min, mut theta_max, mut z_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut values = [0.0; 4];
    for k in 0..n {
        let t = k as f64 * h;
        let s = wind.at(t);
        inst.set_real(&[v_u, v_w], &[s.u, s.w])?;
        inst.do_step(t, h, true)?;
        inst.get_real(&outs, &mut values)?;
        theta_min = theta_min.min(values[1]);
        theta_max = theta_max.max(values[1]);
        z_max = z_max.max(values[0].abs());
    }
    let wall = started.elapsed().as_secs_f64();
    Common::terminate(&mut inst)?;
    println!(
        "{}: {} steps of {h} s over {duration} s in {:.3} s wall ({:.1} µs per fmi2DoStep); theta {:.3}° .. {:.3}°, |z| max {:.3} mm, final alpha {:.3}°, Fz {:.2} N",
        cfg.name,
        n,
        wall,
        wall / n as f64 * 1e6,
        theta_min.to_degrees(),
        theta_max.to_degrees(),
        z_max * 1e3,
        values[2].to_degrees(),
        values[3]
    );
    Ok(())
}

fn run() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--write-model-descriptions") {
        for fmu in Fmu::ALL {
            let path = workspace()
                .join("modelDescription")
                .join(format!("{}.xml", fmu.model_identifier()));
            std::fs::write(&path, model_description(fmu)?)?;
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let strips = strips(&args)?;
    let so = if args.iter().any(|a| a == "--skip-build") {
        target_dir().join("release").join("libaerodeck.so")
    } else {
        build_library()?
    };
    let out = target_dir().join("fmu");
    std::fs::create_dir_all(&out)?;
    let mut section = None;
    for fmu in Fmu::ALL.into_iter().chain(strips) {
        let path = pack(fmu, &so, &out)?;
        println!("wrote {} (GUID {})", path.display(), fmu.guid());
        if fmu == Fmu::Section {
            section = Some(path);
        }
    }
    // the whole default case (80 s; a second or two)
    let duration = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE)
        .map(|c| c.run.duration)
        .unwrap_or(80.0);
    smoke_run(&section.expect("the section FMU is packed"), duration)
}

/// The strips `--strips N,N,…` asks for ([`DEFAULT_STRIPS`] without it), of sections and of
/// force elements for each N; refuses any other argument but `--skip-build`.
fn strips(args: &[String]) -> Result<Vec<Fmu>, Error> {
    let mut list = DEFAULT_STRIPS.to_string();
    let mut rest = args.iter();
    while let Some(a) = rest.next() {
        match a.as_str() {
            "--skip-build" => {}
            "--strips" => {
                list = rest
                    .next()
                    .ok_or("--strips needs a list of section counts, e.g. --strips 16,64")?
                    .clone()
            }
            _ => {
                return Err(format!(
                "unknown argument `{a}` (use --write-model-descriptions, --skip-build or --strips N,N,…)"
            )
                .into())
            }
        }
    }
    list.split(',')
        .filter(|n| !n.trim().is_empty())
        .map(|n| {
            let count = n
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("--strips: `{n}` is not a section count"))?;
            let strip = Fmu::strip(count).map_err(|e| format!("--strips: {e}"))?;
            Ok([strip, Fmu::forces_strip(count)?])
        })
        .collect::<Result<Vec<_>, Error>>()
        .map(|pairs| pairs.concat())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: error: {e}");
            ExitCode::FAILURE
        }
    }
}
