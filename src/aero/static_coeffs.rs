//! Static coefficients C_D, C_L, C_M(α) [-] and their slopes K_D, K_L, K_M [1/rad], from a
//! dataset table by PCHIP; optionally linearised about one angle (`aero.static.linearized`).

use super::pchip::PchipSet;
use crate::dataset::StaticTable;

/// Coefficients and slopes at one angle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    pub drag: f64,
    pub lift: f64,
    pub moment: f64,
    /// dC_D/dα [1/rad]
    pub drag_slope: f64,
    /// dC_L/dα [1/rad]
    pub lift_slope: f64,
    /// dC_M/dα [1/rad]
    pub moment_slope: f64,
    /// The angle was outside the table (end slope held).
    pub outside: bool,
}

const DRAG: usize = 0;
const LIFT: usize = 1;
const MOMENT: usize = 2;

/// Static coefficient curves against the angle of attack \[rad\].
#[derive(Debug, Clone, PartialEq)]
pub struct StaticCoefficients {
    /// C_D, C_L, C_M on the table's angles.
    curves: PchipSet<3>,
    /// When set, the curves are replaced by their tangents at this angle [rad].
    linear_about: Option<(f64, Coefficients)>,
    range: (f64, f64),
}

impl StaticCoefficients {
    pub fn from_table(t: &StaticTable) -> Self {
        let x: Vec<f64> = t.angle_deg.iter().map(|a| a.to_radians()).collect();
        let range = (x[0], x[x.len() - 1]);
        Self {
            curves: PchipSet::new(x, [t.drag.clone(), t.lift.clone(), t.moment.clone()]),
            linear_about: None,
            range,
        }
    }

    /// Table range \[rad\].
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// Replace the curves by their tangents at `angle` \[rad\].
    pub fn linearize_about(&mut self, angle: f64) {
        self.linear_about = None;
        self.linear_about = Some((angle, self.at(angle)));
    }

    pub fn is_linearized(&self) -> bool {
        self.linear_about.is_some()
    }

    /// (C_D, C_L, outside the table) at `alpha` \[rad\]: the force components' share of
    /// [`Self::at`], two curve look-ups instead of three.
    #[inline]
    pub fn drag_lift(&self, alpha: f64) -> (f64, f64, bool) {
        if let Some(c) = self.tangent(alpha) {
            return (c.drag, c.lift, c.outside);
        }
        let at = self.curves.locate(alpha);
        (
            self.curves.value_at(&at, DRAG),
            self.curves.value_at(&at, LIFT),
            at.outside,
        )
    }

    /// (C_M, outside the table) at `alpha` \[rad\]: one curve look-up.
    #[inline]
    pub fn moment(&self, alpha: f64) -> (f64, bool) {
        if let Some(c) = self.tangent(alpha) {
            return (c.moment, c.outside);
        }
        let at = self.curves.locate(alpha);
        (self.curves.value_at(&at, MOMENT), at.outside)
    }

    /// [`Self::drag_lift`]'s (C_D, C_L) at `L` angles \[rad\], the look-ups in lanes.
    #[inline(always)]
    pub fn drag_lift_lanes<const L: usize>(&self, alpha: &[f64; L]) -> [[f64; L]; 2] {
        if self.linear_about.is_some() {
            let c = alpha.map(|a| self.drag_lift(a));
            return [c.map(|c| c.0), c.map(|c| c.1)];
        }
        let values = self.curves.values_lanes(alpha);
        [values[DRAG], values[LIFT]]
    }

    /// [`Self::moment`]'s C_M at `L` angles \[rad\], the look-up in lanes.
    #[inline(always)]
    pub fn moment_lanes<const L: usize>(&self, alpha: &[f64; L]) -> [f64; L] {
        if self.linear_about.is_some() {
            return alpha.map(|a| self.moment(a).0);
        }
        self.curves.values_lanes(alpha)[MOMENT]
    }

    /// Whether each of `L` angles \[rad\] is outside the table: the `outside` of
    /// [`Self::drag_lift`] and [`Self::moment`] (NaN outside for the curves, inside for their
    /// tangents).
    pub fn outside_lanes<const L: usize>(&self, alpha: &[f64; L]) -> [bool; L] {
        let (first, last) = self.range;
        let linear = self.linear_about.is_some();
        alpha.map(|a| {
            if linear {
                a < first || a > last
            } else {
                !(a >= first && a <= last)
            }
        })
    }

    /// The tangents' coefficients at `alpha` [rad] when the curves are linearised.
    #[inline]
    fn tangent(&self, alpha: f64) -> Option<Coefficients> {
        self.linear_about.map(|(a0, c0)| {
            let d = alpha - a0;
            Coefficients {
                drag: c0.drag + c0.drag_slope * d,
                lift: c0.lift + c0.lift_slope * d,
                moment: c0.moment + c0.moment_slope * d,
                outside: alpha < self.range.0 || alpha > self.range.1,
                ..c0
            }
        })
    }

    /// Coefficients at angle of attack `alpha` \[rad\].
    #[inline]
    pub fn at(&self, alpha: f64) -> Coefficients {
        if let Some(c) = self.tangent(alpha) {
            return c;
        }
        let [d, l, m] = [DRAG, LIFT, MOMENT].map(|k| self.curves.sample(alpha, k));
        Coefficients {
            drag: d.value,
            lift: l.value,
            moment: m.value,
            drag_slope: d.slope,
            lift_slope: l.slope,
            moment_slope: m.slope,
            outside: d.outside,
        }
    }
}
