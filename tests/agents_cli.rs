//! End-to-end: users' own agents. `--agent exec:CMD` runs the example agents (shell and Python)
//! and agents written here that check what they are sent (numpy reads the `.npy` frames) or
//! misbehave (exit mid-episode, garbage, wrong action ids, silence past the timeout, a wrong
//! hello): each failure ends its episode with the reason and the run goes on. `--agent onnx:`
//! runs a tiny recurrent policy generated here whose actions are predicted by hand.

mod common;

use common::{modnav, ok};
use serde_json::Value;
use std::path::PathBuf;

struct Fixture {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

fn fixture() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    common::rare_world(&root, 34, 2, Some(4));
    Fixture { _dir: dir, root }
}

/// `modnav eval --agent AGENT ARGS…` on the fixture's first `limit` episodes at 48×36; the results.
fn eval(f: &Fixture, name: &str, agent: &str, limit: usize, args: &[&str]) -> Vec<Value> {
    let out = f.root.join(name);
    let mut c = modnav();
    c.arg("eval")
        .arg("--dataset")
        .arg(f.root.join("ds/val.json.gz"))
        .arg("--scenes")
        .arg(f.root.join("scenes"))
        .arg("--cache")
        .arg(f.root.join("cache"))
        .arg("--out")
        .arg(&out)
        .args(["--agent", agent, "--resolution", "48x36", "--max-steps", "12", "--limit", &limit.to_string()])
        .env("PYTHONPATH", modnav_testkit::tools_dir().join("py"));
    c.args(args);
    ok(&mut c);
    let rs: Vec<Value> = common::results(&out.join("results.jsonl"));
    assert_eq!(rs.len(), limit, "{name}");
    rs
}

fn actions(r: &Value) -> &str {
    r["actions"].as_str().unwrap_or_else(|| panic!("no actions: {r}"))
}

fn script(f: &Fixture, name: &str, text: &str) -> String {
    let p = f.root.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn python_with_numpy() -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .env("PYTHONPATH", modnav_testkit::tools_dir().join("py"))
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        modnav_testkit::missing("python3 with numpy (the set-up step installs it into .tools/py)", "import failed");
    }
    ok
}

