//! `--agent exec:CMD`: a program in any language as the agent, speaking the versioned protocol
//! `modnav-agent/1` (docs/agents.md) — JSON lines on its stdin (from modnav) and stdout (its
//! replies); its stderr is passed through.
//!
//! 1. modnav → `{"type":"hello","protocol":"modnav-agent/1",…}` (actions, sensor shapes, the
//!    frame folder); the agent answers `{"type":"hello","protocol":"modnav-agent/1"}`.
//! 2. Per episode: `{"type":"reset","episode":{…}}` (no answer), then per step
//!    `{"type":"observation","step":k,"gps":[…],"compass":[…],"objectgoal":[…],"rgb":PATH,…}`,
//!    answered by `{"action": ID}` or `{"action": "NAME"}` (habitat-lab's ids and names), and
//!    `{"type":"end","metrics":{…}}` (no answer) when the episode is over.
//! 3. `{"type":"bye"}`, then stdin closes; the agent should exit.
//!
//! Arrays travel as `.npy` files (rewritten whole before each observation line) in a folder of
//! the agent's own. An agent that exits, answers garbage or takes longer than `timeout_s` fails
//! the episode (recorded with the reason in `agent_error`; the run goes on) and is restarted for
//! the next one.

use super::process::AgentProcess;
use super::{ExternalAgent, Frames, HabitatObservations};
use modnav_core::Rng;
use modnav_sim::{Action, EpisodeSpec, Measures, Observation, Simulator};
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::{ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

/// The protocol's name and major version; an agent must answer the hello with it.
pub const PROTOCOL: &str = "modnav-agent/1";

struct Running {
    /// The agent's process group (the `sh -c` and all it started).
    proc: AgentProcess,
    stdin: ChildStdin,
    lines: Receiver<std::io::Result<String>>,
}

impl Running {
    fn send(&mut self, msg: &Value) -> Result<(), String> {
        let mut line = serde_json::to_vec(msg).expect("messages serialise");
        line.push(b'\n');
        self.stdin.write_all(&line).and_then(|_| self.stdin.flush()).map_err(|e| format!("writing to the agent: {e}"))
    }

    fn receive(&mut self, timeout: Duration, what: &str) -> Result<String, String> {
        match self.lines.recv_timeout(timeout) {
            Ok(Ok(line)) => Ok(line),
            Ok(Err(e)) => Err(format!("reading the agent's {what}: {e}")),
            Err(RecvTimeoutError::Timeout) => {
                Err(format!("the agent gave no {what} within {} s", timeout.as_secs_f64()))
            }
            Err(RecvTimeoutError::Disconnected) => {
                let status = self.proc.exit_within(Duration::from_millis(500));
                let status = status.map(|s| s.to_string()).unwrap_or_else(|| "closed its stdout".into());
                Err(format!("the agent exited ({status}) before its {what}"))
            }
        }
    }

    /// The end of the run: `bye`, stdin closed, a second for the agent to exit; then (and in
    /// any case, for what it left running) its whole process group is ended.
    fn stop(mut self) {
        let _ = self.send(&json!({"type": "bye"}));
        drop(self.stdin);
        let _ = self.proc.exit_within(Duration::from_secs(1));
        self.proc.terminate();
    }

    /// A failure (timeout, garbage, a dead pipe): the agent's whole process group is ended.
    fn kill(self) {
        self.proc.terminate();
    }
}

/// Parses an agent's answer: `{"action": ID}` (habitat-lab's ids: 0 stop, 1 move_forward,
/// 2 turn_left, 3 turn_right, 4 look_up, 5 look_down) or `{"action": "NAME"}` (the names, any
/// case). The error says what was wrong and what was expected.
pub fn parse_action(line: &str) -> Result<Action, String> {
    const EXPECTED: &str = "expected {\"action\": 0-5 or an action name}";
    let shown: String = line.chars().take(120).collect();
    let v: Value = serde_json::from_str(line).map_err(|e| format!("`{shown}` is not JSON ({e}); {EXPECTED}"))?;
    let a = v.get("action").ok_or_else(|| format!("`{shown}` has no `action`; {EXPECTED}"))?;
    let by_id = a.as_u64().and_then(Action::from_id);
    let by_name = a.as_str().and_then(|s| Action::from_name(&s.to_ascii_lowercase()));
    by_id.or(by_name).ok_or_else(|| format!("`{shown}`: unknown action {a}; {EXPECTED}"))
}

/// The `exec` policy: one agent process per worker.
pub struct ExecPolicy {
    ext: ExternalAgent,
    dir: PathBuf,
    running: Option<Running>,
    /// A failure to report at the next action (from starting the agent or sending the reset).
    pending: Option<String>,
    step: u32,
    objectgoal: i64,
}

static NEXT_DIR: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

impl ExecPolicy {
    /// The policy for `ext.command` (started at the first episode).
    pub fn new(ext: ExternalAgent) -> Self {
        let n = NEXT_DIR.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("modnav-agent-{}-{n}", std::process::id()));
        Self { ext, dir, running: None, pending: None, step: 0, objectgoal: -1 }
    }

    fn timeout(&self) -> Duration {
        Duration::from_secs_f64(self.ext.timeout_s.max(0.001))
    }

    fn start(&mut self, sim: &Simulator) -> Result<Running, String> {
        if self.ext.command.trim().is_empty() {
            return Err("no agent command: use --agent exec:CMD (or external.command in the run config)".into());
        }
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("creating {}: {e}", self.dir.display()))?;
        let mut cmd = Command::new("sh");
        cmd.arg("-c").arg(&self.ext.command).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::inherit());
        let mut proc = AgentProcess::spawn(cmd).map_err(|e| format!("starting `{}`: {e}", self.ext.command))?;
        let stdin = proc.child.stdin.take().expect("piped stdin");
        let stdout = proc.child.stdout.take().expect("piped stdout");
        let (tx, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout).lines() {
                let stop = line.is_err();
                if tx.send(line).is_err() || stop {
                    return;
                }
            }
        });
        let mut r = Running { proc, stdin, lines };
        let c = &sim.config;
        let (h, w) = (c.image_height, c.width);
        let mut sensors = json!({
            "gps": {"shape": [2], "dtype": "float32"},
            "compass": {"shape": [1], "dtype": "float32"},
            "objectgoal": {"shape": [1], "dtype": "int64"},
        });
        if self.ext.frames == Frames::Npy {
            sensors["rgb"] = json!({"shape": [h, w, 3], "dtype": "uint8"});
            sensors["depth"] = json!({"shape": [h, w, 1], "dtype": "float32", "min_depth": c.min_depth,
                "max_depth": c.max_depth, "normalize_depth": self.ext.normalize_depth});
            if self.ext.semantic {
                sensors["semantic"] = json!({"shape": [h, w, 1], "dtype": "uint32"});
            }
        }
        let hello = json!({
            "type": "hello",
            "protocol": PROTOCOL,
            "actions": Action::ALL.iter().map(|a| a.name()).collect::<Vec<_>>(),
            "sensors": sensors,
            "hfov": c.hfov_deg,
            "frames": self.ext.frames,
            "dir": self.dir,
        });
        let answer = r.send(&hello).and_then(|_| r.receive(self.timeout(), "hello"));
        let answer = match answer {
            Ok(a) => a,
            Err(e) => {
                r.kill();
                return Err(e);
            }
        };
        let ok = serde_json::from_str::<Value>(&answer)
            .ok()
            .and_then(|v| v.get("protocol").and_then(|p| p.as_str()).map(|p| p == PROTOCOL))
            .unwrap_or(false);
        if !ok {
            r.kill();
            let shown: String = answer.chars().take(120).collect();
            return Err(format!("the agent answered the hello with `{shown}` (expected {{\"type\": \"hello\", \"protocol\": \"{PROTOCOL}\"}})"));
        }
        Ok(r)
    }

    fn fail(&mut self, why: String) -> String {
        if let Some(r) = self.running.take() {
            r.kill();
        }
        why
    }

    fn write_frames(&self, o: &HabitatObservations<'_>, msg: &mut Value) -> Result<(), String> {
        use modnav_core::npy;
        let io = |p: &std::path::Path, e: modnav_core::FileError| format!("writing {}: {e}", p.display());
        if let Some(rgb) = o.rgb {
            let p = self.dir.join("rgb.npy");
            let flat: Vec<u8> = rgb.data.iter().flatten().copied().collect();
            let bytes = npy::encode("|u1", &[rgb.height as usize, rgb.width as usize, 3], &flat);
            modnav_core::write_atomic(&p, &bytes).map_err(|e| io(&p, e))?;
            msg["rgb"] = json!(p);
        }
        if let Some(d) = &o.depth {
            let p = self.dir.join("depth.npy");
            let bytes = npy::f32s(&[d.height as usize, d.width as usize, 1], &d.data);
            modnav_core::write_atomic(&p, &bytes).map_err(|e| io(&p, e))?;
            msg["depth"] = json!(p);
        }
        if let Some(s) = o.semantic {
            let p = self.dir.join("semantic.npy");
            let bytes = npy::u32s(&[s.height as usize, s.width as usize, 1], &s.data);
            modnav_core::write_atomic(&p, &bytes).map_err(|e| io(&p, e))?;
            msg["semantic"] = json!(p);
        }
        Ok(())
    }
}

