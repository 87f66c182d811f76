//! The IABSE TG3.1 step 2a bridge co-simulated by a second, independent importer: a Rust
//! master through the `fmi` crate that runs the coupling of `examples/python/iabse_2a_bridge.py`
//! (the fmpy master) for one speed, from the same inputs: the deck's modes, one
//! `AeroDeckForcesStrip71` instance with the section of `examples/python/iabse_2a_section.toml`,
//! and the wind file of `aerodeck bridge wind` (u, w per node and step). With bit-equal inputs
//! the two masters give the same statistics to round-off (`tests/python/test_bridge.py`).
//!
//! ```text
//! cargo run --release -p fmu-build -- --strips 71
//! target/release/aerodeck bridge wind --speed 45 --duration 60 --dt 0.0125 --max-frequency 1 \
//!     --seed 1 --admittance --out wind.csv
//! cargo run --release --example iabse_2a_master -- --speed 45 --wind wind.csv --transient 10
//! ```
//!
//! Structure: q̈_n + 2ξω_n q̇_n + ω_n² q_n = Q_n/m_n per mode, discretised exactly for a force
//! linear over the communication step H; Q_n = Σ_j φ_n(j)·L_j F_j (the strip runs at L = 1 m).
//! Coupling: the explicit predictor–corrector of the fmpy master, step for step.

use aerodeck::bridge::BridgeModel;
use aerodeck::wind::field::FieldRecord;
use clap::Parser;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use nalgebra::Matrix4;
use std::error::Error;
use std::ffi::CString;
use std::path::PathBuf;

const SECTION_CONFIG: &str = include_str!("python/iabse_2a_section.toml");
/// Input channels of a section, in the order of a row of [`Coupling::rows`].
const INPUTS: [&str; 11] = [
    "u", "w", "y", "z", "theta", "ydot", "zdot", "thetadot", "ydd", "zdd", "thetadd",
];
const OUTPUTS: [&str; 3] = ["Fy", "Fz", "Ftheta"];
/// Midspan and quarter-span nodes (1-based), as the benchmark asks.
const NODES: [(&str, usize); 2] = [("mid", 36), ("quarter", 26)];

#[derive(Parser)]
#[command(about = "IABSE 2a bridge: one coupled run through the fmi crate")]
struct Args {
    /// Mean speed V [m/s].
    #[arg(long)]
    speed: f64,
    /// Wind file of `aerodeck bridge wind` sampled at the step (time,u_1,w_1,…).
    #[arg(long)]
    wind: PathBuf,
    /// Communication step H [s] (the fmpy master's default).
    #[arg(long, default_value_t = 0.0125)]
    step: f64,
    /// Discarded start [s].
    #[arg(long, default_value_t = 30.0)]
    transient: f64,
    /// The 71-section force strip FMU.
    #[arg(long, default_value = "target/fmu/AeroDeckForcesStrip71.fmu")]
    fmu: PathBuf,
}

/// Samples (rows) by nodes (columns) [m/s].
type Series = Vec<Vec<f64>>;

/// Wind u, w [m/s] per sample and node, read with the library's field reader.
fn read_wind(path: &std::path::Path, nodes: usize) -> Result<(Series, Series), Box<dyn Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let field = FieldRecord::parse(&text, &path.display().to_string(), nodes)?;
    let by_sample = |series: &[Vec<f64>]| -> Series {
        (0..field.time.len())
            .map(|j| series.iter().map(|node| node[j]).collect())
            .collect()
    };
    Ok((by_sample(&field.u), by_sample(&field.w)))
}

/// Exact discretisation of q̈ + 2ζωq̇ + ω²q = Q/m over h for Q linear from Q0 to Q1:
/// x⁺ = Φx + Γ0 Q0 + Γ1 (Q1 − Q0), x = (q, q̇) (the fmpy master's `oscillator_discretisation`).
fn discretise(f: f64, zeta: f64, mass: f64, h: f64) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    let w = std::f64::consts::TAU * f;
    let mut aug = Matrix4::<f64>::zeros();
    aug[(0, 1)] = 1.0;
    aug[(1, 0)] = -w * w;
    aug[(1, 1)] = -2.0 * zeta * w;
    aug[(1, 2)] = 1.0 / mass;
    aug[(2, 3)] = 1.0 / h;
    let e = (aug * h).exp();
    (
        [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]],
        [e[(0, 2)], e[(1, 2)]],
        [e[(0, 3)], e[(1, 3)]],
    )
}

/// RK4 step inside the FMU [s], as the fmpy master: h·λ ≤ 0.9 for the fastest RM pole
/// ≈ 290 V/B 1/s, at most 5 ms.
fn internal_step(v: f64) -> f64 {
    (0.9 * 31.0 / (290.0 * v.max(1.0))).min(5e-3)
}

/// The deck coupled to one strip instance.
struct Coupling<'a> {
    bridge: &'a BridgeModel,
    inst: InstanceCS,
    in_vr: Vec<u32>,
    out_vr: Vec<u32>,
}