#[test]
fn exec_agents_run_fail_cleanly_and_the_run_goes_on() {
    let f = fixture();
    let examples = modnav_testkit::repo_root().join("examples");

    // The shell example: F F F L repeated, never STOP: 12 steps, no failure.
    let shell = format!("exec:sh {}", examples.join("agent.sh").display());
    for r in eval(&f, "shell", &shell, 2, &["--agent-frames", "none"]) {
        assert_eq!(actions(&r), "FFFLFFFLFFFL", "{r}");
        assert_eq!(r["agent_error"], Value::Null);
        assert_eq!(r["stop_called"], false);
        assert_eq!(r["success"], false);
        assert_eq!(r["steps"], 12);
    }

    // Dies at its third observation in the first episode only (a marker file): that episode
    // ends there as a failure naming the step; the agent is restarted for the next one, and that
    // one process serves the remaining episodes (each start is logged: two in all).
    let marker = f.root.join("died");
    let starts = f.root.join("dies-starts");
    let dies = script(
        &f,
        "dies.sh",
        &format!(
            r#"n=0
echo start >> {s}
while IFS= read -r line; do
  case "$line" in
    *'"type":"hello"'*) echo '{{"type":"hello","protocol":"modnav-agent/1"}}' ;;
    *'"type":"observation"'*)
      n=$((n + 1))
      if [ $n -eq 3 ] && [ ! -e {m} ]; then touch {m}; exit 3; fi
      echo '{{"action":1}}' ;;
  esac
done
"#,
            m = marker.display(),
            s = starts.display()
        ),
    );
    let rs = eval(&f, "dies", &format!("exec:sh {dies}"), 3, &["--agent-frames", "none"]);
    assert_eq!(std::fs::read_to_string(&starts).unwrap().lines().count(), 2, "agent starts");
    let e = rs[0]["agent_error"].as_str().unwrap_or_else(|| panic!("{}", rs[0]));
    assert!(e.starts_with("step 2:") && e.contains("exited") && e.contains("exit status: 3"), "{e}");
    assert_eq!((actions(&rs[0]), &rs[0]["success"], &rs[0]["steps"]), ("FF", &Value::from(false), &Value::from(2)));
    for r in &rs[1..] {
        assert_eq!((actions(r), &r["agent_error"]), ("FFFFFFFFFFFF", &Value::Null), "{r}");
    }
    let summary = std::fs::read_to_string(f.root.join("dies/summary.md")).unwrap();
    assert!(summary.contains("1 episodes ended by an agent failure"), "{summary}");

    // Misbehaves differently at each start (a counter file): garbage, an unknown action id, a
    // wrong hello, silence past the timeout; then answers properly.
    let count = f.root.join("starts");
    let bad = script(
        &f,
        "bad.sh",
        &format!(
            r#"c=$(cat {c} 2>/dev/null || echo 0); c=$((c + 1)); echo $c > {c}
while IFS= read -r line; do
  case "$line" in
    *'"type":"hello"'*)
      if [ $c -eq 3 ]; then echo '{{"type":"hello","protocol":"habitat"}}'; else echo '{{"type":"hello","protocol":"modnav-agent/1"}}'; fi ;;
    *'"type":"observation"'*)
      case $c in
        1) echo 'not json' ;;
        2) echo '{{"action": 9}}' ;;
        4) sleep 5; echo '{{"action": 1}}' ;;
        *) echo '{{"action": "stop"}}' ;;
      esac ;;
  esac
done
"#,
            c = count.display()
        ),
    );
    let rs = eval(&f, "bad", &format!("exec:sh {bad}"), 5, &["--agent-frames", "none", "--agent-timeout", "0.5"]);
    let errs: Vec<&str> = rs.iter().map(|r| r["agent_error"].as_str().unwrap_or("")).collect();
    assert!(errs[0].starts_with("step 0:") && errs[0].contains("`not json` is not JSON"), "{errs:?}");
    assert!(errs[1].contains("unknown action 9"), "{errs:?}");
    assert!(errs[2].contains("answered the hello") && errs[2].contains("modnav-agent/1"), "{errs:?}");
    assert!(errs[3].contains("no action at step 0 within 0.5 s"), "{errs:?}");
    assert_eq!(errs[4], "", "{}", rs[4]);
    assert_eq!((actions(&rs[4]), &rs[4]["stop_called"]), ("S", &Value::from(true)));
    for r in &rs[..4] {
        assert_eq!((actions(r), &r["success"], &r["steps"]), ("", &Value::from(false), &Value::from(0)), "{r}");
    }

    if !python_with_numpy() {
        return;
    }
    // A Python agent that checks what it is sent with numpy: the frames' shapes and dtypes,
    // depth normalised into [0, 1], GPS at the start, and the compass after three 30° left turns
    // (habitat-lab's EpisodicCompassSensor: +π/2 counter-clockwise). It answers garbage if any
    // check fails, STOP if all pass.
    let checker = script(
        &f,
        "check.py",
        r#"import json, math, sys
import numpy as np
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "hello":
        assert m["sensors"]["rgb"]["shape"] == [36, 48, 3], m
        print(json.dumps({"type": "hello", "protocol": "modnav-agent/1"}), flush=True)
    elif m["type"] == "observation":
        rgb, depth = np.load(m["rgb"]), np.load(m["depth"])
        good = rgb.shape == (36, 48, 3) and rgb.dtype == np.uint8 and depth.shape == (36, 48, 1)
        good = good and depth.dtype == np.float32 and 0.0 <= depth.min() and depth.max() <= 1.0 and depth.max() > 0.0
        good = good and m["objectgoal"][0] >= 0 and abs(m["gps"][0]) < 1e-4 and abs(m["gps"][1]) < 1e-4
        if m["step"] < 3:
            print(json.dumps({"action": "turn_left"} if good else {"bad": m}), flush=True)
        else:
            good = good and abs(m["compass"][0] - math.pi / 2) < 1e-3
            print(json.dumps({"action": 0} if good else {"bad": m}), flush=True)
"#,
    );
    for r in eval(&f, "python-check", &format!("exec:python3 {checker}"), 2, &[]) {
        assert_eq!((actions(&r), &r["agent_error"]), ("LLLS", &Value::Null), "{r}");
    }
    // The Python example (a habitat-lab-style agent behind the protocol) runs its episodes.
    let example = format!("exec:python3 {}", examples.join("agent.py").display());
    for r in eval(&f, "python-example", &example, 2, &[]) {
        assert_eq!(r["agent_error"], Value::Null, "{r}");
        assert_eq!(actions(&r).len() as u64, r["steps"].as_u64().unwrap());
    }
}

