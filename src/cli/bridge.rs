//! `aerodeck bridge flutter|buffeting|wind`: the IABSE TG3.1 step 2a suspension bridge
//! (data/iabse-2a/) in the frequency domain, and its coherent wind field for a master.

use super::CliError;
use crate::aero::admittance::davenport;
use crate::aero::derivatives::motion_transfer;
use crate::bridge::aeroelastic::Aeroelastic;
use crate::bridge::buffeting::{Buffeting, BuffetingOptions};
use crate::bridge::section_transfer::LinearisedSection;
use crate::bridge::{bb3_derivatives, BridgeError, BridgeModel};
use crate::config::Config;
use crate::config::TurbulenceConfig;
use crate::section::build_model;
use crate::wind::field::{generate_filtered, FieldSpec};
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BridgeArgs {
    #[command(subcommand)]
    command: BridgeCommand,
}

#[derive(Subcommand, Debug)]
enum BridgeCommand {
    /// Multimode p-k flutter speed and the in-wind frequency and damping of a mode; JSON.
    Flutter(FlutterArgs),
    /// Multimode buffeting σ of y, z, θ·B/2 at nodes, with coherence and admittance; JSON.
    Buffeting(BuffetingArgs),
    /// Write the coherent u, w field at every deck node as CSV (time,u_1,w_1,…).
    Wind(WindArgs),
}

#[derive(Args, Debug)]
struct ModeArgs {
    /// Modes used, 1-based and comma separated (default: all 12).
    #[arg(long, value_delimiter = ',')]
    modes: Vec<usize>,
}

/// Where the section's self-excited forces come from.
#[derive(Args, Debug)]
struct SectionArgs {
    /// Section configuration (TOML, as given to the force-element FMU): use the transfer
    /// functions of its QSTC + RM model, linearised, instead of the tabulated BB3
    /// derivatives (the model the co-simulation runs).
    #[arg(long)]
    section: Option<PathBuf>,
    /// Deck angle θ0 [deg] of the linearisation (with --section).
    #[arg(long, default_value_t = 0.0)]
    angle_deg: f64,
}

#[derive(Args, Debug)]
struct FlutterArgs {
    #[command(flatten)]
    modes: ModeArgs,
    #[command(flatten)]
    section: SectionArgs,
    /// Highest scanned speed [m/s] (the scan steps by 0.5 m/s from --from-speed).
    #[arg(long, default_value_t = 150.0)]
    max_speed: f64,
    /// Speed [m/s] where the branches start from the still-air modes (0: still air).
    #[arg(long, default_value_t = 0.0)]
    from_speed: f64,
    /// Bisection tolerance [m/s].
    #[arg(long, default_value_t = 0.005)]
    tolerance: f64,
    /// Mode whose frequency and damping are reported (1-based; 9 = first symmetric torsion).
    #[arg(long, default_value_t = 9)]
    track: usize,
    /// Speeds of the tracked mode's rows [m/s].
    #[arg(long, value_delimiter = ',', default_value = "15,30,45,60,68")]
    speeds: Vec<f64>,
}

#[derive(Args, Debug)]
struct BuffetingArgs {
    #[command(flatten)]
    modes: ModeArgs,
    #[command(flatten)]
    section: SectionArgs,
    /// Mean speeds [m/s].
    #[arg(long, value_delimiter = ',', default_value = "15,30,45,60")]
    speeds: Vec<f64>,
    /// Nodes (1-based): the first is reported as `mid`, the second as `quarter`.
    #[arg(long, value_delimiter = ',', default_value = "36,26")]
    nodes: Vec<usize>,
    /// Leave out Davenport's admittance (quasi-steady buffeting forces).
    #[arg(long)]
    no_admittance: bool,
    /// Leave out the spanwise coherence (fully coherent wind).
    #[arg(long)]
    no_coherence: bool,
}

