//! The deck in modal coordinates, read from a data package laid out as data/iabse-2a/
//! (`nodes.csv`, `elements.csv`, `modes.csv`, `modal.csv`, `section.toml`, `wind.toml`;
//! conventions in its README: y downwind, z up, θ nose-up). The built-in package is compiled
//! in, so nothing is read outside the crate at run time.

use super::BridgeError;
use crate::aero::Coefficients;
use crate::table::{Location, Table};
use crate::wind::field::Decay;
use serde::Deserialize;

/// The files of a data package: (name, text).
pub struct PackageFiles<'a> {
    pub nodes: (&'a str, &'a str),
    pub elements: (&'a str, &'a str),
    pub modes: (&'a str, &'a str),
    pub modal: (&'a str, &'a str),
    pub section: (&'a str, &'a str),
    pub wind: (&'a str, &'a str),
}

/// The IABSE TG3.1 step 2a package (data/iabse-2a/, MIT licence, provenance in its README).
pub const IABSE_2A: PackageFiles<'static> = PackageFiles {
    nodes: ("nodes.csv", include_str!("../../data/iabse-2a/nodes.csv")),
    elements: (
        "elements.csv",
        include_str!("../../data/iabse-2a/elements.csv"),
    ),
    modes: ("modes.csv", include_str!("../../data/iabse-2a/modes.csv")),
    modal: ("modal.csv", include_str!("../../data/iabse-2a/modal.csv")),
    section: (
        "section.toml",
        include_str!("../../data/iabse-2a/section.toml"),
    ),
    wind: ("wind.toml", include_str!("../../data/iabse-2a/wind.toml")),
};

/// A deck node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Node number as in the data (1-based).
    pub id: usize,
    /// Position along the span \[m\].
    pub x: f64,
    /// Height \[m\].
    pub z: f64,
}

/// One still-air mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency \[Hz\].
    pub frequency: f64,
    /// Generalised mass φᵀMφ \[kg\] (or kg m² per the shape's normalisation).
    pub mass: f64,
    /// Structural damping ratio [-].
    pub damping_ratio: f64,
    /// The data's description, e.g. "vertical".
    pub character: String,
    /// (φ_y \[m\], φ_z \[m\], φ_θ \[rad\]) per node, in node order.
    pub shape: Vec<[f64; 3]>,
}

/// The deck section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Chord B \[m\].
    pub chord: f64,
    /// Air density ρ [kg/m³].
    pub air_density: f64,
    /// Static coefficients on B (C_D B-normalised), slopes per rad, nose-up moment.
    pub coefficients: Coefficients,
}

/// The turbulence of the data package (mean speed given separately).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence {
    /// I_u, I_w [-].
    pub intensity: [f64; 2],
    /// L_u, L_w \[m\].
    pub length_scale: [f64; 2],
    /// Coherence decay of u and w.
    pub decay: [Decay; 2],
}

/// The whole deck.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeModel {
    pub nodes: Vec<Node>,
    /// Lumped strip length per node \[m\]: half of each adjoining element (README §4).
    pub strip: Vec<f64>,
    pub modes: Vec<Mode>,
    pub section: Section,
    pub turbulence: Turbulence,
}

fn data_err(file: &str, line: usize, message: impl Into<String>) -> BridgeError {
    BridgeError::Data {
        at: Location::line(file, line),
        message: message.into(),
    }
}

/// Rows of a CSV text ([`crate::table`]) as (line number, the cells of `columns` in order).
fn csv_rows(
    (file, text): (&str, &str),
    columns: &[&str],
) -> Result<Vec<(usize, Vec<String>)>, BridgeError> {
    let table = Table::parse(text, file)?;
    let index: Vec<usize> = columns
        .iter()
        .map(|c| table.require(c))
        .collect::<Result<_, _>>()?;
    Ok(table
        .rows
        .into_iter()
        .map(|row| {
            (
                row.line,
                index.iter().map(|&i| row.cells[i].clone()).collect(),
            )
        })
        .collect())
}

