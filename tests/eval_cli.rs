//! The `modnav` binary end to end: `dataset build`, `episodes info|validate`, `eval`, a `kill -9`
//! in the middle of `eval` and `--resume` after it.

mod common;

use common::{modnav, ok, results};

#[test]
fn episodes_info_matches_the_fixture() {
    let fx = modnav_testkit::fixture("habitat-challenge/objectnav_hm3d_v2_val_mini/val_mini.json.gz");
    let out = ok(modnav().args(["episodes", "info", "--json"]).arg(&fx));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["episodes"], 15);
    assert_eq!(v["goals"], 31, "1 tv + 2 beds + 12 chairs + 2 toilets + 3 sofas + 11 plants");
    assert_eq!(v["scenes"].as_array().unwrap().len(), 1);
}

#[test]
fn build_validate_eval_kill_and_resume() {
    let d = tempfile::tempdir().unwrap();
    let p = |s: &str| d.path().join(s);
    let cache = p("cache");
    let out = common::rare_world(d.path(), 31, 3, Some(2));
    assert!(out.contains("episodes"), "{out}");
    let ds = p("ds/val.json.gz");
    let v = ok(modnav()
        .args(["episodes", "validate"])
        .arg(&ds)
        .arg("--scenes")
        .arg(p("scenes"))
        .arg("--cache")
        .arg(&cache));
    assert!(v.contains("0 problem(s)"), "{v}");
    // Full reference run.
    let eval = |out: &str| {
        let mut c = modnav();
        c.args(["eval", "--agent", "oracle", "--sensors", "gpu", "--resolution", "128x128", "--dataset"])
            .arg(&ds)
            .arg("--scenes")
            .arg(p("scenes"))
            .arg("--cache")
            .arg(&cache)
            .arg("--out")
            .arg(p(out));
        c
    };
    let table = ok(&mut eval("full"));
    assert!(table.contains("| **all** |"), "{table}");
    let full = results(&p("full/results.jsonl"));
    assert!(full.len() >= 10);

    // kill -9 once a few episodes are written.
    let mut child = eval("killed").stderr(std::process::Stdio::null()).spawn().unwrap();
    let log = p("killed/results.jsonl");
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read(&log).map(|b| b.iter().filter(|c| **c == b'\n').count()).unwrap_or(0);
        if n >= 3 || t0.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let bytes = std::fs::read(&log).unwrap();
    let complete = bytes.iter().filter(|c| **c == b'\n').count();
    assert!(complete < full.len(), "the run finished before it could be killed");
    for line in bytes.split(|c| *c == b'\n').take(complete) {
        serde_json::from_slice::<serde_json::Value>(line).expect("every complete line is valid JSON");
    }
    // Resume finishes the rest; the result equals the uninterrupted run.
    let mut c = eval("killed");
    c.arg("--resume");
    ok(&mut c);
    assert_eq!(results(&log), full);

    // `eval compare` of the two runs: the same episodes, no difference, McNemar's p = 1.
    let cmp =
        ok(modnav().args(["eval", "compare"]).arg(p("full")).arg(p("killed")).args(["--resamples", "200", "--json"]));
    let v: serde_json::Value = serde_json::from_str(&cmp).unwrap();
    assert_eq!(v["paired"], full.len());
    assert_eq!((v["only_a"].as_u64(), v["only_b"].as_u64()), (Some(0), Some(0)));
    assert_eq!(v["delta_success"]["mean"], 0.0);
    assert_eq!(v["mcnemar"]["p_value"], 1.0);
    let md = ok(modnav().args(["eval", "compare"]).arg(p("full")).arg(p("killed")));
    assert!(md.contains("McNemar's exact test") && md.contains("paired bootstrap"), "{md}");
}

#[test]
fn a_toml_run_configuration_with_set_and_sweep() {
    let d = tempfile::tempdir().unwrap();
    let p = |s: &str| d.path().join(s);
    common::rare_world(d.path(), 32, 2, None);
    let cfg = p("run.toml");
    let text = format!(
        "dataset = {:?}\nscenes = {:?}\nout = {:?}\ncache = {:?}\npolicy = \"oracle\"\nlimit = 2\n[metrics]\nsuccess_distance = 0.2\n",
        p("ds/val.json.gz"),
        p("scenes"),
        p("runs"),
        p("cache")
    );
    std::fs::write(&cfg, text).unwrap();
    // One sweep point per value, each resolved config saved beside its results.
    ok(modnav().arg("eval").arg("--config").arg(&cfg).args(["--set", "workers=2", "--sweep", "max_steps=5,500"]));
    for (v, steps) in [("5", 5u64), ("500", 500)] {
        let dir = p(&format!("runs/max_steps={v}"));
        let resolved = std::fs::read_to_string(dir.join("run.toml")).unwrap();
        assert!(resolved.contains(&format!("max_steps = {steps}")) && resolved.contains("workers = 2"), "{resolved}");
        assert!(resolved.contains("success_distance = 0.2"));
        let rs = results(&dir.join("results.jsonl"));
        assert_eq!(rs.len(), 2);
        assert!(rs.iter().all(|r| r["steps"].as_u64().unwrap() <= steps));
    }
    // A 5-step limit cannot reach goals 3–10 m away; 500 steps can.
    let sr = |v: &str| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p(&format!("runs/max_steps={v}/summary.json"))).unwrap())
                .unwrap();
        s["overall"]["success"]["mean"].as_f64().unwrap()
    };
    assert_eq!((sr("5"), sr("500")), (0.0, 1.0));
    // Unknown keys are errors naming the key.
    let out = modnav().arg("eval").arg("--config").arg(&cfg).args(["--set", "agent.widht=3"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("agent.widht"));
}

