//! `modnav bench sim`: simulator steps per second (rendering + step) and oracle episodes per minute
//! on generated apartments at 256×256 and 640×480 with 1 and 2 workers, and the view-point /
//! episode generation rates of the dataset builder (ray-cast and GPU line of sight); with
//! `--policy`, steps per second and the per-step split (render / encode / maps / plan) of each
//! policy at each resolution ([`policies`]).

use crate::options::{RunOptions, SensorChoice};
use crate::policy::PolicyKind;
use crate::EvalError;
use modnav_dataset::builder::{build, BuildOptions, Los};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One dataset-generation measurement.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetRow {
    /// Line-of-sight backend (`raycast` or `gpu`).
    pub los: &'static str,
    /// Worker threads.
    pub workers: usize,
    /// View-point candidates tested per second.
    pub candidates_per_s: f64,
    /// View points accepted.
    pub view_points: usize,
    /// Episodes per minute.
    pub episodes_per_min: f64,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// One simulator measurement.
#[derive(Debug, Clone, Serialize)]
pub struct SimRow {
    /// Sensor width.
    pub width: u32,
    /// Sensor height.
    pub height: u32,
    /// Worker threads.
    pub workers: usize,
    /// Simulator steps per second (all workers).
    pub steps_per_s: f64,
    /// Episodes per minute.
    pub episodes_per_min: f64,
    /// Simulator (incl. rendering), ms/step.
    pub sim_ms_per_step: f64,
    /// Policy, ms/step.
    pub policy_ms_per_step: f64,
    /// Success rate of the oracle.
    pub success: f64,
}

/// Everything `modnav bench sim` measures.
#[derive(Debug, Clone, Serialize)]
pub struct SimBench {
    /// Dataset generation.
    pub dataset: Vec<DatasetRow>,
    /// Simulator steps.
    pub sim: Vec<SimRow>,
}

/// A fresh folder under the system's temporary directory.
fn scratch(name: &str) -> Result<PathBuf, EvalError> {
    let d = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).map_err(|source| EvalError::Io { path: d.clone(), source })?;
    Ok(d)
}

/// The two generated apartments both benchmarks use (seeds 41 and 42, one and two floors), in
/// `dir/scenes`.
fn apartments(dir: &Path) -> Result<(), EvalError> {
    for (seed, floors) in [(41u64, 1u32), (42, 2)] {
        modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
            &dir.join("scenes"),
        )
        .map_err(|source| EvalError::Scene { scene: format!("synth_{seed}"), source })?;
    }
    Ok(())
}

/// Runs `o` with wgpu sensors at `size`; its summary and wall time in seconds.
fn timed_run(mut o: RunOptions, size: (u32, u32)) -> Result<(crate::Summary, f64), EvalError> {
    o.sensors = SensorChoice::Gpu;
    (o.agent.width, o.agent.image_height) = size;
    let t0 = Instant::now();
    let s = crate::runner::run(&o, &|_| {})?;
    Ok((s, t0.elapsed().as_secs_f64()))
}

