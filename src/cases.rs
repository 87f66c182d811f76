//! The built-in cases: the BB3-with-train gust tests of thesis Tables 2.6–2.7, free decay
//! of both suspension configurations (Table 2.5), and the IABSE TG3.1 step 11a benchmark
//! (model-spec §8). Each is an ordinary [`Config`], exportable as an editable TOML.

use crate::config::*;

/// A named built-in case.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub description: String,
    pub config: Config,
}

/// The case `aerodeck simulate` runs with no options.
pub const DEFAULT_CASE: &str = "bb3t-c1-test1-3";

/// Suspension configuration of the BB3T model (Table 2.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Suspension {
    /// Configuration 1: f_z 1.92 Hz, f_θ 2.38 Hz, ξ 0.37 % / 0.38 %.
    One,
    /// Configuration 2: f_z 1.37 Hz, f_θ 2.08 Hz, ξ 0.58 % / 0.39 % (flutters at 14.64 m/s).
    Two,
}

/// Table 2.5 structure of a configuration (y restrained as in the tests, §2.4.3).
pub fn bb3t_structure(s: Suspension) -> StructureConfig {
    let (fz, ft, xz, xt) = match s {
        Suspension::One => (1.92, 2.38, 0.0037, 0.0038),
        Suspension::Two => (1.37, 2.08, 0.0058, 0.0039),
    };
    StructureConfig {
        mass: 17.42,
        inertia: 2.59,
        frequency: Dofs {
            y: 0.0,
            z: fz,
            theta: ft,
        },
        damping_ratio: Dofs {
            y: 0.0,
            z: xz,
            theta: xt,
        },
        restrained: Restraints {
            y: true,
            z: false,
            theta: false,
        },
        initial_offset: Dofs::default(),
        // mounted at 3°, where C_M = 0 (thesis §2.4.3 and §3.2)
        mounting_angle_deg: 3.0,
    }
}

/// Gain of the active turbulence generator, w/V per cm of stroke [rad/cm]
/// (reconstructed): chosen so that test 1-3 (2.5 cm at 0.025 Hz, V = 13.3 m/s) gives the
/// α_LF swing 1° → 5.5° of thesis chapter 3 in the quasi-static limit of configuration 1,
/// i.e. Δα = Δ(w/V)/(1 − ½ρB²V²K_M/k_θ) with K_M = 1.448 /rad at 3° (Table 2.2),
/// B = 1.17 m, ρ = 1.225 kg/m³, k_θ = I(2π f_θ)². Applied to every stroke of the tables
/// (frequency-independent gain: an assumption, the thesis does not give w amplitudes).
pub fn generator_gain(s: Suspension) -> f64 {
    let k_theta = 2.59 * (std::f64::consts::TAU * 2.38f64).powi(2);
    let moment_stiffness = 0.5 * 1.225 * 1.17f64.powi(2) * 13.3f64.powi(2) * 1.448;
    let amplification = 1.0 / (1.0 - moment_stiffness / k_theta);
    let gain_c1 = (2.25f64).to_radians() / amplification / 2.5;
    match s {
        Suspension::One => gain_c1,
        // Configuration 2 keeps the generator; test 2-1's stated swing (−0.5° → 7°) is
        // then a check of the model, not an input.
        Suspension::Two => gain_c1,
    }
}

/// (test, V [m/s], [(f Hz, stroke cm, phase deg)]) of Tables 2.6–2.7.
type GustTest = (&'static str, f64, &'static [(f64, f64, f64)]);

