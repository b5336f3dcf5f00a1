//! A provider-agnostic JSON image-search client.
//!
//! The search request is a GET of `url_template` with `{query}` (URL-encoded), `{n}`, `{key}`,
//! `{cx}`, and for paged APIs `{start}` (1-based index of the page's first result) or `{page}`
//! (1-based page number) substituted — pages are requested until `n` results are found, a page
//! adds none, or the query's overall `deadline` passes; `page_size` caps `{n}` per request
//! (Google's Custom Search JSON API allows 1–10) — the key and engine id come from environment variables named in the config,
//! never from files in the repository. The result URLs are found with two JSON pointers: `results`
//! to the array of results and `link` inside each result (Google Custom Search: `/items`, `/link`).
//! Each image is then downloaded with a per-request timeout, retried with exponential backoff on 5xx
//! answers, timeouts and dropped connections (3 attempts), capped in size, checked for an `image/*`
//! content type and PNG/JPEG magic bytes, and decoded; only http and https URLs are followed,
//! redirects included. Downloads run on at most `concurrency` threads. Results go through the
//! [`Cache`]; with `offline` only the cache is read.

use crate::cache::{Cache, Manifest};
use crate::{decode, Fetched, ImageError, ImageSource, Result, RetrieveError, Retrieved};
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Search provider settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WebConfig {
    /// Name used in the cache (different providers do not share results).
    pub name: String,
    /// Search URL with `{query}`, `{n}`, `{key}`, `{cx}`.
    pub url_template: String,
    /// Environment variable holding the API key (`{key}`), if the provider needs one.
    pub key_env: Option<String>,
    /// Environment variable holding the engine id (`{cx}`), if the provider needs one.
    pub engine_env: Option<String>,
    /// JSON pointer to the array of results.
    pub results: String,
    /// JSON pointer, inside one result, to its image URL.
    pub link: String,
    /// Per-request timeout.
    pub timeout: Duration,
    /// Attempts per request (first try included).
    pub attempts: u32,
    /// First backoff; doubled after each failed attempt.
    pub backoff: Duration,
    /// Largest accepted image, bytes.
    pub max_bytes: u64,
    /// Concurrent downloads.
    pub concurrency: usize,
    /// Read only the cache.
    pub offline: bool,
    /// Most results one request may ask for (`{n}` is capped to it; `None`: no cap).
    #[serde(default)]
    pub page_size: Option<usize>,
    /// Overall time for one query — search pages and downloads — besides the per-request timeout;
    /// downloads not started by then are reported as errors.
    #[serde(default = "default_deadline")]
    pub deadline: Duration,
}

fn default_deadline() -> Duration {
    Duration::from_secs(60)
}

/// Pages a search asks for at most.
const MAX_PAGES: usize = 10;

impl WebConfig {
    /// Google Custom Search JSON API (image search): key in `GOOGLE_API_KEY`, engine id in `GOOGLE_CSE_ID`.
    pub fn google() -> Self {
        Self {
            name: "google-cse".into(),
            url_template:
                "https://www.googleapis.com/customsearch/v1?key={key}&cx={cx}&searchType=image&num={n}&start={start}&q={query}"
                    .into(),
            key_env: Some("GOOGLE_API_KEY".into()),
            engine_env: Some("GOOGLE_CSE_ID".into()),
            results: "/items".into(),
            link: "/link".into(),
            page_size: Some(10),
            ..Self::generic("")
        }
    }

    /// SearXNG's JSON API at `base_url` (a self-hostable metasearch engine a lab can run; its
    /// settings must enable the `json` format): `/search?q=…&format=json&categories=images&pageno=…`,
    /// results at `/results`, image URLs at `/img_src`; no key.
    pub fn searxng(base_url: &str) -> Self {
        Self {
            name: "searxng".into(),
            url_template: format!(
                "{}/search?q={{query}}&format=json&categories=images&pageno={{page}}",
                base_url.trim_end_matches('/')
            ),
            results: "/results".into(),
            link: "/img_src".into(),
            ..Self::generic("")
        }
    }

    /// A generic endpoint answering `{"results": [{"url": …}, …]}` for `url_template`.
    pub fn generic(url_template: &str) -> Self {
        Self {
            name: "generic".into(),
            url_template: url_template.into(),
            key_env: None,
            engine_env: None,
            results: "/results".into(),
            link: "/url".into(),
            timeout: Duration::from_secs(10),
            attempts: 3,
            backoff: Duration::from_millis(200),
            max_bytes: 10 << 20,
            concurrency: 4,
            offline: false,
            page_size: None,
            deadline: default_deadline(),
        }
    }
}