/// Runs the measurements on two generated apartments (seeds 41 and 42, one and two floors), with
/// `episodes` oracle episodes per simulator measurement.
pub fn sim(episodes: usize) -> Result<SimBench, EvalError> {
    let dir = scratch("modnav-bench-sim")?;
    let result = sim_in(&dir, episodes);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn sim_in(dir: &Path, episodes: usize) -> Result<SimBench, EvalError> {
    apartments(dir)?;
    let cache = dir.join("cache");
    let mut out = SimBench { dataset: Vec::new(), sim: Vec::new() };
    for (los, name) in [(Los::Raycast, "raycast"), (Los::Gpu, "gpu")] {
        for workers in [1usize, 2] {
            let mut o = BuildOptions::new(dir.join("scenes"), dir.join(format!("ds_{name}_{workers}")));
            o.rare = true;
            o.los = los;
            o.workers = workers;
            o.cache = cache.clone();
            let t0 = Instant::now();
            let r = build(&o, &|_| {})?;
            let s = t0.elapsed().as_secs_f64();
            out.dataset.push(DatasetRow {
                los: name,
                workers,
                candidates_per_s: r.candidates as f64 / s,
                view_points: r.view_points,
                episodes_per_min: r.episodes as f64 / s * 60.0,
                seconds: s,
            });
        }
    }
    let ds = dir.join("ds_raycast_1/val.json.gz");
    for (w, h) in [(256u32, 256u32), (640, 480)] {
        for workers in [1usize, 2] {
            let run_dir = dir.join(format!("run_{w}_{workers}"));
            let mut o = RunOptions::new(ds.clone(), dir.join("scenes"), run_dir);
            (o.workers, o.limit, o.cache) = (workers, Some(episodes), cache.clone());
            let (s, secs) = timed_run(o, (w, h))?;
            out.sim.push(SimRow {
                width: w,
                height: h,
                workers,
                steps_per_s: s.time.steps as f64 / secs,
                episodes_per_min: (s.overall.episodes + s.overall.errors) as f64 / secs * 60.0,
                sim_ms_per_step: s.time.sim_ms,
                policy_ms_per_step: s.time.policy_ms,
                success: s.overall.success.mean,
            });
        }
    }
    Ok(out)
}

impl SimBench {
    /// The Markdown table `modnav bench sim` prints.
    pub fn markdown(&self) -> String {
        let mut s = String::from("| what | backend / resolution | workers | rate |\n|---|---|---:|---:|\n");
        for r in &self.dataset {
            s += &format!(
                "| dataset build: candidates tested/s | {} 640×480 | {} | {:.0} |\n",
                r.los, r.workers, r.candidates_per_s
            );
            s += &format!(
                "| dataset build: episodes/min | {} 640×480 | {} | {:.0} |\n",
                r.los, r.workers, r.episodes_per_min
            );
        }
        for r in &self.sim {
            s += &format!(
                "| oracle: simulator steps/s (RGB-D-semantic + step) | wgpu {}×{} | {} | {:.0} |\n",
                r.width, r.height, r.workers, r.steps_per_s
            );
            s += &format!(
                "| oracle: episodes/min | wgpu {}×{} | {} | {:.1} |\n",
                r.width, r.height, r.workers, r.episodes_per_min
            );
        }
        s
    }

    /// One JSON line per measurement (`"bench": "dataset"` or `"sim"`).
    pub fn json_lines(&self) -> Vec<serde_json::Value> {
        let tag = |bench: &str, v: serde_json::Value| {
            let mut v = v;
            v["bench"] = serde_json::json!(bench);
            v
        };
        let ds = self.dataset.iter().map(|r| tag("dataset", serde_json::to_value(r).expect("row serialises")));
        let sim = self.sim.iter().map(|r| tag("sim", serde_json::to_value(r).expect("row serialises")));
        ds.chain(sim).collect()
    }
}

/// One policy measurement of `modnav bench sim --policy`.
#[derive(Debug, Clone, Serialize)]
pub struct PolicyRow {
    /// The policy.
    pub policy: &'static str,
    /// Sensor width.
    pub width: u32,
    /// Sensor height.
    pub height: u32,
    /// Worker threads.
    pub workers: usize,
    /// Episodes run.
    pub episodes: usize,
    /// Steps per second (all workers).
    pub steps_per_s: f64,
    /// Simulator step including rendering, ms/step.
    pub render_ms: f64,
    /// Image encoding, ms/step.
    pub encode_ms: f64,
    /// Map updates, ms/step.
    pub maps_ms: f64,
    /// Target choice and planning, ms/step.
    pub plan_ms: f64,
    /// Everything but the encoder, ms/step (render + the policy's time less encoding).
    pub cost_ms_excl_encoder: f64,
    /// Which episodes got a video.
    pub video: crate::media::VideoChoice,
    /// Episode pictures and video frames, ms/step (not in the cost above).
    pub media_ms: f64,
    /// Rounds measured (the figures above are their medians).
    pub rounds: usize,
    /// The cost excluding the encoder in each round, ms/step.
    pub cost_ms_rounds: Vec<f64>,
    /// Whether the workers rendered through one shared sensor service.
    pub shared_sensors: bool,
}

/// The median of `v` (the mean of the middle two for an even count; NaN when empty).
fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => (s[n / 2 - 1] + s[n / 2]) / 2.0,
    }
}

