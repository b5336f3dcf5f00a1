//! `eval compare` on hand-built result files: McNemar's exact test against hand values and a
//! brute-force enumeration of every outcome, the paired bootstrap against the exact bootstrap
//! distribution (every resample enumerated), pairing by key, failed starts as failures, d0 = 0/∞
//! left out of SPL, intervals inside [0, 1], determinism by seed.

use modnav_eval::compare::{bootstrap_mean, compare, mcnemar_exact, quantile, Bootstrap};
use modnav_eval::results::{write_results, EpisodeResult, Timing};
use std::path::Path;

fn ep(key: &str, success: bool, spl: f64, d0: Option<f64>) -> EpisodeResult {
    EpisodeResult {
        key: key.into(),
        episode_id: key.rsplit(':').next().unwrap().into(),
        scene_id: "s".into(),
        category: "c".into(),
        policy: "p".into(),
        success: Some(success),
        spl: Some(spl),
        soft_spl: Some(spl),
        distance_to_goal: Some(if success { 0.05 } else { 2.0 }),
        d0,
        steps: 10,
        path_length: 3.0,
        collisions: 0,
        wall_time_s: 0.0,
        timing: Timing::default(),
        error: None,
        map_bytes: None,
        stop_called: Some(success),
        final_position: None,
        static_eval: None,
        agent_error: None,
        diagnostics: None,
        actions: None,
    }
}

fn failed_start(key: &str) -> EpisodeResult {
    EpisodeResult {
        success: None,
        spl: None,
        soft_spl: None,
        distance_to_goal: None,
        d0: None,
        stop_called: None,
        error: Some("scene `x`: not found".into()),
        ..ep(key, false, 0.0, None)
    }
}

fn write(dir: &Path, name: &str, rs: &[EpisodeResult]) -> std::path::PathBuf {
    let d = dir.join(name);
    std::fs::create_dir_all(&d).unwrap();
    write_results(&d.join("results.jsonl"), rs).unwrap();
    d
}

/// P(X ≤ k) for X ~ Binomial(n, ½) by counting every one of the 2ⁿ outcomes.
fn brute_mcnemar(b: usize, c: usize) -> f64 {
    let n = b + c;
    let k = b.min(c);
    let tail = (0u32..(1 << n)).filter(|m| m.count_ones() as usize <= k).count() as f64 / (1u64 << n) as f64;
    (2.0 * tail).min(1.0)
}

#[test]
fn mcnemar_matches_hand_values_and_brute_force() {
    // Hand: b = 1, c = 6 → n = 7, P(X ≤ 1) = (1 + 7)/128 → p = 16/128 = 0.125.
    assert!((mcnemar_exact(1, 6) - 0.125).abs() < 1e-12);
    // Hand: b = 2, c = 10 → (1 + 12 + 66)/4096 · 2 = 158/4096.
    assert!((mcnemar_exact(10, 2) - 158.0 / 4096.0).abs() < 1e-12);
    assert_eq!(mcnemar_exact(0, 0), 1.0);
    assert_eq!(mcnemar_exact(5, 5), 1.0);
    for b in 0..9 {
        for c in 0..9 {
            let (x, y) = (mcnemar_exact(b, c), brute_mcnemar(b, c));
            assert!((x - y).abs() < 1e-12, "b {b} c {c}: {x} vs {y}");
        }
    }
    // Large n stays finite and symmetric (log-space sums).
    let p = mcnemar_exact(400, 460);
    assert!(p > 0.0 && p < 1.0 && (p - mcnemar_exact(460, 400)).abs() < 1e-12, "{p}");
}

/// Every one of the nⁿ resamples of `v`, each equally likely: their means, sorted.
fn exact_bootstrap(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let total = n.pow(n as u32);
    let mut means: Vec<f64> = (0..total)
        .map(|mut m| {
            let mut s = 0.0;
            for _ in 0..n {
                s += v[m % n];
                m /= n;
            }
            s / n as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    means
}

#[test]
fn bootstrap_interval_matches_the_exact_bootstrap_distribution() {
    let v = [0.0, 1.0, 1.0, 0.25, 0.6, 0.9];
    let exact = exact_bootstrap(&v);
    let (lo, hi) = (quantile(&exact, 0.025), quantile(&exact, 0.975));
    let m = bootstrap_mean(&v.map(Some), Bootstrap { resamples: 40_000, seed: 3 }, "t");
    assert!((m.mean - v.iter().sum::<f64>() / 6.0).abs() < 1e-12);
    // 40,000 resamples put the percentiles within a few hundredths of the exact ones (the exact
    // distribution's mass near each quantile is ~0.9 %/0.01, so sampling error is ~0.01).
    assert!((m.lo - lo).abs() < 0.02 && (m.hi - hi).abs() < 0.02, "{m:?} vs exact [{lo}, {hi}]");
    // The same seed gives the same interval; another seed a slightly different one.
    let again = bootstrap_mean(&v.map(Some), Bootstrap { resamples: 40_000, seed: 3 }, "t");
    assert_eq!(m, again);
    // Hand: quantile interpolation (NumPy's default) on 5 values.
    assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.25), 2.0);
    assert!((quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.975) - 4.9).abs() < 1e-12);
}

