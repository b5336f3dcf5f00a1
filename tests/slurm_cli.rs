//! `modnav eval --shard auto` on a real single-node Slurm (Debian's slurm-wlm and munge, started
//! by `scripts/slurm-local.sh` in a temporary folder): an array of 4 shards, merged with
//! `modnav eval merge`, gives exactly the single-process results (timings aside).
//! Runs where Slurm is installed and the test runs as root (slurmd starts jobs as their user);
//! `scripts/setup-deps.sh --tests` (what `scripts/test.sh` runs) installs both packages.

mod common;

use common::{modnav, ok, results};
use std::path::Path;
use std::process::Command;

fn on_path(b: &str) -> bool {
    ["/usr/bin", "/usr/sbin", "/usr/local/bin", "/usr/local/sbin", "/bin", "/sbin"]
        .iter()
        .any(|d| Path::new(d).join(b).is_file())
}

/// Stops the cluster however the test ends.
struct Cluster(std::path::PathBuf);
impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(modnav_testkit::repo_root().join("scripts/slurm-local.sh"))
            .arg("stop")
            .arg(&self.0)
            .status();
    }
}

#[test]
fn a_slurm_array_of_four_shards_merges_to_the_single_process_run() {
    // SAFETY: geteuid has no preconditions and cannot fail.
    if unsafe { libc::geteuid() } != 0 {
        modnav_testkit::optional_missing("root (slurmd starts jobs as their user)", "the test runs unprivileged");
        return;
    }
    for b in ["sbatch", "slurmctld", "slurmd", "munged", "sinfo"] {
        if !on_path(b) {
            modnav_testkit::missing("Slurm (apt: slurm-wlm munge)", format_args!("{b} not found"));
            return;
        }
    }
    let d = tempfile::tempdir().unwrap();
    let p = |s: &str| d.path().join(s);
    let cache = p("cache");
    common::rare_world(d.path(), 33, 3, Some(4));
    let ds = p("ds/val.json.gz");
    let eval_args = |out: &Path| -> Vec<String> {
        let mut a: Vec<String> =
            ["eval", "--agent", "oracle", "--sensors", "none", "--dataset"].map(String::from).into();
        a.push(ds.display().to_string());
        a.extend(["--scenes".into(), p("scenes").display().to_string(), "--cache".into(), cache.display().to_string()]);
        a.extend(["--out".into(), out.display().to_string()]);
        a
    };
    ok(modnav().args(eval_args(&p("single"))));
    let single = results(&p("single/results.jsonl"));
    assert!(single.len() >= 8, "{} episodes", single.len());

    // The cluster, and the array job docs/cluster.md describes.
    let start = Command::new("bash")
        .arg(modnav_testkit::repo_root().join("scripts/slurm-local.sh"))
        .arg("start")
        .arg(p("slurm"))
        .output()
        .unwrap();
    assert!(start.status.success(), "slurm-local.sh: {}", String::from_utf8_lossy(&start.stderr));
    let _cluster = Cluster(p("slurm"));
    let conf = p("slurm/slurm.conf");
    let shard_cmd: Vec<String> = eval_args(&p("shards/shard-$SLURM_ARRAY_TASK_ID"))
        .into_iter()
        .map(|a| if a.contains("$SLURM") { format!("\"{a}\"") } else { format!("'{a}'") })
        .collect();
    let script = format!(
        "#!/bin/bash\n#SBATCH --array=0-3\n#SBATCH --output={}/log-%a.txt\nset -euo pipefail\n'{}' {} --shard auto --resume\n",
        p("shards").display(),
        env!("CARGO_BIN_EXE_modnav"),
        shard_cmd.join(" ")
    );
    std::fs::create_dir_all(p("shards")).unwrap();
    std::fs::write(p("eval.sbatch"), script).unwrap();
    let out = ok(Command::new("sbatch").env("SLURM_CONF", &conf).arg("--wait").arg(p("eval.sbatch")));
    assert!(out.contains("Submitted batch job"), "{out}");
    let shards: Vec<_> = (0..4).map(|i| p(&format!("shards/shard-{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let log = std::fs::read_to_string(p(&format!("shards/log-{i}.txt"))).unwrap_or_default();
        assert!(s.join("results.jsonl").is_file(), "shard {i} wrote no results: {log}");
        // Each task ran its own quarter: episode i, i + 4, … of the dataset.
        let n = results(&s.join("results.jsonl")).len();
        assert!(n >= single.len() / 4 && n <= single.len().div_ceil(4), "shard {i}: {n} of {}", single.len());
    }
    ok(modnav().args(["eval", "merge"]).args(&shards).arg("--out").arg(p("merged")));
    assert_eq!(results(&p("merged/results.jsonl")), single);
}
