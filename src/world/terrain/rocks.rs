//! The Golombek–Rapp rock model: the cumulative fractional area F_k(D) of rocks of diameter ≥ D, the
//! number density n(D) it implies, and its diameter distribution tabulated for drawing (see the
//! generator's derivation in [`generate`](super::generate())).

/// q(k) of the Golombek–Rapp model, 1/m.
pub fn golombek_rapp_q(k: f64) -> f64 {
    1.79 + 0.152 / k
}

/// F_k(D): the cumulative fractional area of rocks of diameter ≥ `d` metres at rock abundance `k`.
pub fn cumulative_area_fraction(k: f64, d: f64) -> f64 {
    k * (-golombek_rapp_q(k) * d).exp()
}

/// n(D): rocks per m² per metre of diameter at diameter `d`.
pub fn number_density(k: f64, d: f64) -> f64 {
    let q = golombek_rapp_q(k);
    4.0 * k * q * (-q * d).exp() / (std::f64::consts::PI * d * d)
}

/// The rock abundance k whose F_k(`d`) is `fraction` (the inverse of [`cumulative_area_fraction`] in k),
/// by bisection over (0, 1); `None` when no k fits.
pub fn abundance_from_fraction(fraction: f64, d: f64) -> Option<f64> {
    let f = |k: f64| cumulative_area_fraction(k, d) - fraction;
    let (mut lo, mut hi) = (1e-6, 1.0);
    if fraction <= 0.0 || f(lo) > 0.0 || f(hi) < 0.0 {
        return None;
    }
    // F_k(d) increases with k: bisect.
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

/// The diameter distribution n(D) on [d_min, d_max], tabulated for drawing by inversion.
#[derive(Clone, Debug)]
pub struct RockSizes {
    d: Vec<f64>,
    cdf: Vec<f64>,
    /// Rocks per m² with a diameter in range.
    pub per_m2: f64,
}

impl RockSizes {
    /// Tabulates n(D) at abundance `k` on [`d_min`, `d_max`] (on a geometric grid of 4,096 points, where
    /// the density's curvature is).
    pub fn new(k: f64, d_min: f64, d_max: f64) -> Self {
        let n = 4096;
        let ratio = (d_max / d_min).powf(1.0 / (n - 1) as f64);
        let d: Vec<f64> = (0..n).map(|i| d_min * ratio.powi(i as i32)).collect();
        let mut cdf = vec![0.0; n];
        for i in 1..n {
            // Trapezoids on the geometric grid.
            cdf[i] = cdf[i - 1] + 0.5 * (number_density(k, d[i - 1]) + number_density(k, d[i])) * (d[i] - d[i - 1]);
        }
        let per_m2 = cdf[n - 1];
        Self { d, cdf, per_m2 }
    }

    /// The diameter at cumulative share `u` ∈ [0, 1).
    pub fn quantile(&self, u: f64) -> f64 {
        let target = u * self.per_m2;
        let i = self.cdf.partition_point(|&c| c < target).clamp(1, self.d.len() - 1);
        let (c0, c1) = (self.cdf[i - 1], self.cdf[i]);
        let t = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
        self.d[i - 1] + t * (self.d[i] - self.d[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_table_integrates_the_density() {
        let sizes = RockSizes::new(0.15, 0.5, 4.0);
        // A fine midpoint rule as the reference.
        let steps = 200_000;
        let dd = 3.5 / steps as f64;
        let n: f64 = (0..steps).map(|i| number_density(0.15, 0.5 + (i as f64 + 0.5) * dd) * dd).sum();
        assert!((sizes.per_m2 - n).abs() / n < 1e-3, "{} vs {n}", sizes.per_m2);
        assert!((sizes.quantile(0.0) - 0.5).abs() < 1e-9);
        // The share of rocks of 1 m and more, from the same reference: its quantile is 1 m.
        let above: f64 = (0..steps)
            .map(|i| 0.5 + (i as f64 + 0.5) * dd)
            .filter(|&d| d >= 1.0)
            .map(|d| number_density(0.15, d) * dd)
            .sum::<f64>()
            / n;
        assert!((sizes.quantile(1.0 - above) - 1.0).abs() < 0.01, "{}", sizes.quantile(1.0 - above));
        assert!(sizes.quantile(0.5) < 0.8, "most rocks are small");
    }

    #[test]
    fn abundance_inverts_the_cumulative_fraction() {
        for k in [0.02, 0.05, 0.15, 0.19] {
            let f = cumulative_area_fraction(k, 0.5);
            assert!((abundance_from_fraction(f, 0.5).unwrap() - k).abs() < 1e-6);
        }
    }
}
