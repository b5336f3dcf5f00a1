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
                    "/sx" => {
                        // SearXNG's JSON API: 2 results per page, pages 1–3.
                        let qs = path.split_once('?').map_or("", |x| x.1).to_string();
                        assert!(qs.contains("format=json") && qs.contains("categories=images"), "{qs}");
                        let page: usize = param(&qs, "pageno").parse().unwrap();
                        let items: Vec<String> = if page <= 3 {
                            (0..2)
                                .map(|i| format!("{{\"img_src\": \"{b}/ok1.png?p{page}i{i}\", \"url\": \"page\"}}"))
                                .collect()
                        } else {
                            Vec::new()
                        };
                        let body = format!("{{\"results\": [{}]}}", items.join(", "));
                        reply(&mut s, "200 OK", "application/json", body.as_bytes(), "");
                    }
                    "/g" => {
                        // Google Custom Search: `num` (1–10 allowed) results from `start`, 25 in all.
                        let qs = path.split_once('?').map_or("", |x| x.1).to_string();
                        let num: usize = param(&qs, "num").parse().unwrap();
                        let start: usize = param(&qs, "start").parse().unwrap();
                        MAX_NUM.fetch_max(num, Ordering::SeqCst);
                        if num > 10 {
                            reply(&mut s, "400 Bad Request", "application/json", b"{\"error\": \"num\"}", "");
                            return;
                        }
                        let items: Vec<String> = (start..start + num)
                            .filter(|i| *i <= 25)
                            .map(|i| format!("{{\"link\": \"{b}/ok2.jpg?r{i}\"}}"))
                            .collect();
                        let body = format!("{{\"items\": [{}]}}", items.join(", "));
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

static MAX_NUM: AtomicUsize = AtomicUsize::new(0);

fn param(qs: &str, k: &str) -> String {
    qs.split('&').find_map(|kv| kv.strip_prefix(&format!("{k}="))).unwrap_or("").to_string()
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

#[test]
fn searxng_and_google_presets_page_and_the_deadline_bounds_a_query() {
    let srv = serve();
    let cache = tempfile::tempdir().unwrap();
    // SearXNG: pages 1, 2, 3 of 2 results give 5 images.
    let mut sx = WebConfig::searxng(&format!("{}/", srv.base));
    sx.url_template = sx.url_template.replace("/search?", "/sx?");
    let src = WebSource::new(sx, Cache::new(cache.path().to_path_buf())).unwrap();
    let got = src.fetch("teal enamel mug", 5).unwrap();
    assert_eq!(got.images.len(), 5, "{:?}", got.errors);
    assert!(got.images[4].provenance.ends_with("ok1.png?p3i0"));
    // Google: 15 results in requests of at most 10 (num=10 start=1, then num=5 start=11).
    let mut g = WebConfig::google();
    g.url_template = format!("{}/g?num={{n}}&start={{start}}&q={{query}}", srv.base);
    g.key_env = None;
    g.engine_env = None;
    let src = WebSource::new(g, Cache::new(cache.path().to_path_buf())).unwrap();
    let urls = src.search("brass telescope", 15).unwrap();
    assert_eq!(urls.len(), 15);
    assert_eq!(urls[10], format!("{}/ok2.jpg?r11", srv.base));
    assert_eq!(MAX_NUM.load(Ordering::SeqCst), 10, "never more than 10 per request");
    assert_eq!(WebConfig::google().page_size, Some(10));
    // Deadline: one download at a time, each slower than the deadline: later ones are not started.
    let mut c = config(&srv.base, "search");
    c.timeout = Duration::from_secs(3);
    c.concurrency = 1;
    c.deadline = Duration::from_millis(300);
    let src = WebSource::new(c, Cache::new(cache.path().join("d"))).unwrap();
    let got = src.fetch("slow things", 10).unwrap();
    assert!(got.errors.iter().any(|e| e.reason.contains("deadline")), "{:?}", got.errors);
    // ok1, ok2, flaky and slow (started in time) at most; what comes after slow is not started.
    assert!(got.images.len() <= 4);
    let big = got.errors.iter().find(|e| e.source.ends_with("/big.png")).expect("big.png reported");
    assert!(big.reason.contains("deadline"), "{big:?}");
}
