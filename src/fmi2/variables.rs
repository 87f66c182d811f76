//! The variable tables of the two FMUs: ONE table per FMU drives get/set, the generated
//! `modelDescription.xml`, the HTML documentation and the tests. The value reference of a
//! variable is its position in the table.

use crate::config::Config;
use serde::{Deserialize, Serialize};

/// Which FMU an instance is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Fmu {
    /// The deck section: structure + aerodynamics integrated together; wind in, motion out.
    Section,
    /// The aerodynamic force element: wind and motion in, forces out (auxiliary aerodynamic
    /// states integrated with the motion held over each step).
    Forces,
    /// `AeroDeckStrip`: N deck sections ([`Fmu::Section`]) in one instance, N fixed when
    /// the FMU is built ([`super::strip`]).
    Strip(u32),
    /// `AeroDeckForcesStrip`: N force elements ([`Fmu::Forces`]) in one instance, for a
    /// global bridge model that couples the forces of N deck sections to its own structure.
    ForcesStrip(u32),
}

/// File name of the default configuration in the FMU's `resources/` folder.
pub const DEFAULT_CONFIG_FILE: &str = "bb3t-c1-test1-3.toml";

impl Fmu {
    /// The single-section FMUs (the strips are built per size, [`Fmu::strip`]).
    pub const ALL: [Fmu; 2] = [Fmu::Section, Fmu::Forces];

    /// The strip of `sections` deck sections, if the count is in
    /// 1..=[`super::strip::MAX_SECTIONS`].
    pub fn strip(sections: usize) -> Result<Fmu, String> {
        strip_count(sections).map(Fmu::Strip)
    }

    /// The strip of `sections` force elements (same range).
    pub fn forces_strip(sections: usize) -> Result<Fmu, String> {
        strip_count(sections).map(Fmu::ForcesStrip)
    }

    /// The single-section FMU whose physics each section of `self` is (itself for those).
    pub fn base(self) -> Fmu {
        match self {
            Fmu::Section | Fmu::Strip(_) => Fmu::Section,
            Fmu::Forces | Fmu::ForcesStrip(_) => Fmu::Forces,
        }
    }

    /// Whether the FMU is a strip of sections (its channels are blocks).
    pub fn is_strip(self) -> bool {
        matches!(self, Fmu::Strip(_) | Fmu::ForcesStrip(_))
    }

    /// Number of sections an instance carries (1 for the single-section FMUs).
    pub fn sections(self) -> usize {
        match self {
            Fmu::Section | Fmu::Forces => 1,
            Fmu::Strip(n) | Fmu::ForcesStrip(n) => n as usize,
        }
    }

    /// modelIdentifier (also the name of the shared library in `binaries/`).
    pub fn model_identifier(self) -> &'static str {
        match self {
            Fmu::Section => "AeroDeckSection",
            Fmu::Forces => "AeroDeckForces",
            Fmu::Strip(_) => "AeroDeckStrip",
            Fmu::ForcesStrip(_) => "AeroDeckForcesStrip",
        }
    }

    /// File stem of the archive: the modelIdentifier, with the section count for a strip
    /// (`AeroDeckStrip64.fmu`).
    pub fn file_stem(self) -> String {
        match self {
            Fmu::Strip(n) | Fmu::ForcesStrip(n) => format!("{}{n}", self.model_identifier()),
            _ => self.model_identifier().into(),
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Fmu::Section => "Bridge-deck section in the wind: 3-DOF structure with nonlinear corrected quasi-steady forces and rheological-model states; wind in, motion and forces out",
            Fmu::Forces => "Aerodynamic force element of a bridge-deck section: nonlinear corrected quasi-steady forces with slow-angle and rheological-model states; wind and motion in, forces out",
            Fmu::Strip(_) => "Strip of N bridge-deck sections of one deck model (each as AeroDeckSection) advanced together in one instance; one mean speed V, per-section gusts u[i], w[i] in, per-section motion and forces out",
            Fmu::ForcesStrip(_) => "Strip of N aerodynamic force elements of one deck model (each as AeroDeckForces) advanced together in one instance; one mean speed V, per-section gusts and motion in, per-section forces out",
        }
    }

    /// The variable table.
    pub fn variables(self) -> &'static [Variable] {
        match self {
            Fmu::Section => SECTION,
            Fmu::Forces => FORCES,
            Fmu::Strip(_) | Fmu::ForcesStrip(_) => super::strip::table(self),
        }
    }

    /// Value references of channel `name` (`"z"`: `z[1]`…`z[N]` of a strip, one
    /// contiguous block; the variable itself for a single-section FMU or a shared one).
    pub fn channel(self, name: &str) -> Option<std::ops::Range<u32>> {
        let vars = self.variables();
        let is = |v: &Variable| {
            v.name == name
                || v.name
                    .strip_prefix(name)
                    .is_some_and(|r| r.starts_with('['))
        };
        let first = vars.iter().position(is)?;
        let len = vars[first..].iter().take_while(|v| is(v)).count();
        Some(first as u32..(first + len) as u32)
    }

    /// The variable with value reference `vr`.
    pub fn variable(self, vr: u32) -> Option<&'static Variable> {
        self.variables().get(vr as usize)
    }

    /// Deterministic GUID: a hash of the crate version, the model identifier and the
    /// interface (every name, type, causality, variability and unit of the table), so it
    /// changes whenever the interface does.
    pub fn guid(self) -> String {
        match self {
            Fmu::Strip(_) | Fmu::ForcesStrip(_) => super::strip::guid(self),
            _ => guid_of(self.model_identifier(), self.variables()),
        }
    }

    /// The single-section FMU whose GUID is `guid` (a strip's GUID is found from its
    /// archive, [`super::package::unpacked_strip`]).
    pub fn from_guid(guid: &str) -> Option<Fmu> {
        Fmu::ALL.into_iter().find(|f| f.guid() == guid)
    }
}

