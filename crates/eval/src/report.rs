//! Summaries of `results.jsonl`: means with 95 % confidence intervals, overall and per category,
//! as `summary.json`, `summary.csv` and `summary.md`; and merging shard outputs.
//!
//! Every episode counts: one that could not start (recorded with its reason) is a failure in SR,
//! SPL and SoftSPL, as habitat-lab, which runs every episode, would score an agent that never
//! moves; the summary says how many ran, how many failed to start and why. Episodes whose d0 is 0
//! (habitat-lab's SPL raises ZeroDivisionError) or infinite (its SPL is NaN) are counted, named
//! and left out of the SPL and SoftSPL means, never folded in silently; they count in SR.
//!
//! Intervals (`stats`): Wilson score interval for the success rate (a proportion; well behaved at
//! 0 % and 100 %), percentile bootstrap (10,000 resamples, seed 0) for SPL and SoftSPL (bounded:
//! the interval stays inside [0, 1]), normal approximation `mean ± 1.96·s/√n` (sample standard
//! deviation) for DistanceToGoal and steps. An infinite final DistanceToGoal (unreachable) is left out of the DTG
//! mean.

use crate::results::{read_results, write_results, EpisodeResult, StaticEval, StaticTop, STATIC_KS, STATIC_THRESHOLDS};
use crate::stats::Bootstrap;
pub use crate::stats::MeanCi;
use crate::EvalError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A mean in [0, 1] with its percentile bootstrap interval (10,000 resamples, seed 0).
fn bounded(values: &[f64], stream: &str) -> MeanCi {
    let v: Vec<Option<f64>> = values.iter().map(|x| Some(*x)).collect();
    crate::stats::bootstrap_mean(&v, Bootstrap::default(), stream)
}

/// Aggregates over a set of episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    /// Every episode of the set (ran or not).
    pub episodes: usize,
    /// Episodes that ran.
    pub ran: usize,
    /// Episodes that could not start (recorded with their reason; failures in SR/SPL).
    pub errors: usize,
    /// Episodes that ran with d0 = 0 (left out of the SPL/SoftSPL means).
    pub d0_zero: usize,
    /// Episodes that ran with d0 = ∞, the goal unreachable (left out of the SPL/SoftSPL means).
    pub d0_unreachable: usize,
    /// Success rate.
    pub success: MeanCi,
    /// SPL.
    pub spl: MeanCi,
    /// SoftSPL.
    pub soft_spl: MeanCi,
    /// Final DistanceToGoal, metres (finite values only).
    pub distance_to_goal: MeanCi,
    /// Steps.
    pub steps: MeanCi,
}

impl Stats {
    fn of(rs: &[&EpisodeResult]) -> Self {
        let ok: Vec<&&EpisodeResult> = rs.iter().filter(|r| r.error.is_none()).collect();
        let failed = rs.len() - ok.len();
        let col = |f: &dyn Fn(&EpisodeResult) -> Option<f64>| ok.iter().filter_map(|r| f(r)).collect::<Vec<f64>>();
        let k = ok.iter().filter(|r| r.success == Some(true)).count();
        let judged = ok.iter().filter(|r| r.success.is_some()).count() + failed;
        // SPL/SoftSPL: the episodes with a finite, positive d0, plus every failed start as 0.
        let defined = |r: &EpisodeResult| r.d0.is_some_and(|d| d > 0.0);
        let spl_col = |f: &dyn Fn(&EpisodeResult) -> Option<f64>| {
            let mut v: Vec<f64> = ok.iter().filter(|r| defined(r)).filter_map(|r| f(r)).collect();
            // (Static runs have no SPL: their failed starts add nothing here.)
            if ok.iter().any(|r| r.static_eval.is_none()) || ok.is_empty() {
                v.extend(std::iter::repeat_n(0.0, failed));
            }
            v
        };
        Stats {
            episodes: rs.len(),
            ran: ok.len(),
            errors: failed,
            d0_zero: ok.iter().filter(|r| r.static_eval.is_none() && r.d0 == Some(0.0)).count(),
            d0_unreachable: ok.iter().filter(|r| r.static_eval.is_none() && r.d0.is_none()).count(),
            success: MeanCi::wilson(k, judged),
            spl: bounded(&spl_col(&|r| r.spl), "spl"),
            soft_spl: bounded(&spl_col(&|r| r.soft_spl), "soft_spl"),
            distance_to_goal: MeanCi::normal(&col(&|r| r.distance_to_goal)),
            steps: MeanCi::normal(&col(&|r| Some(r.steps as f64))),
        }
    }
}