#[test]
fn runs_pair_by_key_and_count_every_episode() {
    let dir = tempfile::tempdir().unwrap();
    // A: 10 episodes, 4 successes; B: the same 10 plus one A lacks, and A's "s:9" failed to start.
    let mut a: Vec<EpisodeResult> =
        (0..9).map(|i| ep(&format!("s:{i}"), i < 4, if i < 4 { 0.5 } else { 0.0 }, Some(4.0))).collect();
    a.push(failed_start("s:9"));
    a.push(ep("s:only-a", true, 1.0, Some(2.0)));
    // B succeeds on 0..8 (so A-only successes: none; B-only: 4..8 = 4, plus s:9 = 5).
    let mut b: Vec<EpisodeResult> = (0..10).map(|i| ep(&format!("s:{i}"), i < 8 || i == 9, 0.8, Some(4.0))).collect();
    // One episode with d0 = 0 in B: no SPL, left out of the SPL pairs; still a success.
    b[2] = ep("s:2", true, 1.0, Some(0.0));
    b.push(ep("s:only-b", false, 0.0, Some(3.0)));
    b.push(ep("s:only-b2", false, 0.0, Some(3.0)));
    let (ra, rb) = (write(dir.path(), "a", &a), write(dir.path(), "b", &b));
    let c = compare(&ra, &rb, Bootstrap { resamples: 5000, seed: 1 }).unwrap();
    assert_eq!((c.paired, c.only_a, c.only_b), (10, 1, 2));
    assert_eq!(c.paired_spl, 9, "s:2 has d0 = 0 in B");
    assert_eq!((c.a.failed_to_start, c.b.failed_to_start), (1, 0));
    // By hand: SR A = 4/10, B = 9/10; ΔSR = 0.5; discordant 0 vs 5 → p = 2/32.
    assert!((c.a.success.mean - 0.4).abs() < 1e-12 && (c.b.success.mean - 0.9).abs() < 1e-12);
    assert!((c.delta_success.mean - 0.5).abs() < 1e-12, "{:?}", c.delta_success);
    assert_eq!((c.mcnemar.a_only, c.mcnemar.b_only), (0, 5));
    assert!((c.mcnemar.p_value - 0.0625).abs() < 1e-12);
    // SPL by hand: A over its 10 episodes = 4·0.5/10 (the failed start counts 0); the differences
    // over the 9 pairs defined in both (s:2 out): A's values there sum to 3·0.5, B's are 0.8, so
    // Δ = 0.8 − 1.5/9.
    assert!((c.a.spl.mean - 0.2).abs() < 1e-12, "{:?}", c.a.spl);
    assert!((c.delta_spl.mean - (0.8 - 1.5 / 9.0)).abs() < 1e-12, "{:?}", c.delta_spl);
    // Intervals are ordered around the mean and bounded metrics stay inside [0, 1].
    for m in [c.a.success, c.b.success, c.a.spl, c.b.spl, c.a.soft_spl, c.b.soft_spl] {
        assert!(0.0 <= m.lo && m.lo <= m.mean && m.mean <= m.hi && m.hi <= 1.0, "{m:?}");
    }
    assert!(c.delta_success.lo <= 0.5 && 0.5 <= c.delta_success.hi && c.delta_success.lo > 0.0);
    // The Markdown names the tests; the same seed gives the same comparison.
    let md = modnav_eval::compare::markdown(&c);
    assert!(
        md.contains("McNemar's exact test") && md.contains("paired bootstrap") && md.contains("5000 resamples, seed 1"),
        "{md}"
    );
    assert_eq!(c, compare(&ra, &rb, Bootstrap { resamples: 5000, seed: 1 }).unwrap());
}

#[test]
fn incomparable_runs_are_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a", &[ep("s:0", true, 1.0, Some(1.0))]);
    let b = write(dir.path(), "b", &[ep("t:0", true, 1.0, Some(1.0))]);
    let e = compare(&a, &b, Bootstrap::default()).unwrap_err().to_string();
    assert!(e.contains("share no episode"), "{e}");
    let e = compare(&a, &dir.path().join("missing"), Bootstrap::default()).unwrap_err().to_string();
    assert!(e.contains("missing") && e.contains("results.jsonl"), "{e}");
    let mut st = ep("s:0", false, 0.0, Some(1.0));
    st.success = None;
    let s = write(dir.path(), "static", &[st]);
    let e = compare(&a, &s, Bootstrap::default()).unwrap_err().to_string();
    assert!(e.contains("static evaluation") && e.contains("s:0"), "{e}");
}
