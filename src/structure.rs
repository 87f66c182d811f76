//! Sectional structure: diagonal mass, damping and stiffness from modal parameters
//! (model-spec §3): M_s = diag(m, m, I)·L, K_s = M_s ω², R_s = 2ξ M_s ω.

use crate::config::StructureConfig;

/// The 3-DOF (y, z, θ) structure of one section of length L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Structure {
    /// Modal masses [kg, kg, kg m²] on length L.
    pub mass: [f64; 3],
    /// Viscous damping [N s/m, N s/m, N m s/rad].
    pub damping: [f64; 3],
    /// Stiffness [N/m, N/m, N m/rad].
    pub stiffness: [f64; 3],
    /// Restrained DOFs (held at the rest position).
    pub restrained: [bool; 3],
    /// Rest position in still air [m, m, rad] (the mounting angle in θ).
    pub rest: [f64; 3],
}

impl Structure {
    /// From the modal parameters of a configuration and the section length L \[m\].
    pub fn from_config(cfg: &StructureConfig, length: f64) -> Self {
        let mass = [cfg.mass * length, cfg.mass * length, cfg.inertia * length];
        let freq = cfg.frequency.as_array();
        let zeta = cfg.damping_ratio.as_array();
        let omega = freq.map(|f| std::f64::consts::TAU * f);
        Self {
            mass,
            damping: [0, 1, 2].map(|i| 2.0 * zeta[i] * mass[i] * omega[i]),
            stiffness: [0, 1, 2].map(|i| mass[i] * omega[i] * omega[i]),
            restrained: cfg.restrained.as_array(),
            rest: [0.0, 0.0, cfg.mounting_angle_deg.to_radians()],
        }
    }

    /// Elastic + viscous restoring force K (x − x_rest) + R ẋ.
    #[inline]
    pub fn restoring(&self, disp: &[f64; 3], vel: &[f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| self.stiffness[i] * (disp[i] - self.rest[i]) + self.damping[i] * vel[i])
    }

    /// Mechanical energy ½ẋᵀMẋ + ½(x − x_rest)ᵀK(x − x_rest) \[J\].
    pub fn energy(&self, disp: &[f64; 3], vel: &[f64; 3]) -> f64 {
        (0..3)
            .map(|i| {
                0.5 * (self.mass[i] * vel[i] * vel[i]
                    + self.stiffness[i] * (disp[i] - self.rest[i]).powi(2))
            })
            .sum()
    }
}