impl Coupling<'_> {
    /// (y, z, θ) per node of modal coordinates `q`.
    fn motion(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.bridge.nodes.len()];
        for (mode, qm) in self.bridge.modes.iter().zip(q) {
            for (o, phi) in out.iter_mut().zip(&mode.shape) {
                for r in 0..3 {
                    o[r] += phi[r] * qm;
                }
            }
        }
        out
    }

    /// Set the inputs: wind (u, w) per node, modal displacement, velocity, acceleration.
    fn set(&mut self, u: &[f64], w: &[f64], x: &[[f64; 2]], acc: &[f64]) -> Result<(), String> {
        let n = self.bridge.nodes.len();
        let q: Vec<f64> = x.iter().map(|s| s[0]).collect();
        let qd: Vec<f64> = x.iter().map(|s| s[1]).collect();
        let (d, v, a) = (self.motion(&q), self.motion(&qd), self.motion(acc));
        let mut values = Vec::with_capacity(11 * n);
        values.extend_from_slice(u);
        values.extend_from_slice(w);
        for m in [&d, &v, &a] {
            for r in 0..3 {
                values.extend(m.iter().map(|row| row[r]));
            }
        }
        self.inst
            .set_real(&self.in_vr, &values)
            .map(|_| ())
            .map_err(|e| format!("fmi2SetReal: {e:?}"))
    }

    /// Generalised forces Q_n = Σ_j φ_n(j)·L_j F_j [N, N·m per unit modal coordinate].
    fn generalised_forces(&mut self) -> Result<Vec<f64>, String> {
        let n = self.bridge.nodes.len();
        let mut f = vec![0.0; 3 * n];
        self.inst
            .get_real(&self.out_vr, &mut f)
            .map_err(|e| format!("fmi2GetReal: {e:?}"))?;
        let q: Vec<f64> = self
            .bridge
            .modes
            .iter()
            .map(|mode| {
                let mut s = 0.0;
                for (j, phi) in mode.shape.iter().enumerate() {
                    for r in 0..3 {
                        s += phi[r] * (f[r * n + j] * self.bridge.strip[j]);
                    }
                }
                s
            })
            .collect();
        if q.iter().all(|v| v.is_finite()) {
            Ok(q)
        } else {
            Err("non-finite forces".into())
        }
    }
}

/// Value references of `names[k]` of every section, channel after channel (`u[1..N]`, …),
/// from the FMU's own model description.
fn channel_vrs(import: &Fmi2Import, names: &[&str], n: usize) -> Result<Vec<u32>, String> {
    let md = fmi::traits::FmiImport::model_description(import);
    let find = |name: &str| {
        md.get_model_variables()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("no variable {name} in the model description"))
    };
    names
        .iter()
        .flat_map(|c| (1..=n).map(move |j| format!("{c}[{j}]")))
        .map(|name| find(&name))
        .collect()
}