const CONFIG1_TESTS: &[GustTest] = &[
    ("1-1", 13.30, &[(0.05, 3.0, 0.0), (2.20, 1.0, 0.0)]),
    ("1-2", 13.30, &[(0.10, 2.5, 0.0), (2.20, 1.0, 0.0)]),
    ("1-3", 13.30, &[(0.025, 2.5, 0.0), (2.20, 1.0, 0.0)]),
    ("1-4", 13.30, &[(0.025, 3.0, 0.0), (2.20, 1.0, 0.0)]),
    ("1-5", 13.30, &[(0.05, 2.0, 0.0), (0.10, 1.0, 0.0)]),
    (
        "1-6",
        13.30,
        &[(0.05, 2.0, 0.0), (0.10, 1.0, 0.0), (2.20, 1.0, 0.0)],
    ),
    (
        "1-7",
        13.30,
        &[(0.05, 2.0, 0.0), (0.10, 1.0, 90.0), (2.20, 1.0, 0.0)],
    ),
    ("1-8", 13.30, &[(0.05, 2.0, 0.0), (0.10, 1.0, 90.0)]),
    ("1-9", 13.30, &[(0.05, 2.5, 0.0), (1.80, 2.0, 0.0)]),
    ("1-10", 6.00, &[(0.05, 2.5, 0.0), (2.35, 1.0, 0.0)]),
    ("1-11", 6.00, &[(0.05, 3.0, 0.0), (1.90, 2.0, 0.0)]),
];

const CONFIG2_TESTS: &[GustTest] = &[
    ("2-1", 14.10, &[(0.05, 3.5, 0.0), (1.75, 0.3, 0.0)]),
    ("2-2", 14.10, &[(0.025, 3.5, 0.0), (1.75, 0.3, 0.0)]),
];

fn bb3t_base(name: &str, s: Suspension, mean_speed: f64) -> Config {
    Config {
        name: name.into(),
        section: SectionConfig {
            chord: None,
            length: 1.0,
            air_density: 1.225,
        },
        structure: bb3t_structure(s),
        aero: AeroConfig {
            dataset: "bb3t".into(),
            variant: None,
            qstc: QstcConfig::default(),
            static_coefficients: StaticConfig::default(),
            rm: RmConfig::default(),
            linearized: false,
        },
        wind: WindConfig {
            mean_speed,
            harmonics: vec![],
            turbulence: None,
            csv: None,
            interpolation: Interpolation::Linear,
        },
        run: RunConfig::default(),
    }
}

fn gust_case(s: Suspension, (test, v, comps): &GustTest) -> Case {
    let name = format!(
        "bb3t-c{}-test{}",
        if s == Suspension::One { 1 } else { 2 },
        test
    );
    let mut cfg = bb3t_base(&name, s, *v);
    let gain = generator_gain(s);
    cfg.wind.harmonics = comps
        .iter()
        .map(|&(f, stroke, phase)| HarmonicConfig {
            frequency: f,
            amplitude: v * (gain * stroke).tan(),
            phase_deg: phase,
        })
        .collect();
    let slowest = comps.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    cfg.run.duration = (2.0 / slowest).min(200.0);
    let parts: Vec<String> = comps
        .iter()
        .map(|c| format!("{} Hz/{} cm", c.0, c.1))
        .collect();
    Case {
        name,
        description: format!(
            "BB3T gust test {test} (Table 2.{}): V = {v} m/s, w at {}",
            if s == Suspension::One { 6 } else { 7 },
            parts.join(" + ")
        ),
        config: cfg,
    }
}

fn decay_case(s: Suspension) -> Case {
    let n = if s == Suspension::One { 1 } else { 2 };
    let name = format!("bb3t-c{n}-decay");
    let mut cfg = bb3t_base(&name, s, 0.0);
    cfg.structure.initial_offset = Dofs {
        y: 0.0,
        z: 0.01,
        theta: 1f64.to_radians(),
    };
    cfg.run.duration = 60.0;
    Case {
        name,
        description: format!("BB3T configuration {n} free decay from z = 10 mm, θ = 1° (set wind.mean_speed for in-wind decay)"),
        config: cfg,
    }
}