impl PolicyRow {
    /// This row's cost over `oracle`'s: the median of the per-round ratios.
    pub fn ratio_to(&self, oracle: &PolicyRow) -> f64 {
        let r: Vec<f64> = self.cost_ms_rounds.iter().zip(&oracle.cost_ms_rounds).map(|(a, b)| a / b).collect();
        median(&r)
    }
}

/// What `modnav bench sim --policy` measures.
#[derive(Debug, Clone)]
pub struct PolicyBench {
    /// The policies.
    pub policies: Vec<PolicyKind>,
    /// Sensor resolutions.
    pub resolutions: Vec<(u32, u32)>,
    /// Episodes per measurement.
    pub episodes: usize,
    /// Worker counts (a row per count).
    pub workers: Vec<usize>,
    /// Which episodes get a video.
    pub video: crate::media::VideoChoice,
    /// Interleaved rounds; each figure is the median over them.
    pub rounds: usize,
    /// Render through one shared sensor service ([`RunOptions::shared_sensors`]).
    pub shared_sensors: bool,
}

/// Runs each policy at each resolution and worker count on the same episodes of a dataset built
/// from two generated apartments (seeds 41, 42), with wgpu sensors (all three read back), `rounds`
/// times, interleaved, each figure the median over rounds.
pub fn policies(b: &PolicyBench) -> Result<Vec<PolicyRow>, EvalError> {
    let dir = scratch("modnav-bench-policy")?;
    let result = policies_in(&dir, b);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn policies_in(dir: &Path, b: &PolicyBench) -> Result<Vec<PolicyRow>, EvalError> {
    let (policies, resolutions, episodes, video) = (&b.policies, &b.resolutions, b.episodes, b.video);
    let workers = b.workers.iter().copied().max().unwrap_or(1);
    let rounds = b.rounds.max(1);
    apartments(dir)?;
    let cache = dir.join("cache");
    let mut o = BuildOptions::new(dir.join("scenes"), dir.join("ds"));
    o.rare = true;
    o.los = Los::Raycast;
    o.workers = workers;
    o.cache = cache.clone();
    build(&o, &|_| {})?;
    let mut rows: Vec<Vec<PolicyRow>> = Vec::new();
    let cells: Vec<((u32, u32), usize, PolicyKind)> = resolutions
        .iter()
        .flat_map(|&r| b.workers.iter().flat_map(move |&n| policies.iter().map(move |&p| (r, n, p))))
        .collect();
    for round in 0..rounds {
        for (slot, &((w, h), n, p)) in cells.iter().enumerate() {
            let run_dir = dir.join(format!("run_{}_{w}x{h}_{n}_{round}", p.name()));
            let mut o = RunOptions::new(dir.join("ds/val.json.gz"), dir.join("scenes"), run_dir.clone());
            (o.policy, o.workers, o.limit, o.cache, o.video) = (p, n, Some(episodes), cache.clone(), video);
            o.shared_sensors = b.shared_sensors;
            let (s, secs) = timed_run(o, (w, h))?;
            let _ = std::fs::remove_dir_all(&run_dir);
            let t = &s.time;
            let cost = t.sim_ms + t.policy_ms - t.encode_ms;
            let row = PolicyRow {
                policy: p.name(),
                width: w,
                height: h,
                workers: n,
                episodes: s.overall.episodes,
                steps_per_s: t.steps as f64 / secs,
                render_ms: t.sim_ms,
                encode_ms: t.encode_ms,
                maps_ms: t.map_ms,
                plan_ms: t.plan_ms,
                cost_ms_excl_encoder: cost,
                video,
                media_ms: t.media_ms,
                rounds: 1,
                cost_ms_rounds: vec![cost],
                shared_sensors: b.shared_sensors,
            };
            if round == 0 {
                rows.push(vec![row]);
            } else {
                rows[slot].push(row);
            }
        }
    }
    Ok(rows
        .into_iter()
        .map(|rs| {
            let m = |f: fn(&PolicyRow) -> f64| median(&rs.iter().map(f).collect::<Vec<_>>());
            PolicyRow {
                steps_per_s: m(|r| r.steps_per_s),
                render_ms: m(|r| r.render_ms),
                encode_ms: m(|r| r.encode_ms),
                maps_ms: m(|r| r.maps_ms),
                plan_ms: m(|r| r.plan_ms),
                cost_ms_excl_encoder: m(|r| r.cost_ms_excl_encoder),
                media_ms: m(|r| r.media_ms),
                rounds: rs.len(),
                cost_ms_rounds: rs.iter().map(|r| r.cost_ms_excl_encoder).collect(),
                ..rs[0].clone()
            }
        })
        .collect())
}

/// The table of [`policies`], with each policy's cost relative to the oracle's at the same
/// resolution (when the oracle was measured).
pub fn policies_markdown(rows: &[PolicyRow]) -> String {
    let mut s = String::from(
        "| policy | resolution | workers | sensors | episodes | rounds | steps/s | render ms/step | encode | maps | plan | cost excl. encoder ms/step | × oracle | video | video ms/step |\n|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n",
    );
    for r in rows {
        let oracle = rows
            .iter()
            .find(|o| o.policy == "oracle" && o.width == r.width && o.height == r.height && o.workers == r.workers);
        let ratio = oracle.map_or("–".to_string(), |o| format!("{:.2}", r.ratio_to(o)));
        s += &format!(
            "| {} | {}×{} | {} | {} | {} | {} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {:.2} |\n",
            r.policy,
            r.width,
            r.height,
            r.workers,
            if r.shared_sensors { "shared" } else { "own" },
            r.episodes,
            r.rounds,
            r.steps_per_s,
            r.render_ms,
            r.encode_ms,
            r.maps_ms,
            r.plan_ms,
            r.cost_ms_excl_encoder,
            ratio,
            serde_json::to_value(r.video).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
            r.media_ms
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(policy: &'static str, costs: &[f64]) -> PolicyRow {
        PolicyRow {
            policy,
            width: 160,
            height: 120,
            workers: 2,
            episodes: 6,
            steps_per_s: 1.0,
            render_ms: 0.0,
            encode_ms: 0.0,
            maps_ms: 0.0,
            plan_ms: 0.0,
            cost_ms_excl_encoder: median(costs),
            video: crate::media::VideoChoice::None,
            media_ms: 0.0,
            rounds: costs.len(),
            cost_ms_rounds: costs.to_vec(),
            shared_sensors: false,
        }
    }

    #[test]
    fn medians_and_paired_ratios_by_hand() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
        // Rounds 1–3: ratios 4/2 = 2, 3/3 = 1, 6/4 = 1.5 → median 1.5; the ratio of the median
        // costs (4/3 = 1.33) would pair different rounds.
        let (o, p) = (row("oracle", &[2.0, 3.0, 4.0]), row("imprint", &[4.0, 3.0, 6.0]));
        assert_eq!(p.ratio_to(&o), 1.5);
        let table = policies_markdown(&[o, p]);
        assert!(table.contains("| imprint | 160×120 | 2 | own | 6 | 3 |"), "{table}");
        assert!(table.contains("| 1.50 |"), "{table}");
    }
}