fn strip_count(sections: usize) -> Result<u32, String> {
    match u32::try_from(sections) {
        Ok(n) if (1..=super::strip::MAX_SECTIONS).contains(&n) => Ok(n),
        _ => Err(format!(
            "a strip has 1 to {} sections, not {sections}",
            super::strip::MAX_SECTIONS
        )),
    }
}

/// The GUID of the interface `vars` of `model_identifier`.
pub(super) fn guid_of(model_identifier: &str, vars: &[Variable]) -> String {
    let mut text = format!("{} {}", env!("CARGO_PKG_VERSION"), model_identifier);
    for v in vars {
        text.push_str(&format!(
            "|{} {:?} {:?} {:?} {:?}",
            v.name, v.ty, v.causality, v.variability, v.unit
        ));
    }
    let (a, b) = (
        fnv1a(&text, 0xcbf2_9ce4_8422_2325),
        fnv1a(&text, 0x8422_2325_cbf2_9ce4),
    );
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

fn fnv1a(text: &str, seed: u64) -> u64 {
    text.bytes().fold(seed, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// Allowed values of a Real variable (checked on every set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Any finite number.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite and in [min, max].
    Within(f64, f64),
}

impl Range {
    /// Whether `v` is allowed.
    #[inline]
    pub fn allows(self, v: f64) -> bool {
        match self {
            Range::Finite => v.is_finite(),
            Range::Positive => v.is_finite() && v > 0.0,
            Range::NonNegative => v.is_finite() && v >= 0.0,
            Range::Within(lo, hi) => v.is_finite() && (lo..=hi).contains(&v),
        }
    }

    /// Whether `v` is allowed; `Err` describes the rule.
    pub fn check(self, v: f64) -> Result<(), String> {
        if self.allows(v) {
            Ok(())
        } else {
            Err(match self {
                Range::Finite => "must be finite".into(),
                Range::Positive => "must be finite and > 0".into(),
                Range::NonNegative => "must be finite and >= 0".into(),
                Range::Within(lo, hi) => format!("must be in [{lo}, {hi}]"),
            })
        }
    }

    /// Inclusive (min, max) for modelDescription.xml (a strict `> 0` has no XML form).
    pub fn xml_bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Range::Finite | Range::Positive => (None, None),
            Range::NonNegative => (Some(0.0), None),
            Range::Within(lo, hi) => (Some(lo), Some(hi)),
        }
    }
}

/// Inputs, indexing the instance's input vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum In {
    V,
    U,
    W,
    Y,
    Z,
    Theta,
    Ydot,
    Zdot,
    Thetadot,
    Ydd,
    Zdd,
    Thetadd,
}

impl In {
    pub const COUNT: usize = 12;
}