fn encode(q: &str) -> String {
    q.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' => (b as char).to_string(),
            b' ' => "+".into(),
            _ => format!("%{b:02X}"),
        })
        .collect()
}

/// The web source.
pub struct WebSource {
    /// Settings.
    pub config: WebConfig,
    /// The cache.
    pub cache: Cache,
    client: reqwest::blocking::Client,
}

/// One download's outcome: the bytes and the decoded image, or why not.
type Download = std::result::Result<(Vec<u8>, Retrieved), String>;

enum Attempt {
    Retry(String),
    Fail(String),
}

impl WebSource {
    /// A source with `config` caching into `cache`.
    pub fn new(config: WebConfig, cache: Cache) -> Result<Self> {
        let client = reqwest::blocking::Client::builder()
            .timeout(config.timeout)
            .redirect(reqwest::redirect::Policy::custom(|attempt| {
                if !matches!(attempt.url().scheme(), "http" | "https") {
                    let to = attempt.url().to_string();
                    attempt.error(format!("redirect to a non-http(s) URL {to}"))
                } else if attempt.previous().len() > 5 {
                    attempt.error("more than 5 redirects")
                } else {
                    attempt.follow()
                }
            }))
            .user_agent(concat!("modnav/", env!("CARGO_PKG_VERSION")))
            .build()
            .map_err(|e| RetrieveError::Search { query: String::new(), reason: format!("HTTP client: {e}") })?;
        Ok(Self { config, cache, client })
    }

    fn env(&self, var: &Option<String>, what: &str) -> Result<String> {
        match var {
            None => Ok(String::new()),
            Some(v) => std::env::var(v).map_err(|_| {
                modnav_core::InputError::new(
                    "",
                    v.as_str(),
                    format!("the {what} of the {} search API in this environment variable", self.config.name),
                )
                .into()
            }),
        }
    }

