//! The web source against a real HTTP server on 127.0.0.1 started in the test, serving fixture
//! images and every failure mode: 404, 500 then success, a response slower than the timeout, a wrong
//! content type, an oversized body, a truncated JPEG, a redirect to file://, malformed search JSON.

use modnav_retrieve::cache::Cache;
use modnav_retrieve::web::{WebConfig, WebSource};
use modnav_retrieve::{ImageSource, RetrieveError};
use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

fn png(c: [u8; 3]) -> Vec<u8> {
    let im = image::RgbImage::from_pixel(8, 8, image::Rgb(c));
    let mut out = std::io::Cursor::new(Vec::new());
    im.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn jpeg() -> Vec<u8> {
    let im = image::RgbImage::from_fn(32, 32, |x, y| image::Rgb([(x * 8) as u8, (y * 8) as u8, 90]));
    let mut out = std::io::Cursor::new(Vec::new());
    im.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
    out.into_inner()
}

struct Server {
    base: String,
    hits: Arc<AtomicUsize>,
}

fn serve() -> Server {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let base = format!("http://{}", l.local_addr().unwrap());
    let hits = Arc::new(AtomicUsize::new(0));
    let flaky = Arc::new(AtomicUsize::new(0));
    let (b, h) = (base.clone(), hits.clone());
    std::thread::spawn(move || {
        for s in l.incoming() {
            let Ok(mut s) = s else { continue };
            let (b, h, flaky) = (b.clone(), h.clone(), flaky.clone());
            std::thread::spawn(move || {
                let mut r = BufReader::new(s.try_clone().unwrap());
                let mut line = String::new();
                if r.read_line(&mut line).is_err() {
                    return;
                }
                loop {
                    let mut hdr = String::new();
                    if r.read_line(&mut hdr).is_err() || hdr == "\r\n" || hdr.is_empty() {
                        break;
                    }
                }
                h.fetch_add(1, Ordering::SeqCst);
                let path = line.split_whitespace().nth(1).unwrap_or("/").to_string();
                let reply = |s: &mut std::net::TcpStream, status: &str, ct: &str, body: &[u8], extra: &str| {
                    let head = format!(
                        "HTTP/1.1 {status}\r\nContent-Type: {ct}\r\nContent-Length: {}\r\n{extra}Connection: close\r\n\r\n",
                        body.len()
                    );
                    let _ = s.write_all(head.as_bytes());
                    let _ = s.write_all(body);
                };
                let route = path.split('?').next().unwrap_or("");
                match route {
                    "/search" => {
                        let items: Vec<String> = [
                            "ok1.png",
                            "ok2.jpg",
                            "missing",
                            "flaky.png",
                            "slow.png",
                            "html",
                            "big.png",
                            "trunc.jpg",
                            "tofile",
                        ]
                        .iter()
                        .map(|p| format!("{{\"url\": \"{b}/{p}\"}}"))
                        .chain(["{\"url\": \"file:///etc/passwd\"}".to_string()])
                        .collect();
                        let body = format!("{{\"results\": [{}]}}", items.join(", "));
                        reply(&mut s, "200 OK", "application/json", body.as_bytes(), "");
                    }
                    "/badjson" => reply(&mut s, "200 OK", "application/json", b"{\"results\": [oops", ""),
                    "/ok1.png" => reply(&mut s, "200 OK", "image/png", &png([200, 20, 20]), ""),
                    "/ok2.jpg" => reply(&mut s, "200 OK", "image/jpeg", &jpeg(), ""),
                    "/flaky.png" => {
                        if flaky.fetch_add(1, Ordering::SeqCst) == 0 {
                            reply(&mut s, "500 Internal Server Error", "text/plain", b"try again", "");
                        } else {
                            reply(&mut s, "200 OK", "image/png", &png([20, 200, 20]), "");
                        }
                    }
                    "/slow.png" => {
                        std::thread::sleep(Duration::from_millis(1500));
                        reply(&mut s, "200 OK", "image/png", &png([1, 2, 3]), "");
                    }
                    "/html" => reply(&mut s, "200 OK", "text/html", &png([9, 9, 9]), ""),
                    "/big.png" => reply(&mut s, "200 OK", "image/png", &vec![0x89u8; 300_000], ""),
                    "/trunc.jpg" => {
                        let j = jpeg();
                        reply(&mut s, "200 OK", "image/jpeg", &j[..j.len() / 2], "")
                    }
                    "/tofile" => reply(&mut s, "302 Found", "text/plain", b"", "Location: file:///etc/passwd\r\n"),
                    _ => reply(&mut s, "404 Not Found", "text/plain", b"no", ""),
                }
            });
        }
    });
    Server { base, hits }
}

fn config(base: &str, path: &str) -> WebConfig {
    let mut c = WebConfig::generic(&format!("{base}/{path}?q={{query}}&n={{n}}"));
    c.timeout = Duration::from_millis(400);
    c.attempts = 2;
    c.backoff = Duration::from_millis(20);
    c.max_bytes = 100_000;
    c
}

#[test]
fn good_images_are_kept_and_each_failure_is_reported() {
    let srv = serve();
    let dir = tempfile::tempdir().unwrap();
    let web = WebSource::new(config(&srv.base, "search"), Cache::new(dir.path())).unwrap();
    let got = web.fetch("red mug", 15).unwrap();
    let kept: Vec<&str> = got.images.iter().map(|r| r.provenance.rsplit('/').next().unwrap()).collect();
    assert_eq!(kept, ["ok1.png", "ok2.jpg", "flaky.png"], "errors: {:?}", got.errors);
    assert_eq!((got.images[0].image.width, got.images[1].image.width), (8, 32));
    let why = |p: &str| got.errors.iter().find(|e| e.source.ends_with(p)).map(|e| e.reason.clone()).unwrap_or_default();
    assert!(why("/missing").contains("404"), "{}", why("/missing"));
    assert!(
        why("/slow.png").contains("timed out") && why("/slow.png").contains("attempt 2 of 2"),
        "{}",
        why("/slow.png")
    );
    assert!(why("/html").contains("content type `text/html`"), "{}", why("/html"));
    assert!(why("/big.png").contains("cap"), "{}", why("/big.png"));
    assert!(why("/trunc.jpg").contains("undecodable"), "{}", why("/trunc.jpg"));
    assert!(why("/tofile").contains("file:"), "{}", why("/tofile"));
    assert!(why("etc/passwd").contains("only http and https"), "{}", why("etc/passwd"));
    assert_eq!(got.errors.len(), 7);

    // The cache holds exactly the three good images (content-addressed) and no partial file.
    let files: Vec<String> = std::fs::read_dir(dir.path().join("images"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(files.len(), 3, "{files:?}");
    for f in &files {
        let bytes = std::fs::read(dir.path().join("images").join(f)).unwrap();
        assert_eq!(f.split('.').next().unwrap(), modnav_retrieve::sha256_hex(&bytes));
    }
    let all: Vec<String> = walk(dir.path()).iter().map(|p| p.replace(&dir.path().display().to_string(), "")).collect();
    assert!(all.iter().all(|p| !p.contains(".tmp")), "{all:?}");
    assert_eq!(all.len(), 4, "three images and one manifest: {all:?}");

    // A second run is served from the cache without network.
    let before = srv.hits.load(Ordering::SeqCst);
    let again = web.fetch("red mug", 15).unwrap();
    assert!(again.from_cache);
    assert_eq!(srv.hits.load(Ordering::SeqCst), before, "no request on the second run");
    assert_eq!(
        again.images.iter().map(|r| r.sha256.clone()).collect::<Vec<_>>(),
        got.images.iter().map(|r| r.sha256.clone()).collect::<Vec<_>>()
    );
    // Offline: cached queries work, others fail clearly.
    let mut c = config("http://127.0.0.1:9", "search");
    c.offline = true;
    let off = WebSource::new(c, Cache::new(dir.path())).unwrap();
    assert_eq!(off.fetch("red mug", 15).unwrap().images.len(), 3);
    let e = off.fetch("blue vase", 15).unwrap_err();
    assert!(matches!(e, RetrieveError::NotCached { .. }), "{e}");
    assert!(e.to_string().contains("--offline"));
}

fn walk(d: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p.display().to_string());
        }
    }
    out
}

#[test]
fn malformed_search_answers_and_missing_keys_are_clear_errors() {
    let srv = serve();
    let dir = tempfile::tempdir().unwrap();
    let web = WebSource::new(config(&srv.base, "badjson"), Cache::new(dir.path())).unwrap();
    let e = web.fetch("red mug", 5).unwrap_err().to_string();
    assert!(e.contains("red mug") && e.contains("not JSON"), "{e}");
    let mut c = config(&srv.base, "search");
    c.results = "/items".into();
    let e = WebSource::new(c, Cache::new(dir.path())).unwrap().fetch("x", 5).unwrap_err().to_string();
    assert!(e.contains("JSON pointer `/items`"), "{e}");
    let mut g = WebConfig::google();
    g.key_env = Some("MODNAV_TEST_SURELY_UNSET_KEY".into());
    let e = WebSource::new(g, Cache::new(dir.path())).unwrap().fetch("x", 5).unwrap_err().to_string();
    assert!(e.contains("MODNAV_TEST_SURELY_UNSET_KEY") && e.contains("API key"), "{e}");
    assert!(!dir.path().join("queries").exists(), "failed searches cache nothing");
}