/// Per-step time breakdown, milliseconds per step averaged over all steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct StepTimes {
    /// Total steps.
    pub steps: u64,
    /// Simulator (including rendering), ms/step.
    pub sim_ms: f64,
    /// Policy, ms/step.
    pub policy_ms: f64,
    /// Of which image encoding, ms/step.
    pub encode_ms: f64,
    /// Of which map updates, ms/step.
    pub map_ms: f64,
    /// Of which target choice and planning, ms/step.
    pub plan_ms: f64,
    /// Of the map updates, the goal map's (value map or IMPRINT grid), ms/step.
    pub goal_map_ms: f64,
    /// Episode pictures and video frames, ms/step (outside the simulator's and policy's times).
    #[serde(default)]
    pub media_ms: f64,
    /// Σ episode wall time, seconds.
    pub wall_s: f64,
}

/// Success and SPL of the same trajectories at another success distance (the thesis' Table 7.6).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AtDistance {
    /// Success distance, metres.
    pub distance: f32,
    /// Success rate: STOP called with DistanceToGoal `<` distance (habitat-lab's rule).
    pub success: MeanCi,
    /// SPL at that distance.
    pub spl: MeanCi,
}

/// The success distances of [`Summary::at_distances`], metres.
pub const AT_DISTANCES: [f32; 4] = [0.1, 0.3, 0.5, 1.0];

/// One row of the static table (the thesis' Table 7.2): top-k predictions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticRow {
    /// Predictions considered.
    pub k: usize,
    /// `(threshold m, SR)`.
    pub success: Vec<(f32, MeanCi)>,
    /// Distance from the nearest prediction to the nearest goal, metres.
    pub dtg: MeanCi,
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Policy names seen.
    pub policies: Vec<String>,
    /// All episodes.
    pub overall: Stats,
    /// Per category.
    pub categories: BTreeMap<String, Stats>,
    /// Time breakdown.
    pub time: StepTimes,
    /// Why episodes could not start, by episode key.
    pub errors: BTreeMap<String, String>,
    /// Reasons episodes could not start, with how many each (the reason's text up to its first `:`
    /// after the scene, so similar errors group).
    pub error_reasons: BTreeMap<String, usize>,
    /// External agents' failures (exited, garbage, timeout) by episode key: those episodes ran
    /// and failed.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub agent_errors: BTreeMap<String, String>,
    /// Keys of the episodes that ran with d0 = 0 (SPL/SoftSPL undefined: habitat-lab raises).
    pub d0_zero: Vec<String>,
    /// Keys of the episodes that ran with an unreachable goal, d0 = ∞ (habitat-lab's SPL is NaN).
    pub d0_unreachable: Vec<String>,
    /// Dynamic episodes: SR and SPL at 0.1, 0.3, 0.5 and 1.0 m (empty without such episodes).
    pub at_distances: Vec<AtDistance>,
    /// Static episodes: SR@{1,2,3} m and DTG for k ∈ {1,3,5} (empty without such episodes).
    pub static_table: Vec<StaticRow>,
    /// Mean bytes the policy's maps held at the end of an episode (map policies).
    pub map_bytes: MeanCi,
    /// Peak resident memory of the process that ran the episodes, MiB (when it could be read).
    pub peak_rss_mib: Option<f64>,
    /// What the policy's queries were made of, for goal-map policies (mode, image source — with
    /// `catalog-self`'s upper-bound label — and encoder); `None` for others and merged runs.
    pub query: Option<String>,
    /// Why the episodes ended, by failure class (`success`, `never-saw-goal`, …), for policies
    /// that record it (the exploration policies' `diagnostics`).
    pub failures: BTreeMap<String, usize>,
    /// Collided steps as a share of all steps of the episodes that ran.
    pub collision_share: Option<f64>,
    /// The most collisions in a row in one episode (policies that record it).
    pub longest_collision_run: Option<u64>,
}