#[derive(Args, Debug)]
struct WindArgs {
    /// Mean speed [m/s].
    #[arg(long)]
    speed: f64,
    /// Duration [s].
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Sample step [s].
    #[arg(long, default_value_t = 0.1)]
    dt: f64,
    /// Highest represented frequency [Hz].
    #[arg(long, default_value_t = 1.0)]
    max_frequency: f64,
    /// Phase seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Multiply each line by Davenport's amplitude admittance χ(fB/V): the effective wind
    /// that makes quasi-steady forces the admittance-filtered buffeting forces.
    #[arg(long)]
    admittance: bool,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
}

impl From<BridgeError> for CliError {
    fn from(e: BridgeError) -> Self {
        match e {
            BridgeError::BadInput(_) | BridgeError::Data { .. } | BridgeError::Dataset(_) => {
                CliError::BadInput(e.to_string())
            }
            other => CliError::Failed(other.to_string()),
        }
    }
}

fn model(modes: &ModeArgs) -> Result<BridgeModel, CliError> {
    let m = BridgeModel::iabse_2a()?;
    Ok(if modes.modes.is_empty() {
        m
    } else {
        m.with_modes(&modes.modes)?
    })
}

/// The linearised section model of `--section` (None without it).
fn linearised(a: &SectionArgs) -> Result<Option<LinearisedSection>, CliError> {
    let Some(path) = &a.section else {
        return Ok(None);
    };
    let cfg = Config::from_file(path).map_err(|e| CliError::BadInput(e.to_string()))?;
    let model =
        build_model(&cfg).map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?;
    Ok(Some(LinearisedSection::new(
        &model.aero,
        cfg.wind.mean_speed,
        a.angle_deg.to_radians(),
    )?))
}

/// The motion transfer T(V*) of the section: the linearised model of `--section`, or the
/// BB3 derivatives of the data.
fn section_transfer(a: &SectionArgs) -> Result<Box<dyn Fn(f64) -> T3>, CliError> {
    Ok(match &a.section {
        None => {
            let fd = bb3_derivatives()?;
            Box::new(move |vs: f64| motion_transfer(&fd.at(vs, 0.0), vs))
        }
        Some(_) => {
            let lin = linearised(a)?.expect("--section given");
            Box::new(move |vs: f64| lin.motion_transfer(vs))
        }
    })
}

type T3 = [[nalgebra::Complex<f64>; 3]; 3];

fn print(json: serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(&json).expect("JSON of numbers")
    );
}

pub fn run(a: &BridgeArgs) -> Result<(), CliError> {
    match &a.command {
        BridgeCommand::Flutter(f) => flutter(f),
        BridgeCommand::Buffeting(b) => buffeting(b),
        BridgeCommand::Wind(w) => wind(w),
    }
}

fn flutter(a: &FlutterArgs) -> Result<(), CliError> {
    let bridge = model(&a.modes)?;
    let t = section_transfer(&a.section)?;
    let ae = Aeroelastic::new(&bridge, &*t);
    let track = if a.modes.modes.is_empty() {
        Some(a.track).filter(|&m| m >= 1 && m <= bridge.modes.len())
    } else {
        a.modes
            .modes
            .iter()
            .position(|&m| m == a.track)
            .map(|i| i + 1)
    }
    .ok_or_else(|| CliError::BadInput(format!("--track {}: not among the modes used", a.track)))?;
    let n = ((a.max_speed - a.from_speed) / 0.5).ceil().max(1.0) as usize;
    let scan: Vec<f64> = (1..=n).map(|k| a.from_speed + k as f64 * 0.5).collect();
    let f = ae.flutter_from(a.from_speed, &scan, a.tolerance)?;
    let rows: Vec<_> = ae
        .sweep_from(
            a.from_speed.min(a.speeds.first().copied().unwrap_or(0.0)),
            &a.speeds,
        )?
        .into_iter()
        .map(|p| p[track - 1])
        .collect();
    print(serde_json::json!({
        "flutter_speed": f.speed,
        "flutter_frequency": f.frequency,
        "flutter_mode": if a.modes.modes.is_empty() { f.mode } else { a.modes.modes[f.mode - 1] },
        "bracket": [f.bracket.0, f.bracket.1],
        "torsion_mode": rows,
        "tracked_mode": a.track,
        "units": {"flutter_speed": "m/s", "flutter_frequency": "Hz", "V": "m/s", "frequency": "Hz", "damping_ratio": "-"},
    }));
    Ok(())
}

