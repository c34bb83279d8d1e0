//! Statistics helpers for checking noise models: mean, standard deviation, correlation, Allan deviation.
//!
//! Used by the sensor tests and available to the CLI (`quadest imu` output analysis).

/// Arithmetic mean of `x` (`None` when empty).
pub fn mean(x: &[f64]) -> Option<f64> {
    if x.is_empty() { None } else { Some(x.iter().sum::<f64>() / x.len() as f64) }
}

/// Sample standard deviation of `x` with the `n − 1` denominator (`None` with fewer than two values).
pub fn std_dev(x: &[f64]) -> Option<f64> {
    let m = mean(x)?;
    if x.len() < 2 {
        return None;
    }
    Some((x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

/// Pearson correlation coefficient of two equally long series (`None` if lengths differ or a series is constant).
pub fn correlation(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() {
        return None;
    }
    let (mx, my) = (mean(x)?, mean(y)?);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx > 0.0 && syy > 0.0 { Some(sxy / (sxx * syy).sqrt()) } else { None }
}

/// Overlapping Allan deviation of the rate series `rate` sampled every `sample_period_s`, at cluster time
/// `τ = cluster_size · sample_period_s` (IEEE Std 952 estimator, computed from cumulative sums in O(n)).
///
/// `None` when the series is shorter than `2 · cluster_size + 1` or `cluster_size` is zero. For white rate noise
/// of **one-sided** density `N` (units/√Hz, the datasheet convention: RMS = `N √bandwidth`) the result is
/// `N / √(2τ)`, i.e. an angle random walk coefficient (IEEE, two-sided) of `N / √2`.
pub fn allan_deviation(rate: &[f64], sample_period_s: f64, cluster_size: usize) -> Option<f64> {
    let m = cluster_size;
    let n = rate.len();
    if m == 0 || n < 2 * m + 1 {
        return None;
    }
    // Angle θ_k = Σ_{i<k} ω_i T; σ²(τ) = Σ (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2 τ² (n − 2m + 1)) over k.
    let mut theta = Vec::with_capacity(n + 1);
    theta.push(0.0);
    let mut acc = 0.0;
    for w in rate {
        acc += w * sample_period_s;
        theta.push(acc);
    }
    let tau = m as f64 * sample_period_s;
    let terms = n + 1 - 2 * m;
    let mut sum = 0.0;
    for k in 0..terms {
        let d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
        sum += d * d;
    }
    Some((sum / (2.0 * tau * tau * terms as f64)).sqrt())
}

/// The Allan deviation's maximum, relative to the process standard deviation, of a first-order Gauss–Markov
/// process (reached at `τ ≈ 1.89 T_c`): used to scale the bias-instability model.
///
/// `σ_A²(τ)/σ² = (2u − 3 + 4e^(−u) − e^(−2u)) / u²` with `u = τ/T_c`; maximised by golden-section search.
pub fn gauss_markov_allan_peak_ratio() -> f64 {
    let f = |u: f64| ((2.0 * u - 3.0 + 4.0 * (-u).exp() - (-2.0 * u).exp()) / (u * u)).sqrt();
    let (mut a, mut b) = (0.5_f64, 5.0_f64);
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}

/// Ratio of the Allan deviation floor to the bias-instability coefficient `B` of flicker noise,
/// `√(2 ln 2 / π) ≈ 0.664` (IEEE Std 952).
pub const FLICKER_FLOOR_RATIO: f64 = 0.664_282_470_267_960_1;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_markov_peak_is_where_the_literature_puts_it() {
        let r = gauss_markov_allan_peak_ratio();
        assert!((r - 0.6175).abs() < 2e-3, "{r}");
        assert!((FLICKER_FLOOR_RATIO - (2.0 * std::f64::consts::LN_2 / std::f64::consts::PI).sqrt()).abs() < 1e-7);
    }

    #[test]
    fn allan_deviation_of_a_ramp_free_constant_is_zero() {
        let x = vec![3.0; 100];
        assert!(allan_deviation(&x, 0.01, 10).unwrap() < 1e-12);
        assert!(allan_deviation(&x, 0.01, 60).is_none());
        assert!((std_dev(&[1.0, 3.0]).unwrap() - 2.0_f64.sqrt()).abs() < 1e-12);
    }
}
