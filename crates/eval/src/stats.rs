//! The statistics the reports use: means with 95 % intervals — Wilson's score interval for rates,
//! the percentile bootstrap for bounded means such as SPL (both stay inside the metric's range),
//! the normal approximation for unbounded ones (distances, steps) — and McNemar's exact test.

use modnav_core::Rng;
use serde::Serialize;

/// A mean with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanCi {
    /// The mean.
    pub mean: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl MeanCi {
    /// Mean ± 1.96·s/√n (NaN for no values).
    pub fn normal(values: &[f64]) -> Self {
        let n = values.len() as f64;
        if values.is_empty() {
            return Self { mean: f64::NAN, lo: f64::NAN, hi: f64::NAN };
        }
        let mean = values.iter().sum::<f64>() / n;
        let var =
            if values.len() > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
        let h = 1.96 * (var / n).sqrt();
        Self { mean, lo: mean - h, hi: mean + h }
    }

    /// The Wilson score interval of `k` successes in `n` trials.
    pub fn wilson(k: usize, n: usize) -> Self {
        if n == 0 {
            return Self { mean: f64::NAN, lo: f64::NAN, hi: f64::NAN };
        }
        let (z, nf) = (1.96f64, n as f64);
        let p = k as f64 / nf;
        let denom = 1.0 + z * z / nf;
        let centre = (p + z * z / (2.0 * nf)) / denom;
        let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
        Self { mean: p, lo: (centre - half).max(0.0), hi: (centre + half).min(1.0) }
    }
}

/// Bootstrap settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bootstrap {
    /// Resamples drawn.
    pub resamples: usize,
    /// Seed of the resampling generator.
    pub seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self { resamples: 10_000, seed: 0 }
    }
}

/// The `q` quantile of sorted `v`, interpolating linearly between order statistics (NumPy's
/// default, "type 7").
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = q * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 >= sorted.len() {
        sorted[sorted.len() - 1]
    } else {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    }
}

/// Means of `values` over `b.resamples` bootstrap resamples (with replacement), sorted.
fn resampled_means(values: &[Option<f64>], b: Bootstrap, stream: &str) -> Vec<f64> {
    let n = values.len();
    let mut rng = Rng::stream(b.seed, stream);
    let mut means = Vec::with_capacity(b.resamples);
    if n == 0 {
        return means;
    }
    for _ in 0..b.resamples {
        let (mut s, mut k) = (0.0, 0usize);
        for _ in 0..n {
            if let Some(v) = values[rng.below(n)] {
                s += v;
                k += 1;
            }
        }
        if k > 0 {
            means.push(s / k as f64);
        }
    }
    means.sort_by(f64::total_cmp);
    means
}

/// The mean of the defined `values` with the percentile bootstrap 95 % interval.
pub fn bootstrap_mean(values: &[Option<f64>], b: Bootstrap, stream: &str) -> MeanCi {
    let defined: Vec<f64> = values.iter().flatten().copied().collect();
    if defined.is_empty() {
        return MeanCi { mean: f64::NAN, lo: f64::NAN, hi: f64::NAN };
    }
    let mean = defined.iter().sum::<f64>() / defined.len() as f64;
    let means = resampled_means(values, b, stream);
    MeanCi { mean, lo: quantile(&means, 0.025), hi: quantile(&means, 0.975) }
}

/// McNemar's exact two-sided p-value for `b` and `c` discordant pairs.
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    // P(X ≤ min(b, c)) for X ~ Binomial(n, ½), summed in log space (n may be large).
    let ln_fact = |k: usize| (1..=k).map(|i| (i as f64).ln()).sum::<f64>();
    let ln_n = ln_fact(n);
    let terms: Vec<f64> =
        (0..=b.min(c)).map(|i| ln_n - ln_fact(i) - ln_fact(n - i) - n as f64 * std::f64::consts::LN_2).collect();
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = top.exp() * terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    (2.0 * tail).min(1.0)
}