fn buffeting(a: &BuffetingArgs) -> Result<(), CliError> {
    let bridge = model(&a.modes)?;
    if a.nodes.len() != 2 {
        return Err(CliError::BadInput(
            "--nodes takes two nodes: MID,QUARTER".into(),
        ));
    }
    let t = section_transfer(&a.section)?;
    let ae = Aeroelastic::new(&bridge, &*t);
    let gust = linearised(&a.section)?;
    let options = BuffetingOptions {
        admittance: !a.no_admittance,
        coherence: !a.no_coherence,
        ..BuffetingOptions::default()
    };
    let mut speeds = a.speeds.clone();
    speeds.sort_by(f64::total_cmp);
    let branches = ae.sweep(&speeds)?;
    let mut rows = Vec::new();
    for (&v, modes) in speeds.iter().zip(&branches) {
        let narrowest = modes
            .iter()
            .map(|p| 2.0 * p.damping_ratio.abs().max(1e-4) * p.frequency)
            .fold(f64::INFINITY, f64::min);
        let mut b = Buffeting::new(&ae, v, options)?;
        if let Some(g) = &gust {
            b = b.with_gust_transfer(|vs| g.gust_transfer(vs));
        }
        let (stats, modal_std) = b.stats(&a.nodes, narrowest)?;
        let (mid, quarter) = (stats[0], stats[1]);
        rows.push(serde_json::json!({
            "V": v,
            "std_y_mid": mid.sigma[0], "std_z_mid": mid.sigma[1], "std_theta_half_b_mid": mid.sigma[2],
            "std_y_quarter": quarter.sigma[0], "std_z_quarter": quarter.sigma[1],
            "std_theta_half_b_quarter": quarter.sigma[2],
            "bandwidth_mid": mid.bandwidth, "bandwidth_quarter": quarter.bandwidth,
            "modal_std": modal_std,
        }));
    }
    print(serde_json::json!({
        "nodes": {"mid": a.nodes[0], "quarter": a.nodes[1]},
        "admittance": options.admittance, "coherence": options.coherence,
        "band_hz": [options.band.0, options.band.1],
        "rows": rows,
        "units": {"V": "m/s", "std_*": "m", "bandwidth_*": "Hz (y, z, theta)", "modal_std": "per mode, as the shapes' normalisation (m or rad)"},
    }));
    Ok(())
}

fn wind(a: &WindArgs) -> Result<(), CliError> {
    let bridge = BridgeModel::iabse_2a()?;
    let t = bridge.turbulence;
    let spec = FieldSpec {
        turbulence: TurbulenceConfig {
            intensity_u: t.intensity[0],
            intensity_w: t.intensity[1],
            length_scale_u: t.length_scale[0],
            length_scale_w: t.length_scale[1],
            seed: a.seed,
            max_frequency: Some(a.max_frequency),
            frequency_lines: 1,
        },
        decay_u: t.decay[0],
        decay_w: t.decay[1],
        points: bridge.nodes.iter().map(|n| [n.x, n.z]).collect(),
    };
    let chord = bridge.section.chord;
    let v = a.speed;
    let filter = |f: f64| {
        if a.admittance {
            davenport(f, chord, v)
        } else {
            1.0
        }
    };
    let field = generate_filtered(&spec, v, a.duration, a.dt, &filter)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    std::fs::write(&a.out, field.to_csv()).map_err(|e| super::io_error(&a.out, e))?;
    Ok(())
}