/// Outputs, computed from the model on every get.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Out {
    Y,
    Z,
    Theta,
    Ydot,
    Zdot,
    Thetadot,
    Fy,
    Fz,
    Ftheta,
    Alpha,
    SlowAngle,
    /// 0 ok, 1 diverged.
    Status,
}

impl Out {
    /// Whether the value needs the right-hand side (the forces and the angle of attack
    /// depend on the inputs and every state); the motion, the slow angle and the status
    /// are read from the state alone.
    pub fn needs_right_hand_side(self) -> bool {
        matches!(self, Out::Fy | Out::Fz | Out::Ftheta | Out::Alpha)
    }
}

/// Parameters: where each one goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// A configuration key (`Config::with_overrides` syntax).
    Config(&'static str),
    /// Largest RK4 step inside a communication step \[s\] (FMU only).
    InternalStep,
    /// The configuration TOML, relative to `resources/` or absolute (FMU only).
    ConfigFile,
    /// Threads a strip's batch may advance on (strip FMUs only, [`THREADS`]).
    Threads,
}

/// The accessor into the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Input(In),
    Output(Out),
    Param(Param),
}

/// One row of a variable table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    /// Unit (a name of the UnitDefinitions); `None` for dimensionless and non-Real.
    pub unit: Option<&'static str>,
    pub description: &'static str,
    pub range: Range,
    pub role: Role,
    /// The section (0-based) of a strip's per-section channel; `None` for a variable of the
    /// whole instance (every variable of a single-section FMU).
    pub section: Option<u32>,
}

/// A value of any FMI type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    /// The value as the TOML text of a `key=value` override.
    pub fn to_toml(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(s) => toml::Value::String(s.clone()).to_string(),
        }
    }
}

impl Variable {
    /// Start value for the configuration `cfg` (with `section.chord` resolved): parameters
    /// mapped to config keys take the configuration's value, so the shipped default config
    /// and the XML start values agree. `None` for outputs.
    pub fn start(&self, cfg: &Config) -> Option<Value> {
        match self.role {
            Role::Output(_) => None,
            Role::Input(In::V) => Some(Value::Real(cfg.wind.mean_speed)),
            Role::Input(_) => Some(Value::Real(0.0)),
            Role::Param(Param::InternalStep) => Some(Value::Real(1e-3)),
            Role::Param(Param::ConfigFile) => Some(Value::String(DEFAULT_CONFIG_FILE.into())),
            Role::Param(Param::Threads) => Some(Value::Integer(1)),
            Role::Param(Param::Config(key)) => config_value(cfg, key, self.ty),
        }
    }

    pub fn is_parameter(&self) -> bool {
        self.causality == Causality::Parameter
    }
}

/// Read `key` (dotted path) of `cfg` as a value of type `ty`.
pub fn config_value(cfg: &Config, key: &str, ty: Type) -> Option<Value> {
    let tree = toml::Value::try_from(cfg).ok()?;
    let node = key
        .split('.')
        .try_fold(&tree, |node, part| node.get(part))?;
    match (ty, node) {
        (Type::Real, toml::Value::Float(v)) => Some(Value::Real(*v)),
        (Type::Real, toml::Value::Integer(v)) => Some(Value::Real(*v as f64)),
        (Type::Boolean, toml::Value::Boolean(v)) => Some(Value::Boolean(*v)),
        (Type::String, toml::Value::String(v)) => Some(Value::String(v.clone())),
        _ => None,
    }
}

use Causality as C;
use Variability as Vb;

const fn input(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    which: In,
    range: Range,
) -> Variable {
    Variable {
        name,
        ty: Type::Real,
        causality: C::Input,
        variability: Vb::Continuous,
        unit: Some(unit),
        description,
        range,
        role: Role::Input(which),
        section: None,
    }
}

const fn output(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    which: Out,
) -> Variable {
    Variable {
        name,
        ty: Type::Real,
        causality: C::Output,
        variability: Vb::Continuous,
        unit: Some(unit),
        description,
        range: Range::Finite,
        role: Role::Output(which),
        section: None,
    }
}

const fn real(
    name: &'static str,
    unit: Option<&'static str>,
    description: &'static str,
    key: &'static str,
    range: Range,
) -> Variable {
    Variable {
        name,
        ty: Type::Real,
        causality: C::Parameter,
        variability: Vb::Fixed,
        unit,
        description,
        range,
        role: Role::Param(Param::Config(key)),
        section: None,
    }
}