/// SR/SPL at each of `distances` from final DistanceToGoal, STOP and path length.
pub fn at_distances(results: &[EpisodeResult], distances: &[f32]) -> Vec<AtDistance> {
    let dynamic: Vec<&EpisodeResult> =
        results.iter().filter(|r| r.error.is_none() && r.static_eval.is_none() && r.stop_called.is_some()).collect();
    if dynamic.is_empty() {
        return Vec::new();
    }
    // Failed starts of a dynamic run are failures here too (SR and SPL 0).
    let failed = results.iter().filter(|r| r.error.is_some()).count();
    distances
        .iter()
        .map(|&t| {
            let ok =
                |r: &EpisodeResult| r.stop_called == Some(true) && r.distance_to_goal.is_some_and(|d| d < t as f64);
            let k = dynamic.iter().filter(|r| ok(r)).count();
            // SPL where d0 is finite and positive (the others are counted and named in the summary).
            let mut spl: Vec<f64> = dynamic
                .iter()
                .filter(|r| r.d0.is_some_and(|d| d > 0.0))
                .map(|r| modnav_sim::metrics::spl_f64(ok(r), r.d0.unwrap_or(f64::INFINITY), r.path_length))
                .collect();
            spl.extend(std::iter::repeat_n(0.0, failed));
            AtDistance { distance: t, success: MeanCi::wilson(k, dynamic.len() + failed), spl: bounded(&spl, "spl") }
        })
        .collect()
}

/// The static table over the episodes that carry static metrics.
pub fn static_table(results: &[EpisodeResult]) -> Vec<StaticRow> {
    let st: Vec<&StaticEval> =
        results.iter().filter(|r| r.error.is_none()).filter_map(|r| r.static_eval.as_ref()).collect();
    if st.is_empty() {
        return Vec::new();
    }
    STATIC_KS
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let rows: Vec<&StaticTop> = st.iter().filter_map(|s| s.top.get(i)).collect();
            let success = STATIC_THRESHOLDS
                .iter()
                .enumerate()
                .map(|(j, &t)| {
                    let n = rows.iter().filter(|r| r.success.get(j).is_some_and(|s| s.1)).count();
                    (t, MeanCi::wilson(n, rows.len()))
                })
                .collect();
            let dtg: Vec<f64> = rows.iter().filter_map(|r| r.dtg).collect();
            StaticRow { k, success, dtg: MeanCi::normal(&dtg) }
        })
        .collect()
}

/// Summarises results.
pub fn summarize(results: &[EpisodeResult]) -> Summary {
    let all: Vec<&EpisodeResult> = results.iter().collect();
    let mut by_cat: BTreeMap<String, Vec<&EpisodeResult>> = BTreeMap::new();
    for r in results {
        by_cat.entry(r.category.clone()).or_default().push(r);
    }
    let mut policies: Vec<String> = results.iter().map(|r| r.policy.clone()).collect();
    policies.sort();
    policies.dedup();
    let steps: u64 = results.iter().map(|r| r.steps as u64).sum();
    let per = |s: f64| if steps > 0 { 1e3 * s / steps as f64 } else { 0.0 };
    let time = StepTimes {
        steps,
        sim_ms: per(results.iter().map(|r| r.timing.sim_s).sum()),
        policy_ms: per(results.iter().map(|r| r.timing.policy_s).sum()),
        encode_ms: per(results.iter().map(|r| r.timing.encode_s).sum()),
        map_ms: per(results.iter().map(|r| r.timing.map_s).sum()),
        plan_ms: per(results.iter().map(|r| r.timing.plan_s).sum()),
        goal_map_ms: per(results.iter().map(|r| r.timing.goal_map_s).sum()),
        media_ms: per(results.iter().map(|r| r.timing.media_s).sum()),
        wall_s: results.iter().map(|r| r.wall_time_s).sum(),
    };
    Summary {
        policies,
        overall: Stats::of(&all),
        categories: by_cat.iter().map(|(k, v)| (k.clone(), Stats::of(v))).collect(),
        time,
        errors: results.iter().filter_map(|r| r.error.clone().map(|e| (r.key.clone(), e))).collect(),
        error_reasons: results.iter().filter_map(|r| r.error.as_deref()).fold(BTreeMap::new(), |mut m, e| {
            *m.entry(e.to_string()).or_insert(0) += 1;
            m
        }),
        agent_errors: results.iter().filter_map(|r| r.agent_error.clone().map(|e| (r.key.clone(), e))).collect(),
        d0_zero: results
            .iter()
            .filter(|r| r.error.is_none() && r.static_eval.is_none() && r.d0 == Some(0.0))
            .map(|r| r.key.clone())
            .collect(),
        d0_unreachable: results
            .iter()
            .filter(|r| r.error.is_none() && r.static_eval.is_none() && r.d0.is_none())
            .map(|r| r.key.clone())
            .collect(),
        at_distances: at_distances(results, &AT_DISTANCES),
        static_table: static_table(results),
        map_bytes: MeanCi::normal(
            &results
                .iter()
                .filter(|r| r.error.is_none())
                .filter_map(|r| r.map_bytes.map(|b| b as f64))
                .collect::<Vec<_>>(),
        ),
        peak_rss_mib: None,
        query: None,
        failures: results
            .iter()
            .filter_map(|r| r.diagnostics.as_ref()?.get("failure")?.as_str().map(str::to_string))
            .fold(BTreeMap::new(), |mut m, f| {
                *m.entry(f).or_insert(0) += 1;
                m
            }),
        collision_share: (steps > 0).then(|| results.iter().map(|r| r.collisions as f64).sum::<f64>() / steps as f64),
        longest_collision_run: results
            .iter()
            .filter_map(|r| r.diagnostics.as_ref()?.get("longest_collision_run")?.as_u64())
            .max(),
    }
}

