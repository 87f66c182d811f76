//! B1 lengths [m] of eq. 1-52, per force component, against the mean (slow) angle.

use super::pchip::Pchip;
use crate::dataset::B1Table;

/// B1_y, B1_z, B1_θ [m] as functions of the mean angle [rad].
#[derive(Debug, Clone, PartialEq)]
pub struct B1Lengths {
    ratio: [Pchip; 3],
    chord: f64,
}

impl B1Lengths {
    pub fn from_table(t: &B1Table, chord: f64) -> Self {
        let x: Vec<f64> = t.angle_deg.iter().map(|a| a.to_radians()).collect();
        Self {
            ratio: [
                Pchip::new(x.clone(), t.y.clone()),
                Pchip::new(x.clone(), t.z.clone()),
                Pchip::new(x, t.theta.clone()),
            ],
            chord,
        }
    }

    /// [B1_y, B1_z, B1_θ] in metres at mean angle `angle` [rad]; held at the table ends.
    #[inline]
    pub fn at(&self, angle: f64) -> [f64; 3] {
        let k = self.ratio[0].knots();
        let a = angle.clamp(k[0], k[k.len() - 1]);
        [0, 1, 2].map(|i| self.ratio[i].sample(a).value * self.chord)
    }
}
