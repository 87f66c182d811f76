//! Monotone piecewise-cubic Hermite interpolation (PCHIP, Fritsch–Carlson slopes) with
//! analytic derivatives. Outside the table the end slope is held (linear extrapolation) and
//! the caller is told, so runs can count excursions.

/// A PCHIP interpolant of y(x) on strictly increasing knots.
#[derive(Debug, Clone, PartialEq)]
pub struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    slope: Vec<f64>,
}

/// Value, slope and whether the abscissa was outside the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub value: f64,
    pub slope: f64,
    pub outside: bool,
}

impl Pchip {
    /// Build from knots (strictly increasing, checked by the dataset layer) and values.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        assert!(
            x.len() == y.len() && x.len() >= 2,
            "PCHIP needs matching knots and values, at least 2"
        );
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut slope = vec![0.0; n];
        if n == 2 {
            slope = vec![delta[0]; 2];
        } else {
            for i in 1..n - 1 {
                if delta[i - 1] * delta[i] > 0.0 {
                    let w1 = 2.0 * h[i] + h[i - 1];
                    let w2 = h[i] + 2.0 * h[i - 1];
                    slope[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
                }
            }
            slope[0] = end_slope(h[0], h[1], delta[0], delta[1]);
            slope[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        Self { x, y, slope }
    }

    /// Knots of the table.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// Evaluate value and slope at `xq`.
    #[inline]
    pub fn sample(&self, xq: f64) -> Sample {
        let n = self.x.len();
        if xq < self.x[0] {
            return Sample {
                value: self.y[0] + self.slope[0] * (xq - self.x[0]),
                slope: self.slope[0],
                outside: true,
            };
        }
        if xq > self.x[n - 1] {
            let s = self.slope[n - 1];
            return Sample {
                value: self.y[n - 1] + s * (xq - self.x[n - 1]),
                slope: s,
                outside: true,
            };
        }
        // binary search for the interval
        let i = match self
            .x
            .binary_search_by(|v| v.partial_cmp(&xq).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(k) => k.min(n - 2),
            Err(k) => (k - 1).min(n - 2),
        };
        let h = self.x[i + 1] - self.x[i];
        let t = (xq - self.x[i]) / h;
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.slope[i], self.slope[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let value = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1;
        let d00 = 6.0 * t2 - 6.0 * t;
        let d10 = 3.0 * t2 - 4.0 * t + 1.0;
        let d01 = -6.0 * t2 + 6.0 * t;
        let d11 = 3.0 * t2 - 2.0 * t;
        let slope = (d00 * y0 + d01 * y1) / h + d10 * m0 + d11 * m1;
        Sample {
            value,
            slope,
            outside: false,
        }
    }
}

/// Three-point end slope, limited to keep the shape (Fritsch–Carlson / scipy's rule).
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if d.signum() != d0.signum() {
        0.0
    } else if d0.signum() != d1.signum() && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_knots_and_cubic_slope_is_consistent() {
        let p = Pchip::new(vec![0.0, 1.0, 2.5, 4.0], vec![0.0, 1.0, 1.5, 3.0]);
        for (x, y) in [(0.0, 0.0), (1.0, 1.0), (2.5, 1.5), (4.0, 3.0)] {
            assert!((p.sample(x).value - y).abs() < 1e-14);
        }
        // analytic slope equals a central difference of the value (truncation O(h²) ~ 1e-10)
        for &x in &[0.3, 1.7, 3.1] {
            let h = 1e-6;
            let fd = (p.sample(x + h).value - p.sample(x - h).value) / (2.0 * h);
            assert!((fd - p.sample(x).slope).abs() < 1e-7, "x={x}");
        }
    }

    #[test]
    fn monotone_data_give_monotone_interpolant_and_linear_extrapolation() {
        let p = Pchip::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 0.1, 2.0, 2.05]);
        let mut last = f64::NEG_INFINITY;
        for k in 0..=300 {
            let v = p.sample(k as f64 * 0.01).value;
            assert!(v >= last - 1e-15);
            last = v;
        }
        let s = p.sample(4.0);
        assert!(s.outside);
        assert!((s.value - (2.05 + s.slope)).abs() < 1e-12);
    }
}