/// One coupled run; returns the modal coordinates about the static state per step.
fn run(args: &Args, bridge: &BridgeModel) -> Result<Vec<Vec<f64>>, Box<dyn Error>> {
    let n = bridge.nodes.len();
    let (u, w) = read_wind(&args.wind, n)?;
    let h = args.step;
    let import: Fmi2Import = fmi::import::from_path(&args.fmu)?;
    let dir = tempfile::tempdir()?;
    let config = dir.path().join("iabse-2a-section.toml");
    std::fs::write(&config, SECTION_CONFIG)?;
    let md = fmi::traits::FmiImport::model_description(&import);
    let vr = |name: &str| -> Result<u32, String> {
        md.get_model_variables()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("no variable {name} in the model description"))
    };
    let mut inst = import.instantiate_cs("deck", false, false)?;
    inst.setup_experiment(None, 0.0, None)
        .map_err(|e| format!("{e:?}"))?;
    let cfg = CString::new(config.to_str().ok_or("config path")?)?;
    inst.set_string(&[vr("config_file")?], &[cfg])
        .map_err(|e| format!("config_file: {e:?}"))?;
    let params = ["B", "L", "air_density", "internal_step", "V"].map(vr);
    let params: Vec<u32> = params.into_iter().collect::<Result<_, _>>()?;
    inst.set_real(
        &params,
        &[31.0, 1.0, 1.22, internal_step(args.speed), args.speed],
    )
    .map_err(|e| format!("parameters: {e:?}"))?;
    inst.enter_initialization_mode()
        .map_err(|e| format!("{e:?}"))?;
    let mut c = Coupling {
        bridge,
        inst,
        in_vr: channel_vrs(&import, &INPUTS, n)?,
        out_vr: channel_vrs(&import, &OUTPUTS, n)?,
    };

    let nm = bridge.modes.len();
    let disc: Vec<_> = bridge
        .modes
        .iter()
        .map(|m| discretise(m.frequency, m.damping_ratio, m.mass, h))
        .collect();
    let k: Vec<f64> = bridge
        .modes
        .iter()
        .map(|m| m.mass * (std::f64::consts::TAU * m.frequency).powi(2))
        .collect();
    let zero = vec![0.0; n];
    let no_acc = vec![0.0; nm];
    // static state K q = Q(q) of the mean forces by fixed-point iteration
    let mut x = vec![[0.0; 2]; nm];
    for _ in 0..50 {
        c.set(&zero, &zero, &x, &no_acc)?;
        let q_new: Vec<f64> = c
            .generalised_forces()?
            .iter()
            .zip(&k)
            .map(|(f, k)| f / k)
            .collect();
        let scale = q_new.iter().fold(0.0_f64, |a, v| a.max(v.abs())).max(1e-30);
        let change = q_new
            .iter()
            .zip(&x)
            .fold(0.0_f64, |a, (q, s)| a.max((q - s[0]).abs()));
        x.iter_mut().zip(&q_new).for_each(|(s, q)| s[0] = *q);
        if change <= 1e-12 * scale {
            break;
        }
    }
    let q_static: Vec<f64> = x.iter().map(|s| s[0]).collect();
    c.set(&u[0], &w[0], &x, &no_acc)?;
    c.inst
        .exit_initialization_mode()
        .map_err(|e| format!("{e:?}"))?;

    let steps = u.len() - 1;
    let bar = indicatif::ProgressBar::new(steps as u64);
    let mut q = Vec::with_capacity(steps + 1);
    let mut t = 0.0;
    for step in 0..steps {
        q.push(x.iter().zip(&q_static).map(|(s, q0)| s[0] - q0).collect());
        c.set(&u[step], &w[step], &x, &no_acc)?;
        let f0 = c.generalised_forces()?;
        let pred: Vec<[f64; 2]> = (0..nm)
            .map(|m| {
                let (phi, g0, _) = &disc[m];
                let s = x[m];
                [
                    phi[0][0] * s[0] + phi[0][1] * s[1] + g0[0] * f0[m],
                    phi[1][0] * s[0] + phi[1][1] * s[1] + g0[1] * f0[m],
                ]
            })
            .collect();
        let acc: Vec<f64> = (0..nm).map(|m| (pred[m][1] - x[m][1]) / h).collect();
        c.set(&u[step], &w[step], &x, &acc)?;
        c.inst
            .do_step(t, h, true)
            .map_err(|e| format!("fmi2DoStep at t = {t:.3} s (diverged): {e:?}"))?;
        c.set(&u[step + 1], &w[step + 1], &pred, &no_acc)?;
        let f1 = c.generalised_forces()?;
        for m in 0..nm {
            let g1 = disc[m].2;
            x[m] = [
                pred[m][0] + g1[0] * (f1[m] - f0[m]),
                pred[m][1] + g1[1] * (f1[m] - f0[m]),
            ];
        }
        t += h;
        bar.inc(1);
    }
    bar.finish_and_clear();
    q.push(x.iter().zip(&q_static).map(|(s, q0)| s[0] - q0).collect());
    c.inst.terminate().map_err(|e| format!("{e:?}"))?;
    Ok(q)
}

/// σ of y, z, θ·B/2 [m] at node `id` (1-based) from the modal covariance of `q`.
fn node_std(bridge: &BridgeModel, cov: &[Vec<f64>], id: usize) -> [f64; 3] {
    let mut s = [0.0; 3];
    for (r, sr) in s.iter_mut().enumerate() {
        let phi: Vec<f64> = bridge.modes.iter().map(|m| m.shape[id - 1][r]).collect();
        let var: f64 = (0..phi.len())
            .map(|a| {
                (0..phi.len())
                    .map(|b| phi[a] * cov[a][b] * phi[b])
                    .sum::<f64>()
            })
            .sum();
        *sr = var.max(0.0).sqrt();
    }
    s[2] *= 0.5 * bridge.section.chord;
    s
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let bridge = BridgeModel::iabse_2a()?;
    let clock = std::time::Instant::now();
    let q = run(&args, &bridge)?;
    let skip = (args.transient / args.step).round() as usize;
    let rec = q
        .get(skip..)
        .filter(|r| r.len() > 1)
        .ok_or("transient longer than the record")?;
    let nm = bridge.modes.len();
    let len = rec.len() as f64;
    let mean: Vec<f64> = (0..nm)
        .map(|m| rec.iter().map(|r| r[m]).sum::<f64>() / len)
        .collect();
    let cov: Vec<Vec<f64>> = (0..nm)
        .map(|a| {
            (0..nm)
                .map(|b| {
                    rec.iter()
                        .map(|r| (r[a] - mean[a]) * (r[b] - mean[b]))
                        .sum::<f64>()
                        / len
                })
                .collect()
        })
        .collect();
    let mut out = serde_json::Map::new();
    out.insert("V".into(), args.speed.into());
    for (name, id) in NODES {
        let s = node_std(&bridge, &cov, id);
        for (key, v) in ["y", "z", "theta_half_b"].iter().zip(s) {
            out.insert(format!("std_{key}_{name}"), v.into());
        }
    }
    let modal_std: Vec<f64> = (0..nm).map(|m| cov[m][m].sqrt()).collect();
    out.insert("modal_std".into(), modal_std.into());
    out.insert("q_final".into(), q[q.len() - 1].clone().into());
    out.insert("wall_time_s".into(), clock.elapsed().as_secs_f64().into());
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