/// The failure classes of [`Summary::failures`] as one line: `success 5, never-saw-goal 1, …`
/// (in the taxonomy's order; classes with no episode left out).
pub fn failure_line(s: &Summary) -> String {
    crate::explore::diagnose::Failure::ALL
        .iter()
        .filter_map(|f| s.failures.get(f.key()).map(|n| format!("{} {n}", f.key())))
        .collect::<Vec<_>>()
        .join(", ")
}

fn pct(m: &MeanCi) -> String {
    if m.mean.is_nan() {
        return "–".into();
    }
    format!("{:.1} [{:.1}, {:.1}]", 100.0 * m.mean, 100.0 * m.lo, 100.0 * m.hi)
}

fn num(m: &MeanCi) -> String {
    if m.mean.is_nan() {
        return "–".into();
    }
    format!("{:.3} [{:.3}, {:.3}]", m.mean, m.lo, m.hi)
}

/// The Markdown table: one row per category and one overall, with 95 % intervals.
pub fn markdown(s: &Summary) -> String {
    let mut out = String::new();
    if let Some(q) = &s.query {
        let _ = writeln!(out, "Query: {q}.\n");
    }
    let _ = writeln!(out, "| category | episodes | failed to start | SR % [95% CI] | SPL % [95% CI] | SoftSPL % [95% CI] | DTG m [95% CI] | steps |");
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---:|");
    let row = |out: &mut String, name: &str, st: &Stats| {
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {:.0} |",
            st.episodes,
            st.errors,
            pct(&st.success),
            pct(&st.spl),
            pct(&st.soft_spl),
            num(&st.distance_to_goal),
            st.steps.mean
        );
    };
    for (k, st) in &s.categories {
        row(&mut out, k, st);
    }
    row(&mut out, "**all**", &s.overall);
    let o = &s.overall;
    let _ = writeln!(
        out,
        "\n{} episodes: {} ran, {} failed to start (counted as failures in SR/SPL/SoftSPL).",
        o.episodes, o.ran, o.errors
    );
    for (why, n) in &s.error_reasons {
        let _ = writeln!(out, "- failed to start ({n}×): {why}");
    }
    if !s.agent_errors.is_empty() {
        let _ = writeln!(out, "\n{} episodes ended by an agent failure (counted as failures):", s.agent_errors.len());
        for (key, why) in &s.agent_errors {
            let _ = writeln!(out, "- {key}: {why}");
        }
    }
    if !s.d0_zero.is_empty() || !s.d0_unreachable.is_empty() {
        let _ = writeln!(
            out,
            "Left out of the SPL/SoftSPL means: {} with d0 = 0 (habitat-lab raises) {:?}, {} with an unreachable goal, d0 = ∞ (habitat-lab gives NaN) {:?}.",
            s.d0_zero.len(),
            s.d0_zero,
            s.d0_unreachable.len(),
            s.d0_unreachable
        );
    }
    if !s.failures.is_empty() {
        let _ = writeln!(out, "\nWhy episodes ended: {}.", failure_line(s));
    }
    if let Some(c) = s.collision_share {
        let run = s.longest_collision_run.map(|n| format!(", at most {n} in a row")).unwrap_or_default();
        let _ = writeln!(out, "Collisions: {:.1} % of all steps{run}.", 100.0 * c);
    }
    let _ = writeln!(
        out,
        "\nPer step: simulator {:.2} ms, policy {:.2} ms (encode {:.2}, map {:.2}, plan {:.2}) ({} steps, {:.1} s of episode wall time).",
        s.time.sim_ms, s.time.policy_ms, s.time.encode_ms, s.time.map_ms, s.time.plan_ms, s.time.steps, s.time.wall_s
    );
    if s.time.media_ms > 0.0 {
        let _ = writeln!(out, "Episode pictures and videos: {:.2} ms/step.", s.time.media_ms);
    }
    if !s.map_bytes.mean.is_nan() || s.peak_rss_mib.is_some() {
        let map =
            if s.map_bytes.mean.is_nan() { "–".into() } else { format!("{:.3} MiB", s.map_bytes.mean / 1048576.0) };
        let rss = s.peak_rss_mib.map(|m| format!("{m:.0} MiB")).unwrap_or_else(|| "–".into());
        let _ = writeln!(
            out,
            "Goal map: {:.3} ms/step, {map} at the end of an episode (mean); process peak memory {rss}.",
            s.time.goal_map_ms
        );
    }
    if !s.at_distances.is_empty() {
        let _ = writeln!(
            out,
            "
| success distance | SR % [95% CI] | SPL % [95% CI] |
|---:|---:|---:|"
        );
        for a in &s.at_distances {
            let _ = writeln!(out, "| {:.1} m | {} | {} |", a.distance, pct(&a.success), pct(&a.spl));
        }
    }
    if !s.static_table.is_empty() {
        let _ = write!(
            out,
            "
| top-k |"
        );
        for (t, _) in &s.static_table[0].success {
            let _ = write!(out, " SR@{t:.0} m % |");
        }
        let _ = writeln!(out, " DTG m |\n|---:|{}---:|", "---:|".repeat(s.static_table[0].success.len()));
        for r in &s.static_table {
            let _ = write!(out, "| {} |", r.k);
            for (_, m) in &r.success {
                let _ = write!(out, " {} |", pct(m));
            }
            let _ = writeln!(out, " {} |", num(&r.dtg));
        }
    }
    out
}