/// A SearXNG-shaped image search on 127.0.0.1: `/search?…&format=json&categories=images&pageno=N`
/// answers 3 image results on page 1 and none after; `/img/K.png` serves a solid PNG. Returns the
/// base URL and the request counter.
fn searxng_stub() -> (String, std::sync::Arc<std::sync::atomic::AtomicUsize>) {
    use std::io::{BufRead, BufReader, Write};
    use std::sync::atomic::Ordering;
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let base = format!("http://{}", l.local_addr().unwrap());
    let hits = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let (b, h) = (base.clone(), hits.clone());
    std::thread::spawn(move || {
        for s in l.incoming() {
            let Ok(mut s) = s else { continue };
            h.fetch_add(1, Ordering::SeqCst);
            let mut r = BufReader::new(s.try_clone().unwrap());
            let mut line = String::new();
            let _ = r.read_line(&mut line);
            loop {
                let mut hdr = String::new();
                if r.read_line(&mut hdr).is_err() || hdr == "\r\n" || hdr.is_empty() {
                    break;
                }
            }
            let path = line.split_whitespace().nth(1).unwrap_or("/").to_string();
            let (ct, body): (&str, Vec<u8>) = if path.starts_with("/search?") {
                let page1 =
                    path.contains("pageno=1") && path.contains("format=json") && path.contains("categories=images");
                let items: Vec<String> = if page1 {
                    (0..3).map(|k| format!("{{\"img_src\": \"{b}/img/{k}.png\"}}")).collect()
                } else {
                    vec![]
                };
                ("application/json", format!("{{\"results\": [{}]}}", items.join(",")).into_bytes())
            } else {
                let k: u8 = path.trim_start_matches("/img/").trim_end_matches(".png").parse().unwrap_or(0);
                let im = image::RgbImage::from_pixel(32, 32, image::Rgb([60 * k, 200 - 50 * k, 90]));
                let mut png = std::io::Cursor::new(Vec::new());
                im.write_to(&mut png, image::ImageFormat::Png).unwrap();
                ("image/png", png.into_inner())
            };
            let head = format!(
                "HTTP/1.1 200 OK\r\nContent-Type: {ct}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                body.len()
            );
            let _ = s.write_all(head.as_bytes());
            let _ = s.write_all(&body);
        }
    });
    (base, hits)
}

#[test]
fn web_retrieval_runs_is_recorded_replays_offline_and_names_an_uncached_query() {
    use std::sync::atomic::Ordering;
    let d = tempfile::tempdir().unwrap();
    let p = |s: &str| d.path().join(s);
    common::rare_world(d.path(), 33, 2, Some(3));
    let (base, hits) = searxng_stub();
    let eval = |out: &str, cache: &str, offline: bool| {
        let mut c = modnav();
        c.env("MODNAV_CACHE", p(cache))
            .args(["eval", "--agent", "imprint", "--retrieval", "web", "--web-provider", "searxng", "--web-url", &base])
            .args(["--images", "3", "--limit", "2", "--max-steps", "8", "--resolution", "64x48", "--dataset"])
            .arg(p("ds/val.json.gz"))
            .arg("--scenes")
            .arg(p("scenes"))
            .arg("--cache")
            .arg(p("cache"))
            .arg("--out")
            .arg(p(out));
        if offline {
            c.arg("--offline");
        }
        c
    };
    ok(&mut eval("online", "rc", false));
    let online = results(&p("online/results.jsonl"));
    assert_eq!(online.len(), 2);
    assert!(online.iter().all(|r| r["error"].is_null()), "{online:?}");
    // Every query's images are recorded with their URLs.
    let log = std::fs::read_to_string(p("online/retrieval.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = log.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert!(!lines.is_empty());
    for l in &lines {
        assert_eq!(l["source"], "searxng");
        let urls: Vec<&str> =
            l["images"].as_array().unwrap().iter().map(|i| i["provenance"].as_str().unwrap()).collect();
        assert_eq!(urls, (0..3).map(|k| format!("{base}/img/{k}.png")).collect::<Vec<_>>());
    }
    let queries: std::collections::BTreeSet<&str> = lines.iter().map(|l| l["query"].as_str().unwrap()).collect();
    assert!(online.iter().all(|r| queries.contains(r["category"].as_str().unwrap())));
    // Offline replay: no request, the same episodes and metrics.
    let before = hits.load(Ordering::SeqCst);
    ok(&mut eval("replay", "rc", true));
    assert_eq!(hits.load(Ordering::SeqCst), before, "an offline replay made a request");
    assert_eq!(results(&p("replay/results.jsonl")), online);
    // An empty cache offline: the run stops before any episode, naming the first query.
    let out = eval("empty", "empty-cache", true).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("is not in the retrieval cache") && queries.iter().any(|q| err.contains(q)), "{err}");
    assert!(
        !p("empty/results.jsonl").exists() || std::fs::read_to_string(p("empty/results.jsonl")).unwrap().is_empty()
    );
}