const fn switch(name: &'static str, description: &'static str, key: &'static str) -> Variable {
    Variable {
        name,
        ty: Type::Boolean,
        causality: C::Parameter,
        variability: Vb::Fixed,
        unit: None,
        description,
        range: Range::Finite,
        role: Role::Param(Param::Config(key)),
        section: None,
    }
}

// Admissible ranges (the `min`/`max` of modelDescription.xml): wide around every physical
// use, from wind-tunnel models (B ≈ 0.3 m, V ≈ 1 m/s) to full-scale decks (B ≈ 60 m,
// V ≈ 70 m/s), and narrow enough that no value makes the internal step count or the forces
// overflow. A value outside is refused when set (fmi2Error with the range in the log).
/// Mean wind speed [m/s]: up to 200 m/s.
const SPEED: Range = Range::Within(0.0, 200.0);
/// Wind fluctuations [m/s].
const GUST: Range = Range::Within(-200.0, 200.0);
/// Prescribed displacements [m] and velocities [m/s, rad/s] of the force element.
const MOTION: Range = Range::Within(-1e3, 1e3);
/// Prescribed accelerations [m/s², rad/s²] of the force element.
const ACCELERATION: Range = Range::Within(-1e5, 1e5);

const V_IN: Variable = input("V", "m/s", "Mean wind speed V (the static equilibrium and frozen-schedule angle use its value at initialisation)", In::V, SPEED);
const U_IN: Variable = input("u", "m/s", "Along-wind fluctuation u", In::U, GUST);
const W_IN: Variable = input(
    "w",
    "m/s",
    "Vertical wind fluctuation w, up positive",
    In::W,
    GUST,
);

const FY: Variable = output(
    "Fy",
    "N",
    "Aerodynamic drag force F_y on the section length L (QSTC + RM)",
    Out::Fy,
);
const FZ: Variable = output(
    "Fz",
    "N",
    "Aerodynamic lift force F_z on the section length L (QSTC + RM)",
    Out::Fz,
);
const FTHETA: Variable = output(
    "Ftheta",
    "N.m",
    "Aerodynamic moment F_theta on the section length L (QSTC + RM)",
    Out::Ftheta,
);
const ALPHA: Variable = output(
    "alpha",
    "rad",
    "Kinematic angle of attack alpha = theta + atan2(w - zdot, V + u - ydot)",
    Out::Alpha,
);
const SLOW: Variable = output(
    "slow_angle",
    "rad",
    "Slow angle of attack alpha_s (low-pass filtered alpha, cut-off V/(B V*_LF))",
    Out::SlowAngle,
);
const STATUS: Variable = Variable {
    name: "status",
    ty: Type::Integer,
    causality: C::Output,
    variability: Vb::Discrete,
    unit: None,
    description: "0 ok, 1 the response diverged (fmi2DoStep returned fmi2Discard)",
    range: Range::Finite,
    role: Role::Output(Out::Status),
    section: None,
};