/// The CSV: `category,episodes,errors,sr,sr_lo,sr_hi,spl,spl_lo,spl_hi,soft_spl,…,dtg,…,steps`.
pub fn csv(s: &Summary) -> String {
    let mut out = String::from(
        "category,episodes,errors,sr,sr_lo,sr_hi,spl,spl_lo,spl_hi,soft_spl,soft_spl_lo,soft_spl_hi,dtg,dtg_lo,dtg_hi,steps\n",
    );
    let f = |m: &MeanCi| format!("{:.6},{:.6},{:.6}", m.mean, m.lo, m.hi);
    let mut row = |name: &str, st: &Stats| {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{:.3}",
            name.replace(',', ";"),
            st.episodes,
            st.errors,
            f(&st.success),
            f(&st.spl),
            f(&st.soft_spl),
            f(&st.distance_to_goal),
            st.steps.mean
        );
    };
    for (k, st) in &s.categories {
        row(k, st);
    }
    row("all", &s.overall);
    out
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    Ok(modnav_core::write_atomic(path, bytes)?)
}

/// Writes `summary.json`, `summary.csv` and `summary.md` into `dir`.
pub fn write_reports(dir: &Path, s: &Summary) -> Result<(), EvalError> {
    let mut json = serde_json::to_vec_pretty(s).expect("summary serialises");
    json.push(b'\n');
    write(&dir.join("summary.json"), &json)?;
    write(&dir.join("summary.csv"), csv(s).as_bytes())?;
    let mut md = markdown(s);
    if dir.join(crate::media::sheet::SHEET).is_file() {
        md.push_str(&format!("\nEpisode pictures and videos: [{0}]({0}).\n", crate::media::sheet::SHEET));
    }
    write(&dir.join("summary.md"), md.as_bytes())
}