impl Drop for ExecPolicy {
    fn drop(&mut self) {
        if let Some(r) = self.running.take() {
            r.stop();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl crate::Policy for ExecPolicy {
    fn name(&self) -> &str {
        "exec"
    }
    fn needs_images(&self) -> bool {
        self.ext.frames == Frames::Npy
    }
    fn sensors(&self) -> modnav_render::Sensors {
        let on = self.needs_images();
        modnav_render::Sensors { rgb: on, depth: on, semantic: on && self.ext.semantic }
    }
    fn reset(&mut self, spec: &EpisodeSpec, sim: &Simulator, _rng: Rng) {
        self.step = 0;
        self.pending = None;
        self.objectgoal = super::objectgoal_id(spec);
        if self.running.is_none() {
            match self.start(sim) {
                Ok(r) => self.running = Some(r),
                Err(e) => {
                    self.pending = Some(e);
                    return;
                }
            }
        }
        let msg = json!({"type": "reset", "episode": {
            "episode_id": spec.episode_id, "scene_id": spec.scene_id, "object_category": spec.category,
            "objectgoal": self.objectgoal, "key": spec.key,
        }});
        if let Err(e) = self.running.as_mut().expect("started").send(&msg) {
            self.pending = Some(self.fail(e));
        }
    }
    fn act(&mut self, obs: &Observation, sim: &Simulator) -> Action {
        self.try_act(obs, sim).unwrap_or(Action::Stop)
    }
    fn try_act(&mut self, obs: &Observation, sim: &Simulator) -> Result<Action, String> {
        if let Some(e) = self.pending.take() {
            return Err(e);
        }
        let o = HabitatObservations::new(obs, &sim.config, &self.ext, self.objectgoal);
        let mut msg = json!({"type": "observation", "step": self.step, "gps": o.gps, "compass": [o.compass],
            "objectgoal": [o.objectgoal]});
        if let Err(e) = self.write_frames(&o, &mut msg) {
            return Err(self.fail(e));
        }
        let timeout = self.timeout();
        let Some(r) = self.running.as_mut() else { return Err("the agent is not running".into()) };
        let what = format!("action at step {}", self.step);
        let answer = r.send(&msg).and_then(|_| r.receive(timeout, &what));
        self.step += 1;
        match answer.and_then(|a| parse_action(&a).map_err(|e| format!("the agent's {what}: {e}"))) {
            Ok(a) => Ok(a),
            Err(e) => Err(self.fail(e)),
        }
    }
    fn finish(&mut self, m: &Measures) {
        let msg = json!({"type": "end", "metrics": {"success": m.success as u8 as f64, "spl": m.spl,
            "soft_spl": m.soft_spl, "distance_to_goal": m.distance_to_goal, "steps": m.steps}});
        if let Some(r) = self.running.as_mut() {
            if r.send(&msg).is_err() {
                self.fail(String::new());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_by_id_and_by_name() {
        assert_eq!(parse_action(r#"{"action": 1}"#), Ok(Action::MoveForward));
        assert_eq!(parse_action(r#"{"action": "TURN_LEFT"}"#), Ok(Action::TurnLeft));
        assert_eq!(parse_action(r#"{"action": "stop", "extra": 1}"#), Ok(Action::Stop));
        for bad in ["", "move", r#"{"act": 1}"#, r#"{"action": 9}"#, r#"{"action": "jump"}"#, r#"{"action": -1}"#] {
            let e = parse_action(bad).unwrap_err();
            assert!(e.contains("expected {\"action\": 0-5"), "{bad}: {e}");
        }
    }
}
