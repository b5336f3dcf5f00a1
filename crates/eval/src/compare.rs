//! Paired comparison of two runs on the same episodes (`modnav eval compare RUN_A RUN_B`).
//!
//! Episodes are paired by key (`<scene>:<id>`); episodes in only one run are counted and left out.
//! As in the summaries, an episode that could not start is a failure with SPL and SoftSPL 0, and
//! an episode with `d0 = 0` or `d0 = ∞` has no SPL/SoftSPL (left out of those, counted in SR).
//!
//! * **Per run**: SR with its Wilson score interval; SPL and SoftSPL with percentile bootstrap
//!   intervals (both stay inside [0, 1], unlike a normal approximation).
//! * **Paired**: ΔSR, ΔSPL and ΔSoftSPL (B − A) with **paired bootstrap** 95 % intervals: the
//!   paired episodes are resampled with replacement `resamples` times from a seeded generator, the
//!   mean difference taken each time, and the 2.5 % and 97.5 % quantiles of those means reported
//!   (linear interpolation between order statistics, NumPy's default). SPL differences use the
//!   resampled episodes whose SPL is defined in both runs.
//! * **McNemar's exact test** on success: of the discordant pairs, `b` succeeded in A only and `c`
//!   in B only; under "no difference" `b ~ Binomial(b + c, ½)`, and the two-sided p-value is
//!   `min(1, 2·P(X ≤ min(b, c)))`.

use crate::results::{read_results, EpisodeResult};
use crate::stats::MeanCi;
pub use crate::stats::{bootstrap_mean, mcnemar_exact, quantile, Bootstrap};
use crate::EvalError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One run's side of a comparison, over the paired episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    /// The run folder.
    pub run: PathBuf,
    /// Policy names found in the run.
    pub policies: Vec<String>,
    /// Success rate with its Wilson interval.
    pub success: MeanCi,
    /// SPL with its percentile bootstrap interval.
    pub spl: MeanCi,
    /// SoftSPL with its percentile bootstrap interval.
    pub soft_spl: MeanCi,
    /// Paired episodes that could not start in this run (failures).
    pub failed_to_start: usize,
}

/// McNemar's exact test on the success of paired episodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct McNemar {
    /// Pairs where A succeeded and B did not.
    pub a_only: usize,
    /// Pairs where B succeeded and A did not.
    pub b_only: usize,
    /// Two-sided exact p-value.
    pub p_value: f64,
}

/// The paired comparison of run B against run A.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Run A.
    pub a: Side,
    /// Run B.
    pub b: Side,
    /// Episodes in both runs.
    pub paired: usize,
    /// Paired episodes with SPL defined in both runs.
    pub paired_spl: usize,
    /// Episodes only in A.
    pub only_a: usize,
    /// Episodes only in B.
    pub only_b: usize,
    /// Mean success difference B − A with its paired bootstrap interval.
    pub delta_success: MeanCi,
    /// Mean SPL difference B − A with its paired bootstrap interval.
    pub delta_spl: MeanCi,
    /// Mean SoftSPL difference B − A with its paired bootstrap interval.
    pub delta_soft_spl: MeanCi,
    /// McNemar's exact test on success.
    pub mcnemar: McNemar,
    /// The bootstrap used for every interval but SR's.
    pub bootstrap: Bootstrap,
}

/// An episode's success: a failed start is a failure; `None` for a static evaluation.
fn success(r: &EpisodeResult) -> Option<bool> {
    if r.error.is_some() {
        Some(false)
    } else {
        r.success
    }
}

/// An episode's SPL-like value: 0 for a failed start, none where `d0` is 0 or infinite.
fn spl_like(r: &EpisodeResult, v: Option<f64>) -> Option<f64> {
    if r.error.is_some() {
        return Some(0.0);
    }
    r.d0.filter(|d| *d > 0.0).and(v)
}

fn policies(rs: &[EpisodeResult]) -> Vec<String> {
    let mut p: Vec<String> = rs.iter().map(|r| r.policy.clone()).collect();
    p.sort();
    p.dedup();
    p
}

/// Compares the results of runs `a` and `b` (folders holding `results.jsonl`, or the files).
pub fn compare(a: &Path, b: &Path, boot: Bootstrap) -> Result<Comparison, EvalError> {
    let read = |p: &Path| {
        let f = if p.is_dir() { p.join("results.jsonl") } else { p.to_path_buf() };
        if !f.is_file() {
            return Err(EvalError::NoResults(p.to_path_buf()));
        }
        read_results(&f, false)
    };
    let (ra, rb) = (read(a)?, read(b)?);
    compare_results(a, &ra, b, &rb, boot)
}