fn num(file: &str, line: usize, column: &str, s: &str) -> Result<f64, BridgeError> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            data_err(
                file,
                line,
                format!("column `{column}`: `{s}` is not a number"),
            )
        })
}

#[derive(Deserialize)]
struct SectionFile {
    #[serde(rename = "B")]
    b: f64,
    rho: f64,
    package: SectionCoefficients,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct SectionCoefficients {
    C_D: f64,
    K_D: f64,
    C_L: f64,
    K_L: f64,
    C_M: f64,
    K_M: f64,
}

#[derive(Deserialize)]
struct WindFile {
    turbulence: WindTurbulence,
    coherence: WindCoherence,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct WindTurbulence {
    I_u: f64,
    I_w: f64,
    L_u: f64,
    L_w: f64,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct WindCoherence {
    C_uy: f64,
    C_wy: f64,
    C_uz: f64,
    C_wz: f64,
}

fn parse_toml<T: serde::de::DeserializeOwned>(
    (file, text): (&str, &str),
) -> Result<T, BridgeError> {
    toml::from_str(text).map_err(|e| BridgeError::Data {
        at: Location::in_toml(file, text, &e),
        message: e.message().trim().to_string(),
    })
}

impl BridgeModel {
    /// The IABSE TG3.1 step 2a bridge.
    pub fn iabse_2a() -> Result<Self, BridgeError> {
        Self::from_files(&IABSE_2A)
    }

    /// A deck from the texts of a data package.
    pub fn from_files(files: &PackageFiles) -> Result<Self, BridgeError> {
        let nodes = Self::read_nodes(files)?;
        let strip = Self::read_strips(files, &nodes)?;
        let modes = Self::read_modes(files, &nodes)?;
        let s: SectionFile = parse_toml(files.section)?;
        let c = s.package;
        let section = Section {
            chord: s.b,
            air_density: s.rho,
            coefficients: Coefficients {
                drag: c.C_D,
                lift: c.C_L,
                moment: c.C_M,
                drag_slope: c.K_D,
                lift_slope: c.K_L,
                moment_slope: c.K_M,
                outside: false,
            },
        };
        if !(section.chord > 0.0 && section.air_density > 0.0) {
            return Err(data_err(files.section.0, 0, "B and rho must be positive"));
        }
        let w: WindFile = parse_toml(files.wind)?;
        let t = w.turbulence;
        let turbulence = Turbulence {
            intensity: [t.I_u, t.I_w],
            length_scale: [t.L_u, t.L_w],
            decay: [
                Decay {
                    span: w.coherence.C_uy,
                    vertical: w.coherence.C_uz,
                },
                Decay {
                    span: w.coherence.C_wy,
                    vertical: w.coherence.C_wz,
                },
            ],
        };
        Ok(Self {
            nodes,
            strip,
            modes,
            section,
            turbulence,
        })
    }

    fn read_nodes(files: &PackageFiles) -> Result<Vec<Node>, BridgeError> {
        let file = files.nodes.0;
        let nodes: Vec<Node> = csv_rows(files.nodes, &["node", "x_m", "z_m"])?
            .into_iter()
            .map(|(ln, r)| {
                Ok(Node {
                    id: r[0].parse().map_err(|_| {
                        data_err(file, ln, format!("node `{}` is not a number", r[0]))
                    })?,
                    x: num(file, ln, "x_m", &r[1])?,
                    z: num(file, ln, "z_m", &r[2])?,
                })
            })
            .collect::<Result<_, BridgeError>>()?;
        if let Some((i, n)) = nodes.iter().enumerate().find(|(i, n)| n.id != i + 1) {
            return Err(data_err(
                file,
                i + 2,
                format!("node {} out of order (expected {})", n.id, i + 1),
            ));
        }
        if nodes.len() < 2 {
            return Err(data_err(file, 1, "at least two nodes needed"));
        }
        Ok(nodes)
    }

    fn read_strips(files: &PackageFiles, nodes: &[Node]) -> Result<Vec<f64>, BridgeError> {
        let file = files.elements.0;
        let mut strip = vec![0.0; nodes.len()];
        for (ln, r) in csv_rows(files.elements, &["node1", "node2", "length_m"])? {
            let id = |s: &str| -> Result<usize, BridgeError> {
                s.parse::<usize>()
                    .ok()
                    .filter(|&n| n >= 1 && n <= nodes.len())
                    .ok_or_else(|| data_err(file, ln, format!("node `{s}` is not a deck node")))
            };
            let (a, b) = (id(&r[0])?, id(&r[1])?);
            let length = num(file, ln, "length_m", &r[2])?;
            if length <= 0.0 {
                return Err(data_err(
                    file,
                    ln,
                    format!("length_m = {length} must be positive"),
                ));
            }
            strip[a - 1] += 0.5 * length;
            strip[b - 1] += 0.5 * length;
        }
        Ok(strip)
    }

    fn read_modes(files: &PackageFiles, nodes: &[Node]) -> Result<Vec<Mode>, BridgeError> {
        let (mfile, sfile) = (files.modal.0, files.modes.0);
        let mut modes: Vec<Mode> =
            csv_rows(files.modal, &["mode", "f_n_hz", "m_gen", "xi", "character"])?
                .into_iter()
                .enumerate()
                .map(|(i, (ln, r))| {
                    if r[0] != (i + 1).to_string() {
                        return Err(data_err(mfile, ln, format!("mode {} out of order", r[0])));
                    }
                    let m = Mode {
                        frequency: num(mfile, ln, "f_n_hz", &r[1])?,
                        mass: num(mfile, ln, "m_gen", &r[2])?,
                        damping_ratio: num(mfile, ln, "xi", &r[3])?,
                        character: r[4].clone(),
                        shape: vec![[f64::NAN; 3]; nodes.len()],
                    };
                    if !(m.frequency > 0.0 && m.mass > 0.0 && m.damping_ratio >= 0.0) {
                        return Err(data_err(mfile, ln, "need f_n_hz > 0, m_gen > 0, xi >= 0"));
                    }
                    Ok(m)
                })
                .collect::<Result<_, _>>()?;
        for (ln, r) in csv_rows(
            files.modes,
            &["mode", "node", "phi_y", "phi_z", "phi_theta"],
        )? {
            let idx = |s: &str, n: usize, what: &str| {
                s.parse::<usize>()
                    .ok()
                    .filter(|&k| k >= 1 && k <= n)
                    .ok_or_else(|| data_err(sfile, ln, format!("{what} `{s}` unknown")))
            };
            let (m, j) = (
                idx(&r[0], modes.len(), "mode")?,
                idx(&r[1], nodes.len(), "node")?,
            );
            modes[m - 1].shape[j - 1] = [
                num(sfile, ln, "phi_y", &r[2])?,
                num(sfile, ln, "phi_z", &r[3])?,
                num(sfile, ln, "phi_theta", &r[4])?,
            ];
        }
        for (m, mode) in modes.iter().enumerate() {
            if let Some(j) = mode.shape.iter().position(|p| p[0].is_nan()) {
                return Err(data_err(
                    sfile,
                    0,
                    format!("mode {} has no shape at node {}", m + 1, j + 1),
                ));
            }
        }
        Ok(modes)
    }

    /// Index of node number `id` (1-based), or an error naming it.
    pub fn node_index(&self, id: usize) -> Result<usize, BridgeError> {
        if id >= 1 && id <= self.nodes.len() {
            Ok(id - 1)
        } else {
            Err(BridgeError::BadInput(format!(
                "node {id} is not a deck node (1..={})",
                self.nodes.len()
            )))
        }
    }

    /// Keep only the modes numbered in `keep` (1-based, as in the data).
    pub fn with_modes(mut self, keep: &[usize]) -> Result<Self, BridgeError> {
        if let Some(&m) = keep.iter().find(|&&m| m == 0 || m > self.modes.len()) {
            return Err(BridgeError::BadInput(format!(
                "mode {m} does not exist (1..={})",
                self.modes.len()
            )));
        }
        self.modes = keep.iter().map(|&m| self.modes[m - 1].clone()).collect();
        Ok(self)
    }
}