const CHORD: Variable = real(
    "B",
    Some("m"),
    "Deck chord B [section.chord]",
    "section.chord",
    Range::Within(0.01, 1e3),
);
const LENGTH: Variable = real(
    "L",
    Some("m"),
    "Section length L over which forces and masses are integrated [section.length]",
    "section.length",
    Range::Within(1e-3, 1e4),
);
const RHO: Variable = real(
    "air_density",
    Some("kg/m3"),
    "Air density rho [section.air_density]",
    "section.air_density",
    Range::Within(0.1, 10.0),
);
const SE: Variable = switch(
    "rm_self_excited",
    "Include the RM correction of the self-excited forces [aero.rm.self_excited]",
    "aero.rm.self_excited",
);
const BUF: Variable = switch(
    "rm_buffeting",
    "Include the buffeting RMs (aerodynamic admittance) [aero.rm.buffeting]",
    "aero.rm.buffeting",
);
const SCHED: Variable = switch("rm_schedule_on_slow_angle", "Schedule B1 and the RM parameters on the slow angle (false: frozen at the static angle) [aero.rm.schedule_on_slow_angle]", "aero.rm.schedule_on_slow_angle");
const LIN: Variable = switch(
    "static_linearized",
    "Static coefficients linearised at the static angle [aero.static.linearized]",
    "aero.static.linearized",
);
const B1: Variable = switch(
    "qstc_b1_correction",
    "Include the B1 rate terms of the QSTC [aero.qstc.b1_correction]",
    "aero.qstc.b1_correction",
);
const VSTAR: Variable = real(
    "slow_angle_vstar",
    None,
    "Reduced-velocity threshold V*_LF of the slow-angle filter [aero.rm.slow_angle_vstar]",
    "aero.rm.slow_angle_vstar",
    Range::Within(1e-3, 1e3),
);
const INTERNAL_STEP: Variable = Variable {
    name: "internal_step",
    ty: Type::Real,
    causality: C::Parameter,
    variability: Vb::Tunable,
    unit: Some("s"),
    description: "Largest internal RK4 step: each communication step H is split into ceil(H/internal_step) equal RK4 steps with the inputs held (at most 1e5 per fmi2DoStep, else fmi2Error)",
    range: Range::Within(1e-6, 0.1),
    role: Role::Param(Param::InternalStep),
    section: None,
};
const DIVERGENCE: Variable = Variable {
    name: "divergence_angle",
    ty: Type::Real,
    causality: C::Parameter,
    variability: Vb::Tunable,
    unit: Some("rad"),
    description: "|theta| above which the run is declared diverging [run.divergence_angle]",
    range: Range::Within(1e-6, std::f64::consts::PI),
    role: Role::Param(Param::Config("run.divergence_angle")),
    section: None,
};
const CONFIG_FILE: Variable = Variable {
    name: "config_file",
    ty: Type::String,
    causality: C::Parameter,
    variability: Vb::Fixed,
    unit: None,
    description: "Configuration TOML: a relative path is resolved inside the FMU resources folder and may not leave it; an absolute path is read as given on the importer's file system. Regular files up to 16 MiB only. Parameters not set explicitly take its values",
    range: Range::Finite,
    role: Role::Param(Param::ConfigFile),
    section: None,
};

/// Most threads a strip's `threads` may ask for.
pub const MAX_THREADS: i32 = 64;

/// The strip FMUs' own parameter (appended to the base table by [`super::strip`], absent
/// from the single-section FMUs): threads the batch of N sections advances on.
pub const THREADS: Variable = Variable {
    name: "threads",
    ty: Type::Integer,
    causality: C::Parameter,
    variability: Vb::Fixed,
    unit: None,
    description: "Threads the N sections are advanced on: sections are split over threads only with at least MIN_SECTIONS_PER_THREAD (256) sections per thread (fewer threads otherwise); 1 = the calling thread only. The results do not depend on it, bit for bit",
    range: Range::Within(1.0, MAX_THREADS as f64),
    role: Role::Param(Param::Threads),
    section: None,
};

const SECTION: &[Variable] = &[
    V_IN,
    U_IN,
    W_IN,
    output("y", "m", "Horizontal (along-wind) displacement y", Out::Y),
    output("z", "m", "Vertical displacement z, up positive", Out::Z),
    output(
        "theta",
        "rad",
        "Rotation theta, nose up positive",
        Out::Theta,
    ),
    output("ydot", "m/s", "Horizontal velocity", Out::Ydot),
    output("zdot", "m/s", "Vertical velocity", Out::Zdot),
    output("thetadot", "rad/s", "Angular velocity", Out::Thetadot),
    FY,
    FZ,
    FTHETA,
    ALPHA,
    SLOW,
    STATUS,
    CHORD,
    LENGTH,
    RHO,
    real(
        "mass",
        Some("kg/m"),
        "Mass per unit length m for y and z [structure.mass]",
        "structure.mass",
        Range::Within(1e-3, 1e7),
    ),
    real(
        "inertia",
        Some("kg.m2/m"),
        "Mass moment of inertia per unit length I_theta [structure.inertia]",
        "structure.inertia",
        Range::Within(1e-6, 1e10),
    ),
    real(
        "f_y",
        Some("Hz"),
        "Natural frequency of y at V = 0 (> 0 unless restrained) [structure.frequency.y]",
        "structure.frequency.y",
        Range::Within(0.0, 100.0),
    ),
    real(
        "f_z",
        Some("Hz"),
        "Natural frequency of z at V = 0 (> 0 unless restrained) [structure.frequency.z]",
        "structure.frequency.z",
        Range::Within(0.0, 100.0),
    ),
    real(
        "f_theta",
        Some("Hz"),
        "Natural frequency of theta at V = 0 (> 0 unless restrained) [structure.frequency.theta]",
        "structure.frequency.theta",
        Range::Within(0.0, 100.0),
    ),
    real(
        "zeta_y",
        None,
        "Structural damping ratio of y (ratio, 0.0037 = 0.37 %) [structure.damping_ratio.y]",
        "structure.damping_ratio.y",
        Range::Within(0.0, 1.0),
    ),
    real(
        "zeta_z",
        None,
        "Structural damping ratio of z [structure.damping_ratio.z]",
        "structure.damping_ratio.z",
        Range::Within(0.0, 1.0),
    ),
    real(
        "zeta_theta",
        None,
        "Structural damping ratio of theta [structure.damping_ratio.theta]",
        "structure.damping_ratio.theta",
        Range::Within(0.0, 1.0),
    ),
    switch(
        "restrained_y",
        "Hold y at zero [structure.restrained.y]",
        "structure.restrained.y",
    ),
    switch(
        "restrained_z",
        "Hold z at zero [structure.restrained.z]",
        "structure.restrained.z",
    ),
    switch(
        "restrained_theta",
        "Hold theta at zero [structure.restrained.theta]",
        "structure.restrained.theta",
    ),
    SE,
    BUF,
    SCHED,
    LIN,
    B1,
    VSTAR,
    switch(
        "start_at_equilibrium",
        "Start from the static equilibrium at the initial V [run.start_at_equilibrium]",
        "run.start_at_equilibrium",
    ),
    DIVERGENCE,
    INTERNAL_STEP,
    CONFIG_FILE,
];