    fn get_once(&self, url: &str, image: bool) -> std::result::Result<Vec<u8>, Attempt> {
        let parsed = reqwest::Url::parse(url).map_err(|e| Attempt::Fail(format!("bad URL: {e}")))?;
        if !matches!(parsed.scheme(), "http" | "https") {
            return Err(Attempt::Fail(format!("only http and https URLs are fetched, not {}:", parsed.scheme())));
        }
        let resp = self.client.get(parsed).send().map_err(|e| {
            if e.is_timeout() {
                Attempt::Retry(format!("timed out after {:?}", self.config.timeout))
            } else if e.is_redirect() || e.is_builder() {
                Attempt::Fail(format!("{e}"))
            } else if e.is_connect() || e.is_request() {
                Attempt::Retry(format!("connection failed: {e}"))
            } else {
                Attempt::Fail(format!("{e}"))
            }
        })?;
        let status = resp.status();
        if status.is_server_error() {
            return Err(Attempt::Retry(format!("HTTP {status}")));
        }
        if status.is_redirection() {
            let to = resp.headers().get(reqwest::header::LOCATION).and_then(|v| v.to_str().ok()).unwrap_or("?");
            return Err(Attempt::Fail(format!(
                "HTTP {status}: redirect to {to} not followed (only http and https URLs are fetched)"
            )));
        }
        if !status.is_success() {
            return Err(Attempt::Fail(format!("HTTP {status}")));
        }
        if image {
            let ct = resp.headers().get(reqwest::header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
            if !ct.starts_with("image/") {
                return Err(Attempt::Fail(format!("content type `{ct}` is not image/*")));
            }
            if let Some(len) = resp.content_length() {
                if len > self.config.max_bytes {
                    return Err(Attempt::Fail(format!("{len} bytes exceeds the {} byte cap", self.config.max_bytes)));
                }
            }
        }
        let mut body = Vec::new();
        let cap = if image { self.config.max_bytes } else { 4 << 20 };
        resp.take(cap + 1).read_to_end(&mut body).map_err(|e| {
            if e.to_string().contains("timed out") {
                Attempt::Retry(format!("timed out reading the body after {:?}", self.config.timeout))
            } else {
                Attempt::Retry(format!("reading the body: {e}"))
            }
        })?;
        if body.len() as u64 > cap {
            return Err(Attempt::Fail(format!("body exceeds the {cap} byte cap")));
        }
        Ok(body)
    }

    /// GET with retries on 5xx, timeouts and dropped connections.
    fn get(&self, url: &str, image: bool) -> std::result::Result<Vec<u8>, String> {
        let mut wait = self.config.backoff;
        let mut last = String::new();
        for attempt in 1..=self.config.attempts.max(1) {
            match self.get_once(url, image) {
                Ok(b) => return Ok(b),
                Err(Attempt::Fail(e)) => return Err(e),
                Err(Attempt::Retry(e)) => {
                    last = format!("{e} (attempt {attempt} of {})", self.config.attempts);
                    if attempt < self.config.attempts {
                        std::thread::sleep(wait);
                        wait *= 2;
                    }
                }
            }
        }
        Err(last)
    }

    /// The result URLs of a search (up to `n`, paging as the template allows).
    pub fn search(&self, query: &str, n: usize) -> Result<Vec<String>> {
        self.search_until(query, n, std::time::Instant::now() + self.config.deadline)
    }

    fn search_until(&self, query: &str, n: usize, until: std::time::Instant) -> Result<Vec<String>> {
        let key = self.env(&self.config.key_env, "API key")?;
        let cx = self.env(&self.config.engine_env, "engine id")?;
        let t = &self.config.url_template;
        let paged = t.contains("{start}") || t.contains("{page}");
        let fail = |reason: String| RetrieveError::Search { query: query.into(), reason };
        let mut links: Vec<String> = Vec::new();
        for page in 1..=if paged { MAX_PAGES } else { 1 } {
            if links.len() >= n {
                break;
            }
            if std::time::Instant::now() >= until && page > 1 {
                break;
            }
            let want = (n - links.len()).min(self.config.page_size.unwrap_or(usize::MAX)).max(1);
            let url = t
                .replace("{query}", &encode(query))
                .replace("{n}", &want.to_string())
                .replace("{start}", &(links.len() + 1).to_string())
                .replace("{page}", &page.to_string())
                .replace("{key}", &encode(&key))
                .replace("{cx}", &encode(&cx));
            let body = self.get(&url, false).map_err(|e| fail(format!("page {page}: {e}")))?;
            let json: serde_json::Value =
                serde_json::from_slice(&body).map_err(|e| fail(format!("the search answer is not JSON: {e}")))?;
            let list = json.pointer(&self.config.results).and_then(|v| v.as_array()).ok_or_else(|| {
                fail(format!("the search answer has no array at JSON pointer `{}`", self.config.results))
            })?;
            let before = links.len();
            for r in list {
                if let Some(u) = r.pointer(&self.config.link).and_then(|v| v.as_str()) {
                    if links.len() < n && !links.iter().any(|l| l == u) {
                        links.push(u.to_string());
                    }
                }
            }
            if links.len() == before {
                break;
            }
        }
        Ok(links)
    }
}

impl ImageSource for WebSource {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn fetch(&self, query: &str, n: usize) -> Result<Fetched> {
        if let Some(m) = self.cache.manifest(&self.config.name, query) {
            if m.requested >= n || m.images.len() >= n || self.config.offline {
                if let Some(f) = self.cache.get(&self.config.name, query, n) {
                    return Ok(f);
                }
            }
        }
        if self.config.offline {
            return Err(RetrieveError::NotCached { query: query.into(), cache: self.cache.root.display().to_string() });
        }
        let until = std::time::Instant::now() + self.config.deadline;
        let urls = self.search_until(query, n, until)?;
        let next = std::sync::atomic::AtomicUsize::new(0);
        let slots: Vec<std::sync::Mutex<Option<Download>>> = urls.iter().map(|_| std::sync::Mutex::new(None)).collect();
        std::thread::scope(|s| {
            for _ in 0..self.config.concurrency.clamp(1, urls.len().max(1)) {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    if i >= urls.len() {
                        break;
                    }
                    if std::time::Instant::now() >= until {
                        let d = self.config.deadline;
                        *slots[i].lock().unwrap_or_else(|p| p.into_inner()) =
                            Some(Err(format!("not downloaded: the query's deadline of {d:?} passed")));
                        continue;
                    }
                    let r = self.get(&urls[i], true).and_then(|bytes| {
                        let image = decode(&bytes)?;
                        let sha256 = crate::sha256_hex(&bytes);
                        Ok((bytes, Retrieved { image, provenance: urls[i].clone(), sha256 }))
                    });
                    *slots[i].lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
                });
            }
        });
        let mut out = Fetched::default();
        let mut entries = Vec::new();
        for (url, slot) in urls.iter().zip(slots) {
            match slot.into_inner().unwrap_or_else(|p| p.into_inner()) {
                Some(Ok((bytes, r))) => {
                    entries.push(self.cache.put_image(url, &bytes)?);
                    out.images.push(r);
                }
                Some(Err(reason)) => out.errors.push(ImageError { source: url.clone(), reason }),
                None => out.errors.push(ImageError { source: url.clone(), reason: "not attempted".into() }),
            }
        }
        let fetched_at = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        self.cache.put_manifest(&Manifest {
            query: query.into(),
            source: self.config.name.clone(),
            fetched_at,
            requested: n,
            images: entries,
        })?;
        Ok(out)
    }
}
