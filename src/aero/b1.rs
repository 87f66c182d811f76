//! B1 lengths [m] of eq. 1-52, per force component, against the mean (slow) angle.

use super::pchip::PchipSet;
use crate::dataset::B1Table;

/// B1_y, B1_z, B1_θ \[m\] as functions of the mean angle \[rad\].
#[derive(Debug, Clone, PartialEq)]
pub struct B1Lengths {
    /// B1_y/B, B1_z/B, B1_θ/B [-] against the mean angle [rad].
    ratio: PchipSet<3>,
    chord: f64,
}

impl B1Lengths {
    pub fn from_table(t: &B1Table, chord: f64) -> Self {
        let x: Vec<f64> = t.angle_deg.iter().map(|a| a.to_radians()).collect();
        Self {
            ratio: PchipSet::new(x, [t.y.clone(), t.z.clone(), t.theta.clone()]),
            chord,
        }
    }

    /// [B1_y, B1_z, B1_θ] in metres at mean angle `angle` \[rad\]; held at the table ends.
    #[inline]
    pub fn at(&self, angle: f64) -> [f64; 3] {
        let k = self.ratio.knots();
        let at = self.ratio.locate(angle.clamp(k[0], k[k.len() - 1]));
        [0, 1, 2].map(|i| self.ratio.value_at(&at, i) * self.chord)
    }

    /// [`Self::at`] at `L` mean angles \[rad\], the look-ups in lanes: `[component][lane]`.
    #[inline(always)]
    pub fn at_lanes<const L: usize>(&self, angle: &[f64; L]) -> [[f64; L]; 3] {
        let k = self.ratio.knots();
        let (lo, hi) = (k[0], k[k.len() - 1]);
        let mut clamped = *angle;
        for a in &mut clamped {
            *a = a.clamp(lo, hi);
        }
        let mut lengths = self.ratio.values_lanes(&clamped);
        for ratio in &mut lengths {
            for r in ratio {
                *r *= self.chord;
            }
        }
        lengths
    }
}