/// [`compare`] on results already read.
pub fn compare_results(
    a_run: &Path,
    a: &[EpisodeResult],
    b_run: &Path,
    b: &[EpisodeResult],
    boot: Bootstrap,
) -> Result<Comparison, EvalError> {
    let by_key = |rs: &[EpisodeResult], run: &Path| -> Result<BTreeMap<String, EpisodeResult>, EvalError> {
        let mut m = BTreeMap::new();
        for r in rs {
            if success(r).is_none() {
                return Err(EvalError::Incomparable(format!(
                    "{}: episode {} has no success (a static evaluation); compare runs of navigation policies",
                    run.display(),
                    r.key
                )));
            }
            if m.insert(r.key.clone(), r.clone()).is_some() {
                return Err(EvalError::Incomparable(format!("{}: episode {} appears twice", run.display(), r.key)));
            }
        }
        Ok(m)
    };
    let (ma, mb) = (by_key(a, a_run)?, by_key(b, b_run)?);
    let pairs: Vec<(&EpisodeResult, &EpisodeResult)> =
        ma.iter().filter_map(|(k, x)| mb.get(k).map(|y| (x, y))).collect();
    if pairs.is_empty() {
        return Err(EvalError::Incomparable(format!(
            "{} and {} share no episode (keys are <scene>:<episode id>)",
            a_run.display(),
            b_run.display()
        )));
    }
    let only_a = ma.len() - pairs.len();
    let only_b = mb.len() - pairs.len();
    let s = |r: &EpisodeResult| success(r).unwrap_or(false) as u8 as f64;
    let side = |run: &Path, rs: &[EpisodeResult], ep: Vec<&EpisodeResult>, tag: &str| {
        let k = ep.iter().filter(|r| s(r) > 0.0).count();
        Side {
            run: run.to_path_buf(),
            policies: policies(rs),
            success: MeanCi::wilson(k, ep.len()),
            spl: bootstrap_mean(
                &ep.iter().map(|r| spl_like(r, r.spl)).collect::<Vec<_>>(),
                boot,
                &format!("{tag}/spl"),
            ),
            soft_spl: bootstrap_mean(
                &ep.iter().map(|r| spl_like(r, r.soft_spl)).collect::<Vec<_>>(),
                boot,
                &format!("{tag}/soft_spl"),
            ),
            failed_to_start: ep.iter().filter(|r| r.error.is_some()).count(),
        }
    };
    let sa = side(a_run, a, pairs.iter().map(|p| p.0).collect(), "a");
    let sb = side(b_run, b, pairs.iter().map(|p| p.1).collect(), "b");
    let diff = |f: &dyn Fn(&EpisodeResult) -> Option<f64>| -> Vec<Option<f64>> {
        pairs.iter().map(|(x, y)| Some(f(y)? - f(x)?)).collect()
    };
    let d_sr = diff(&|r| Some(s(r)));
    let d_spl = diff(&|r| spl_like(r, r.spl));
    let d_soft = diff(&|r| spl_like(r, r.soft_spl));
    let a_only = pairs.iter().filter(|(x, y)| s(x) > 0.0 && s(y) == 0.0).count();
    let b_only = pairs.iter().filter(|(x, y)| s(x) == 0.0 && s(y) > 0.0).count();
    Ok(Comparison {
        paired: pairs.len(),
        paired_spl: d_spl.iter().flatten().count(),
        only_a,
        only_b,
        delta_success: bootstrap_mean(&d_sr, boot, "delta/success"),
        delta_spl: bootstrap_mean(&d_spl, boot, "delta/spl"),
        delta_soft_spl: bootstrap_mean(&d_soft, boot, "delta/soft_spl"),
        mcnemar: McNemar { a_only, b_only, p_value: mcnemar_exact(a_only, b_only) },
        bootstrap: boot,
        a: sa,
        b: sb,
    })
}

/// The comparison as Markdown, naming the tests it used.
pub fn markdown(c: &Comparison) -> String {
    let pct = |m: &MeanCi| format!("{:.1} [{:.1}, {:.1}]", 100.0 * m.mean, 100.0 * m.lo, 100.0 * m.hi);
    let mut s = String::new();
    let name = |x: &Side| format!("{} ({})", x.run.display(), x.policies.join(", "));
    let _ = writeln!(s, "A = {}\nB = {}\n", name(&c.a), name(&c.b));
    let _ = writeln!(
        s,
        "{} paired episodes ({} with SPL defined in both); {} only in A, {} only in B (left out). Failed starts count as failures: {} in A, {} in B.\n",
        c.paired, c.paired_spl, c.only_a, c.only_b, c.a.failed_to_start, c.b.failed_to_start
    );
    let _ = writeln!(s, "| metric | A | B | B − A (paired bootstrap 95 %) |\n|---|---|---|---|");
    let _ = writeln!(
        s,
        "| SR % (Wilson 95 %) | {} | {} | {} |",
        pct(&c.a.success),
        pct(&c.b.success),
        pct(&c.delta_success)
    );
    let _ = writeln!(s, "| SPL % (bootstrap 95 %) | {} | {} | {} |", pct(&c.a.spl), pct(&c.b.spl), pct(&c.delta_spl));
    let _ = writeln!(
        s,
        "| SoftSPL % (bootstrap 95 %) | {} | {} | {} |",
        pct(&c.a.soft_spl),
        pct(&c.b.soft_spl),
        pct(&c.delta_soft_spl)
    );
    let _ = writeln!(
        s,
        "\nMcNemar's exact test on success: {} episodes succeeded in A only, {} in B only; two-sided p = {:.4}.",
        c.mcnemar.a_only, c.mcnemar.b_only, c.mcnemar.p_value
    );
    let _ = writeln!(
        s,
        "Intervals for SPL, SoftSPL and the differences: percentile bootstrap over episodes (paired for differences), {} resamples, seed {}.",
        c.bootstrap.resamples, c.bootstrap.seed
    );
    s
}