const FORCES: &[Variable] = &[
    V_IN,
    U_IN,
    W_IN,
    input(
        "y",
        "m",
        "Horizontal displacement y of the section",
        In::Y,
        MOTION,
    ),
    input(
        "z",
        "m",
        "Vertical displacement z, up positive",
        In::Z,
        MOTION,
    ),
    input(
        "theta",
        "rad",
        "Rotation theta, nose up positive",
        In::Theta,
        Range::Finite,
    ),
    input("ydot", "m/s", "Horizontal velocity", In::Ydot, MOTION),
    input("zdot", "m/s", "Vertical velocity", In::Zdot, MOTION),
    input(
        "thetadot",
        "rad/s",
        "Angular velocity",
        In::Thetadot,
        MOTION,
    ),
    input(
        "ydd",
        "m/s2",
        "Horizontal acceleration (only for the RM added-mass term of the forces; default 0)",
        In::Ydd,
        ACCELERATION,
    ),
    input(
        "zdd",
        "m/s2",
        "Vertical acceleration (only for the RM added-mass term of the forces; default 0)",
        In::Zdd,
        ACCELERATION,
    ),
    input(
        "thetadd",
        "rad/s2",
        "Angular acceleration (only for the RM added-mass term of the forces; default 0)",
        In::Thetadd,
        ACCELERATION,
    ),
    FY,
    FZ,
    FTHETA,
    ALPHA,
    SLOW,
    STATUS,
    CHORD,
    LENGTH,
    RHO,
    SE,
    BUF,
    SCHED,
    LIN,
    B1,
    VSTAR,
    DIVERGENCE,
    INTERNAL_STEP,
    CONFIG_FILE,
];

/// Index of input `which` of variable `v` in an instance's inputs: [`In::COUNT`] values per
/// section, section after section (a variable of the whole instance is section 0's).
pub fn input_slot(v: &Variable, which: In) -> usize {
    v.section.unwrap_or(0) as usize * In::COUNT + which as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_unique_and_guids_distinct() {
        for fmu in Fmu::ALL {
            let vars = fmu.variables();
            for (i, a) in vars.iter().enumerate() {
                assert!(
                    vars[i + 1..].iter().all(|b| b.name != a.name),
                    "{} repeated in {fmu:?}",
                    a.name
                );
            }
            assert_eq!(Fmu::from_guid(&fmu.guid()), Some(fmu));
        }
        assert_ne!(Fmu::Section.guid(), Fmu::Forces.guid());
    }

    #[test]
    fn every_config_key_exists_in_the_default_case() {
        let cfg = crate::fmi2::resources::resolve_chord(
            crate::cases::get(crate::cases::DEFAULT_CASE).unwrap(),
        )
        .unwrap();
        for fmu in Fmu::ALL {
            for v in fmu.variables() {
                if v.causality != Causality::Output {
                    assert!(v.start(&cfg).is_some(), "{} has no start value", v.name);
                }
            }
        }
    }
}