/// `modnav eval merge`: combines the `results.jsonl` of several run folders (e.g. Slurm shards)
/// into `out`, sorted by key. The same episode in two inputs is an error naming both folders.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Summary, EvalError> {
    let mut all: BTreeMap<String, (EpisodeResult, PathBuf)> = BTreeMap::new();
    for dir in inputs {
        let path = dir.join("results.jsonl");
        if !path.is_file() {
            return Err(EvalError::NoResults(dir.clone()));
        }
        for r in read_results(&path, false)? {
            if let Some((_, first)) = all.get(&r.key) {
                return Err(EvalError::Overlap { key: r.key.clone(), first: first.clone(), second: dir.clone() });
            }
            all.insert(r.key.clone(), (r, dir.clone()));
        }
    }
    let results: Vec<EpisodeResult> = all.into_values().map(|(r, _)| r).collect();
    std::fs::create_dir_all(out).map_err(|source| EvalError::Io { path: out.into(), source })?;
    write_results(&out.join("results.jsonl"), &results)?;
    let s = summarize(&results);
    write_reports(out, &s)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_values() {
        // Hand (z = 1.96): 8/10 → centre 0.7163, half 0.2064 → [0.490, 0.943].
        let m = MeanCi::wilson(8, 10);
        assert!((m.lo - 0.4902).abs() < 1e-3 && (m.hi - 0.9433).abs() < 1e-3, "{m:?}");
        let all = MeanCi::wilson(10, 10);
        assert_eq!(all.hi, 1.0);
        assert!(all.lo > 0.69 && all.lo < 0.73);
    }

    #[test]
    fn success_and_spl_at_other_distances_by_hand() {
        let r = |dtg: f64, stop: bool, d0: f64, path: f64| EpisodeResult {
            key: format!("{dtg}{stop}"),
            episode_id: "0".into(),
            scene_id: "s".into(),
            category: "c".into(),
            policy: "p".into(),
            success: Some(false),
            spl: Some(0.0),
            soft_spl: Some(0.0),
            distance_to_goal: Some(dtg),
            d0: Some(d0),
            steps: 10,
            path_length: path,
            collisions: 0,
            wall_time_s: 0.0,
            timing: Default::default(),
            error: None,
            map_bytes: None,
            stop_called: Some(stop),
            final_position: None,
            static_eval: None,
            agent_error: None,
            diagnostics: None,
            actions: None,
        };
        // Stopped at 0.2 m (d0 4, path 5), at 0.7 m (d0 3, path 3), not stopped at 0.05 m.
        let rs = [r(0.2, true, 4.0, 5.0), r(0.7, true, 3.0, 3.0), r(0.05, false, 2.0, 2.0)];
        let a = at_distances(&rs, &[0.1, 0.3, 1.0]);
        assert_eq!(a.iter().map(|x| x.success.mean).collect::<Vec<_>>(), vec![0.0, 1.0 / 3.0, 2.0 / 3.0]);
        assert!((a[1].spl.mean - 0.8 / 3.0).abs() < 1e-12);
        assert!((a[2].spl.mean - 1.8 / 3.0).abs() < 1e-12);
        // Started on the goal (d0 = 0; habitat-lab's SPL raises) and an unreachable goal (d0 null;
        // NaN there): both count in SR and are left out of SPL, so alone they have no SPL mean;
        // beside a defined episode the mean is that episode's.
        let walked = at_distances(&[r(0.0, true, 0.0, 1.0)], &[0.1]);
        assert_eq!(walked[0].success.mean, 1.0);
        assert!(walked[0].spl.mean.is_nan(), "{:?}", walked[0].spl);
        let mut unreachable = r(0.05, true, 1.0, 1.0);
        unreachable.d0 = None;
        let both = at_distances(&[unreachable, r(0.05, true, 4.0, 5.0)], &[0.1]);
        assert_eq!((both[0].success.mean, both[0].spl.mean), (1.0, 0.8));
        // The bootstrap interval of a bounded mean stays inside [0, 1].
        assert!(a[2].spl.lo >= 0.0 && a[2].spl.hi <= 1.0 && a[2].spl.lo <= a[2].spl.mean, "{:?}", a[2].spl);
    }

    #[test]
    fn normal_interval_by_hand() {
        // values 1..=4: mean 2.5, s² = 5/3, half = 1.96·√(5/12) = 1.2652.
        let m = MeanCi::normal(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m.mean - 2.5).abs() < 1e-12 && (m.hi - 3.7652).abs() < 1e-4);
    }
}