/// IABSE TG3.1 step 11a (model-spec §8) at V = 30 m/s (the benchmark sweeps 15..75 m/s).
fn iabse_case() -> Case {
    let cfg = Config {
        name: "iabse-11a".into(),
        section: SectionConfig {
            chord: Some(31.0),
            length: 1.0,
            air_density: 1.22,
        },
        structure: StructureConfig {
            mass: 22_740.0,
            inertia: 2.47e6,
            frequency: Dofs {
                y: 0.0,
                z: 0.10,
                theta: 0.278,
            },
            damping_ratio: Dofs {
                y: 0.0,
                z: 0.003,
                theta: 0.003,
            },
            restrained: Restraints {
                y: true,
                z: false,
                theta: false,
            },
            initial_offset: Dofs::default(),
            mounting_angle_deg: 0.0,
        },
        aero: AeroConfig {
            // Theodorsen self-excited RMs + Davenport admittance (minimum-phase RM) on w
            dataset: "flat-plate-davenport".into(),
            variant: None,
            qstc: QstcConfig::default(),
            static_coefficients: StaticConfig::default(),
            rm: RmConfig::default(),
            linearized: false,
        },
        wind: WindConfig {
            mean_speed: 30.0,
            harmonics: vec![],
            turbulence: Some(TurbulenceConfig {
                intensity_u: 0.0,
                intensity_w: 0.05,
                length_scale_u: 20.0,
                length_scale_w: 20.0,
                seed: 1,
                max_frequency: Some(2.0),
                frequency_lines: 8192,
            }),
            csv: None,
            interpolation: Interpolation::Linear,
        },
        run: RunConfig {
            duration: 600.0,
            dt: 0.05,
            substeps: 2,
            ..RunConfig::default()
        },
    };
    Case {
        name: "iabse-11a".into(),
        description: "IABSE TG3.1 step 11a: 2-DOF flat plate B = 31 m, Theodorsen forces, von Kármán w (I_w 5 %, L_w 20 m), V = 30 m/s".into(),
        config: cfg,
    }
}

/// IABSE TG3.1 step 11c (model-spec §8): 3-DOF Great Belt East section at V = 30 m/s (the
/// benchmark sweeps 15..72 m/s); frequencies from the stiffnesses, f = √(k/m)/2π.
fn iabse_11c_case() -> Case {
    let mut cfg = iabse_case().config;
    cfg.name = "iabse-11c".into();
    let (m, i) = (22_740.0, 2.47e6);
    let f = |k: f64, m: f64| (k / m).sqrt() / std::f64::consts::TAU;
    cfg.structure.frequency = Dofs {
        y: f(2427.49, m),
        z: f(8977.39, m),
        theta: f(7.536094e6, i),
    };
    cfg.structure.damping_ratio = Dofs {
        y: 0.003,
        z: 0.003,
        theta: 0.003,
    };
    cfg.structure.restrained.y = false;
    cfg.aero.dataset = "greatbelt".into();
    if let Some(t) = cfg.wind.turbulence.as_mut() {
        t.intensity_u = 0.10;
        t.length_scale_u = 200.0;
    }
    Case {
        name: "iabse-11c".into(),
        description: "IABSE TG3.1 step 11c: 3-DOF Great Belt East section B = 31 m, D = 4 m, published flutter derivatives, von Kármán u and w (I_u 10 %, L_u 200 m, I_w 5 %, L_w 20 m), quasi-steady × Davenport buffeting, V = 30 m/s".into(),
        config: cfg,
    }
}

/// Every built-in case.
pub fn all() -> Vec<Case> {
    let mut v: Vec<Case> = CONFIG1_TESTS
        .iter()
        .map(|t| gust_case(Suspension::One, t))
        .collect();
    v.extend(CONFIG2_TESTS.iter().map(|t| gust_case(Suspension::Two, t)));
    v.push(decay_case(Suspension::One));
    v.push(decay_case(Suspension::Two));
    v.push(iabse_case());
    v.push(iabse_11c_case());
    v
}

/// The configuration of a built-in case.
pub fn get(name: &str) -> Result<Config, ConfigError> {
    all()
        .into_iter()
        .find(|c| c.name == name)
        .map(|c| c.config)
        .ok_or_else(|| ConfigError::UnknownCase(name.into()))
}