/// Processes (not zombies) whose process group is `pgid`, read from `/proc/*/stat`.
fn processes_in_group(pgid: i32) -> Vec<String> {
    let mut out = vec![];
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if e.file_name().to_string_lossy().parse::<i32>().is_err() {
            continue;
        }
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else { continue };
        let Some(close) = stat.rfind(')') else { continue };
        // After the command's closing parenthesis: state, ppid, pgrp, …
        let f: Vec<&str> = stat[close + 1..].split_whitespace().collect();
        if f.len() > 2 && f[0] != "Z" && f[2].parse::<i32>() == Ok(pgid) {
            out.push(stat[..=close].to_string());
        }
    }
    out
}

/// The process groups an agent command wrote to `file` (one `$$` per start: the `sh -c` that runs
/// the command leads its group).
fn groups_in(file: &std::path::Path) -> Vec<i32> {
    std::fs::read_to_string(file).unwrap_or_default().lines().map(|l| l.trim().parse().unwrap()).collect()
}

#[test]
fn an_agent_that_hangs_is_ended_with_everything_it_started() {
    let f = fixture();
    // Timed out at the hello, each start: a plain long sleep, and a shell that starts one in the
    // background and waits. Every process of each start's group must be gone after the run.
    for (name, cmd) in [("plain", "exec sleep 3601"), ("child", "sleep 3601 & wait")] {
        let pgids = f.root.join(format!("{name}.pgids"));
        let agent = format!("exec:echo $$ >> {}; {cmd}", pgids.display());
        let rs = eval(&f, name, &agent, 3, &["--agent-frames", "none", "--agent-timeout", "0.5"]);
        for r in &rs {
            let e = r["agent_error"].as_str().unwrap_or_else(|| panic!("{r}"));
            assert!(e.contains("no hello within 0.5 s"), "{e}");
        }
        let groups = groups_in(&pgids);
        assert_eq!(groups.len(), 3, "{name}: one start per episode");
        for g in groups {
            assert_eq!(processes_in_group(g), Vec::<String>::new(), "{name}: group {g} outlived the run");
        }
    }

    // modnav itself interrupted (SIGTERM, then SIGINT as Ctrl-C sends it) while its agent hangs:
    // modnav dies of the signal and takes the agent's whole group with it.
    for (sig, sig_name) in [(libc::SIGTERM, "SIGTERM"), (libc::SIGINT, "SIGINT")] {
        let pgids = f.root.join(format!("{sig_name}.pgids"));
        let agent = format!("exec:echo $$ >> {}; sleep 3601 & wait", pgids.display());
        let mut c = modnav();
        c.arg("eval")
            .arg("--dataset")
            .arg(f.root.join("ds/val.json.gz"))
            .arg("--scenes")
            .arg(f.root.join("scenes"))
            .arg("--cache")
            .arg(f.root.join("cache"))
            .arg("--out")
            .arg(f.root.join(sig_name))
            .args(["--agent", &agent, "--agent-frames", "none", "--agent-timeout", "120", "--limit", "2"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        // The signal's default disposition in the child even where this test was started with it
        // ignored (a background job): modnav's handler only takes over a default one.
        // SAFETY: signal() is async-signal-safe; nothing else runs between fork and exec.
        unsafe {
            use std::os::unix::process::CommandExt;
            c.pre_exec(move || {
                libc::signal(sig, libc::SIG_DFL);
                Ok(())
            });
        }
        let mut child = c.spawn().unwrap();
        let t0 = std::time::Instant::now();
        let group = loop {
            if let Some(&g) = groups_in(&pgids).first() {
                if processes_in_group(g).len() >= 2 {
                    break g;
                }
            }
            assert!(t0.elapsed().as_secs() < 60, "{sig_name}: the agent never started");
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        // SAFETY: kill has no memory preconditions; the pid is our live child's.
        assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
        let status = child.wait().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(sig), "{sig_name}: modnav should die of the signal: {status}");
        assert_eq!(processes_in_group(group), Vec::<String>::new(), "{sig_name}: group {group} outlived modnav");
    }
}

#[test]
fn onnx_policy_reproduces_its_hand_predicted_actions() {
    if modnav_testkit::available("ONNX Runtime (libonnxruntime.so)", modnav_embed::onnx::runtime_library()).is_none() {
        return;
    }
    let f = fixture();
    // logits = [h, compass] · W + b over [stop, move_forward, turn_left, turn_right], h the step
    // counter the model keeps in its recurrent state (h_out = h_in + 1):
    //   stop = 4·compass − 6, forward = 2.5 − h, left = 0, right = −1.
    // h = 0, 1, 2: forward wins (2.5, 1.5, 0.5 > 0); h = 3, 4, 5: left (compass 0, 30°, 60°:
    // stop −6, −3.9, −1.8); h = 6, compass 90° = π/2: stop = 0.28 > 0. So F F F L L L S, whatever
    // the scene (collisions leave the compass alone). Without the state it would walk forward
    // forever; without the compass it would turn left forever.
    let w = [0.0, -1.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0];
    let b = [-6.0, 2.5, 0.0, -1.0];
    let dir = f.root.join("policy");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("policy.onnx"), modnav_embed::tiny::policy_model(&w, &b)).unwrap();
    std::fs::write(
        dir.join("policy.toml"),
        "model = \"policy.onnx\"\noutput = \"logits\"\nactions = [\"stop\", \"move_forward\", \"turn_left\", \"turn_right\"]\n\n[inputs]\ncompass = \"compass\"\n\n[[state]]\ninput = \"h_in\"\noutput = \"h_out\"\nshape = [1, 1]\n",
    )
    .unwrap();
    let rs = eval(&f, "onnx", &format!("onnx:{}", dir.join("policy.onnx").display()), 3, &[]);
    for r in &rs {
        assert_eq!((actions(r), &r["stop_called"], &r["agent_error"]), ("FFFLLLS", &Value::from(true), &Value::Null));
    }
    // A manifest naming an action habitat-lab lacks: the run fails before any episode, naming
    // the file and the field.
    std::fs::write(dir.join("bad.toml"), "model = \"policy.onnx\"\nactions = [\"jump\"]\n").unwrap();
    let out = modnav()
        .args(["eval", "--agent"])
        .arg(format!("onnx:{}", dir.join("bad.toml").display()))
        .arg("--dataset")
        .arg(f.root.join("ds/val.json.gz"))
        .arg("--scenes")
        .arg(f.root.join("scenes"))
        .arg("--out")
        .arg(f.root.join("bad"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("bad.toml") && err.contains("actions[0]"), "{err}");
}
