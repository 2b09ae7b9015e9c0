//! seigyo studio: the CDMTOOL-style design app (seed 003 §3) as a local web app.
//!
//! Three screens (seed 003 Table 2): the **parameter screen** (plant as an expression or as `Ap`, `Bp`
//! with a dead time; the method — CDM, PID rules, pole placement, Smith predictor — and its options), the
//! **design screen** (coefficient diagram, steps, Bode with margins and the roots side by side; a selected
//! parameter changed with +/- buttons whose step size is set by an indicator bar, a slider or a typed
//! value; "calculation optimize" runs the method's solver, seed 003 Table 3) and the **results list**
//! (saved designs with their key figures; open, rename, duplicate, delete, compare, export).
//!
//! The server ([`start`]) listens on 127.0.0.1 only and answers only requests that carry its access token
//! (`?token=` or the `X-Seigyo-Token` header; the page's first visit with `?token=` is redirected to `/`
//! with a session cookie, `HttpOnly; SameSite=Strict`, so the token appears in no later URL), name it in
//! exactly one `Host` header and in any absolute request URL (no DNS rebinding) and, when they have an
//! `Origin`, come from its own page. Bodies are limited to 256 KiB and must arrive within 10 s, headers
//! within 5 s ([`http`]); every response carries the security headers and a Content-Security-Policy that
//! allows only the page's own script, by its hash. Every computation runs on a bounded pool with a
//! cancellation token ([`jobs`]): cancelled at its deadline, by a newer request from the same tab, by the
//! tab's Cancel button or when its client goes away; storage, listing and the health check run beside the
//! pool and never wait for it. Designs are kept in SQLite ([`db`], the file created `0600`). The server
//! computes nothing itself: a document becomes a design of `seigyo_report::design` ([`compute`]), which
//! calls the core.

pub mod compute;
pub mod db;
pub mod http;
pub mod jobs;
pub mod model;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, Query, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::{Value, json};

use crate::compute::Failure;
use crate::db::{DbError, Store};
use crate::jobs::{Jobs, Kind, Stopped};
use crate::model::{Doc, FieldError};

/// How to start the studio.
#[derive(Clone, Debug)]
pub struct Config {
    /// Port on 127.0.0.1 (0: any free port).
    pub port: u16,
    /// The database file.
    pub db: PathBuf,
    /// The access token (default: 32 random bytes, hex).
    pub token: Option<String>,
    /// Longest a computation may take: then it is cancelled (its worker freed) and its request answered
    /// with an error.
    pub compute_deadline: Duration,
    /// Computations at a time (default: twice the number of cores, at least 4, so that two slow designs
    /// leave room for everyone else's; each is cancelled at its deadline anyway).
    pub workers: Option<usize>,
}

impl Config {
    /// Port 8750, the default database, a random token, a 10 s deadline.
    pub fn new() -> Config {
        Config {
            port: 8750,
            db: default_db_path(),
            token: None,
            compute_deadline: Duration::from_secs(10),
            workers: None,
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Config::new()
    }
}

/// `$SEIGYO_STUDIO_DB`, else `$XDG_DATA_HOME/seigyo/studio.sqlite3`, else
/// `$HOME/.local/share/seigyo/studio.sqlite3`, else `./seigyo-studio.sqlite3`.
pub fn default_db_path() -> PathBuf {
    if let Some(p) = std::env::var_os("SEIGYO_STUDIO_DB") {
        return PathBuf::from(p);
    }
    let base = std::env::var_os("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")));
    match base {
        Some(b) => b.join("seigyo").join("studio.sqlite3"),
        None => PathBuf::from("seigyo-studio.sqlite3"),
    }
}

struct AppState {
    store: Arc<Store>,
    token: String,
    /// The session cookie's value (random, this run's): what the page's requests carry after its first
    /// visit instead of the token.
    session: String,
    port: u16,
    jobs: Arc<Jobs>,
    deadline: Duration,
    csp: Arc<HeaderValue>,
}

/// A running studio.
pub struct Running {
    /// `http://127.0.0.1:PORT`.
    pub base: String,
    /// The access token.
    pub token: String,
    /// The port.
    pub port: u16,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
    jobs: Arc<Jobs>,
}

impl Running {
    /// The URL to open: the base with the token.
    pub fn url(&self) -> String {
        format!("{}/?token={}", self.base, self.token)
    }

    /// Blocks until the server stops (Ctrl-C).
    pub fn wait(mut self) {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    /// The compute pool's counters (also in `GET /api/health`).
    pub fn computations(&self) -> jobs::Counts {
        self.jobs.counts()
    }

    /// Stops the server and waits for it (running computations are cancelled).
    pub fn stop(mut self) {
        self.jobs.cancel_all();
        if let Some(s) = self.shutdown.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn random_token() -> Result<String, String> {
    let mut b = [0u8; 32];
    getrandom::fill(&mut b).map_err(|e| format!("no random source for the access token: {e}"))?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

/// Starts the server on a background thread; returns once it listens.
pub fn start(cfg: Config) -> Result<Running, String> {
    let store = Store::open(&cfg.db).map_err(|e| format!("{}: {e}", cfg.db.display()))?;
    let token = match cfg.token {
        Some(t) if t.len() >= 16 && t.chars().all(|c| c.is_ascii_alphanumeric()) => t,
        Some(_) => return Err("the access token must be at least 16 letters or digits".into()),
        None => random_token()?,
    };
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("seigyo-studio")
        .build()
        .map_err(|e| format!("cannot start the server runtime: {e}"))?;
    let listener = rt
        .block_on(tokio::net::TcpListener::bind(SocketAddr::from((
            [127, 0, 0, 1],
            cfg.port,
        ))))
        .map_err(|e| format!("cannot listen on 127.0.0.1:{}: {e}", cfg.port))?;
    let port = listener
        .local_addr()
        .map_err(|e| format!("cannot read the port: {e}"))?
        .port();
    let workers = cfg
        .workers
        .unwrap_or_else(|| (2 * std::thread::available_parallelism().map_or(2, |n| n.get())).max(4))
        .max(1);
    let jobs = Arc::new(Jobs::new(workers));
    let csp = HeaderValue::from_str(&http::content_security_policy(PAGE))
        .map_err(|e| format!("the page's Content-Security-Policy: {e}"))?;
    let state = Arc::new(AppState {
        store: Arc::new(store),
        token: token.clone(),
        session: random_token()?,
        port,
        jobs: jobs.clone(),
        deadline: cfg.compute_deadline,
        csp: Arc::new(csp),
    });
    let app = router(state);
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let on_signal = jobs.clone();
    let thread = std::thread::Builder::new()
        .name("seigyo-studio-server".into())
        .spawn(move || {
            rt.block_on(async move {
                let stop = async move {
                    tokio::select! {
                        _ = rx => {},
                        _ = tokio::signal::ctrl_c() => on_signal.cancel_all(),
                    }
                };
                http::serve(listener, app, stop).await;
            });
        })
        .map_err(|e| format!("cannot start the server thread: {e}"))?;
    Ok(Running {
        base: format!("http://127.0.0.1:{port}"),
        token,
        port,
        shutdown: Some(tx),
        thread: Some(thread),
        jobs,
    })
}

fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/api/health", get(health))
        .route("/api/default", get(default_doc))
        .route("/api/schema", get(schema))
        .route("/api/evaluate", post(evaluate))
        .route("/api/optimize", post(optimize))
        .route("/api/export", post(export_doc))
        .route("/api/designs", get(list).post(create))
        .route(
            "/api/designs/{id}",
            get(fetch).put(update).patch(rename).delete(remove),
        )
        .route("/api/designs/{id}/duplicate", post(duplicate))
        .route("/api/designs/{id}/export", get(export_saved))
        .route("/api/compare", post(compare))
        .route("/api/cancel", post(cancel))
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(http::MAX_BODY))
        // outermost last: the security headers on every answer, the guard's refusals included
        .layer(middleware::from_fn(http::read_body))
        .layer(middleware::from_fn_with_state(state.clone(), guard))
        .layer(middleware::from_fn({
            let csp = state.csp.clone();
            move |req, next| http::security_headers(csp.clone(), req, next)
        }))
        .with_state(state)
}

// ---------------------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------------------

/// An answer that is not a success: a status and `{"error": {"kind", "message", "fields"}}`.
#[derive(Debug)]
enum ApiError {
    Fields(Vec<FieldError>),
    Compute(String),
    BadRequest(String),
    NotFound(String),
    Conflict(String),
    Forbidden(String),
    Unauthorized,
    Busy,
    Timeout(Duration),
    /// Stopped before its answer: replaced by a newer request of the tab, or its Cancel button.
    Cancelled(&'static str),
    Internal(String),
}

impl ApiError {
    fn stopped(s: Stopped, deadline: Duration) -> ApiError {
        match s {
            Stopped::Superseded => {
                ApiError::Cancelled("cancelled: a newer request from this tab replaced it")
            }
            Stopped::Cancelled => ApiError::Cancelled("cancelled"),
            Stopped::Deadline => ApiError::Timeout(deadline),
            Stopped::Busy => ApiError::Busy,
            Stopped::Shutdown => ApiError::Internal("the studio is stopping".into()),
            Stopped::Failed(e) => ApiError::Internal(format!(
                "the computation failed unexpectedly ({e}); please report this design"
            )),
        }
    }
}

impl From<Failure> for ApiError {
    fn from(f: Failure) -> Self {
        match f {
            Failure::Fields(v) => ApiError::Fields(v),
            Failure::Compute(m) => ApiError::Compute(m),
            Failure::Input(m) => ApiError::BadRequest(m),
        }
    }
}

impl From<DbError> for ApiError {
    fn from(e: DbError) -> Self {
        match e {
            DbError::NotFound(_) => ApiError::NotFound(e.to_string()),
            DbError::Conflict(_) => ApiError::Conflict(e.to_string()),
            DbError::Sqlite(_) => ApiError::Internal(e.to_string()),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (status, kind, message, fields) = match self {
            ApiError::Fields(f) => (
                StatusCode::BAD_REQUEST,
                "invalid",
                f.iter()
                    .map(|e| format!("{}: {}", e.field, e.message))
                    .collect::<Vec<_>>()
                    .join("; "),
                f,
            ),
            ApiError::Compute(m) => (StatusCode::UNPROCESSABLE_ENTITY, "computation", m, vec![]),
            ApiError::BadRequest(m) => (StatusCode::BAD_REQUEST, "bad_request", m, vec![]),
            ApiError::NotFound(m) => (StatusCode::NOT_FOUND, "not_found", m, vec![]),
            ApiError::Conflict(m) => (StatusCode::CONFLICT, "conflict", m, vec![]),
            ApiError::Forbidden(m) => (StatusCode::FORBIDDEN, "forbidden", m, vec![]),
            ApiError::Unauthorized => (
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "missing or wrong access token: open the URL that `seigyo studio` printed".into(),
                vec![],
            ),
            ApiError::Busy => (
                StatusCode::SERVICE_UNAVAILABLE,
                "busy",
                "the studio is busy with other computations; try again".into(),
                vec![],
            ),
            ApiError::Timeout(d) => (
                StatusCode::SERVICE_UNAVAILABLE,
                "timeout",
                format!(
                    "the computation took longer than {} s and was stopped: simplify the design (lower degrees, a shorter delay)",
                    d.as_secs_f64()
                ),
                vec![],
            ),
            // 499: the client withdrew the request (nginx's "client closed request")
            ApiError::Cancelled(m) => (
                StatusCode::from_u16(499).unwrap_or(StatusCode::CONFLICT),
                "cancelled",
                m.to_string(),
                vec![],
            ),
            ApiError::Internal(m) => (StatusCode::INTERNAL_SERVER_ERROR, "internal", m, vec![]),
        };
        let body = json!({"error": {"kind": kind, "message": message, "fields": fields}});
        (status, Json(body)).into_response()
    }
}

type ApiResult = Result<Response, ApiError>;

/// Parses a request body. A value that is not what its field takes (a number that is text, `null`, out
/// of range or not whole) is refused naming the field in the document's terms (`plant.delay: a number is
/// required (empty, not a number or out of range)`), never with the parser's wording or position.
fn parse_json<T: for<'de> Deserialize<'de>>(b: &Bytes) -> Result<T, ApiError> {
    let de = &mut serde_json::Deserializer::from_slice(b);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        body_error(&path, &inner)
    })
}

/// The parser's message without its position (`... at line 1 column 503`).
fn without_position(e: &serde_json::Error) -> String {
    let m = e.to_string();
    match m.rfind(" at line ") {
        Some(i) if m[i..].contains(" column ") => m[..i].to_string(),
        _ => m,
    }
}

/// What a field takes, in words, from the parser's `expected ...`.
fn expected_words(msg: &str) -> Option<&'static str> {
    let exp = msg.rsplit_once("expected ")?.1;
    let e = exp.trim_end_matches(|c: char| c == '.' || c.is_whitespace());
    Some(match e {
        "f64" | "f32" => "a number (with a decimal point, e.g. 0.1)",
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number (0, 1, 2, ...)",
        "i64" | "i32" => "a whole number",
        "a boolean" => "true or false",
        "a string" => "text",
        _ if e.starts_with("a sequence") || e.starts_with("an array") => "a list",
        _ => return None,
    })
}

/// The error of a request body whose value at `path` (`doc.plant.delay`, `doc.cdm.gamma[1]`) the parser
/// refused.
fn body_error(path: &str, inner: &serde_json::Error) -> ApiError {
    use serde_json::error::Category;
    let msg = without_position(inner);
    let located = !(path.is_empty() || path == ".");
    match inner.classify() {
        Category::Io | Category::Eof => {
            ApiError::BadRequest(format!("the request body is incomplete JSON: {msg}"))
        }
        Category::Syntax if !(located && msg.contains("number out of range")) => {
            ApiError::BadRequest(format!("the request body is not valid JSON: {msg}"))
        }
        _ if !located => ApiError::BadRequest(format!("invalid request body: {msg}")),
        _ => {
            // `doc.cdm.gamma[1]` is the field `cdm.gamma`, its entry 2
            let p = path.strip_prefix("doc.").unwrap_or(path);
            let (field, entry) = match p.find('[') {
                Some(i) => {
                    let n = p[i + 1..]
                        .split(']')
                        .next()
                        .and_then(|x| x.parse::<usize>().ok());
                    (&p[..i], n)
                }
                None => (p, None),
            };
            let what = if msg.contains("number out of range") {
                "out of range: not a finite number".to_string()
            } else if msg.starts_with("invalid type: null") {
                match expected_words(&msg) {
                    Some(w) => format!(
                        "{w} is required (the value is empty, not a number or out of range)"
                    ),
                    None => "a value is required".to_string(),
                }
            } else if let (Some(w), Some(got)) = (
                expected_words(&msg),
                msg.strip_prefix("invalid type: ")
                    .or_else(|| msg.strip_prefix("invalid value: "))
                    .and_then(|r| r.split_once(", expected"))
                    .map(|(g, _)| g.to_string()),
            ) {
                let got = got
                    .replace("floating point ", "")
                    .replace("integer ", "")
                    .replace('`', "");
                format!("{w} is required, not {got}")
            } else {
                crate::model::serde_words(&msg).unwrap_or_else(|| msg.clone())
            };
            let what = match entry {
                Some(n) => format!("entry {}: {what}", n + 1),
                None => what,
            };
            ApiError::Fields(vec![FieldError::new(field, what)])
        }
    }
}

/// `[+-] digits [. digits] [(e|E) [+-] digits]` with at least one digit before the exponent.
fn is_decimal(t: &str) -> bool {
    let b = t.as_bytes();
    let mut i = 0;
    let run = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - s
    };
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let mut n = run(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        n += run(&mut i);
    }
    if n == 0 {
        return false;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if run(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

/// A number typed into a field (a query parameter): decimal digits with an optional point and exponent,
/// finite. A decimal comma is refused with the reading it would have had, never read as another number.
fn strict_number(field: &str, text: &str) -> Result<f64, FieldError> {
    let t = text.trim();
    let digits = |x: &str| !x.is_empty() && x.bytes().all(|b| b.is_ascii_digit());
    if t.is_empty() {
        return Err(FieldError::new(field, "enter a number"));
    }
    if let Some((a, b)) = t.split_once(',') {
        if digits(a.trim_start_matches(['+', '-'])) && digits(b) {
            return Err(FieldError::new(
                field,
                format!("use a decimal point: {a}.{b}, not {t}"),
            ));
        }
    }
    if !is_decimal(t) {
        return Err(FieldError::new(field, format!("'{t}' is not a number")));
    }
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(FieldError::new(
            field,
            format!("'{t}' is out of range: not a finite number"),
        )),
    }
}

/// The tab a request comes from (`X-Seigyo-Tab`, 1 to 64 letters, digits, `-`, `_`): a newer computation
/// of a tab replaces its older one, and the tab's Cancel button stops its computations.
fn tab_of(h: &HeaderMap) -> Result<Option<String>, ApiError> {
    let Some(v) = h.get("x-seigyo-tab") else {
        return Ok(None);
    };
    match v.to_str() {
        Ok(t)
            if (1..=64).contains(&t.len())
                && t.bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_') =>
        {
            Ok(Some(t.to_string()))
        }
        _ => Err(ApiError::BadRequest(
            "X-Seigyo-Tab must be 1 to 64 letters, digits, '-' or '_'".into(),
        )),
    }
}

/// Runs the computation `f` on the compute pool ([`jobs`]) with a cancellation token: cancelled at the
/// deadline, by a newer request of the same `kind` from the same tab, by the tab's Cancel button, and
/// when the request is dropped (its client gone).
async fn compute<T: Send + 'static>(
    st: &AppState,
    tab: Option<&str>,
    kind: Kind,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ApiError> {
    st.jobs
        .run(tab, kind, st.deadline, f)
        .await
        .map_err(|s| ApiError::stopped(s, st.deadline))
}

/// Runs storage work beside the compute pool (never waiting for a computation).
async fn storage<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::Internal(format!("the database task failed unexpectedly ({e})")))
}

// ---------------------------------------------------------------------------------------------------------
// Security: Host, Origin, token
// ---------------------------------------------------------------------------------------------------------

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

fn query_token(q: Option<&str>) -> Option<&str> {
    q?.split('&').find_map(|kv| kv.strip_prefix("token="))
}

/// The session cookie's name: with the port, so that two studios on one machine (cookies are per host, not
/// per port) do not replace each other's.
fn cookie_name(port: u16) -> String {
    format!("seigyo_session_{port}")
}

fn cookie_session<'a>(h: &'a HeaderMap, name: &str) -> Option<&'a str> {
    h.get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .find_map(|kv| {
            let (k, v) = kv.trim().split_once('=')?;
            (k == name).then_some(v)
        })
}

async fn guard(State(st): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    let h = req.headers();
    let hosts = [
        format!("127.0.0.1:{}", st.port),
        format!("localhost:{}", st.port),
    ];
    // exactly one Host (RFC 9112 §3.2: two are a bad request)
    if h.get_all(header::HOST).iter().count() > 1 {
        return ApiError::BadRequest("two Host headers: refused".into()).into_response();
    }
    let host = h
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if !hosts.iter().any(|x| x == host) {
        return ApiError::Forbidden(format!(
            "the Host header '{host}' is not this studio's (a DNS-rebinding guard): use http://127.0.0.1:{}/",
            st.port
        ))
        .into_response();
    }
    // an absolute request URL (`GET http://other/ HTTP/1.1`) names the host it is for: only this one
    if let Some(auth) = req.uri().authority() {
        let scheme_ok = req.uri().scheme_str().is_none_or(|s| s == "http");
        if !scheme_ok || !hosts.iter().any(|x| x == auth.as_str()) {
            return ApiError::Forbidden(format!(
                "the request URL names the host '{auth}', not this studio's: refused"
            ))
            .into_response();
        }
    }
    if let Some(o) = h.get(header::ORIGIN) {
        let o = o.to_str().unwrap_or("");
        if !hosts.iter().any(|x| o == format!("http://{x}")) {
            return ApiError::Forbidden(format!(
                "requests from the origin '{o}' are refused: only the studio's own page may call it"
            ))
            .into_response();
        }
    }
    let query = query_token(req.uri().query());
    let token_ok = h
        .get("x-seigyo-token")
        .and_then(|v| v.to_str().ok())
        .or(query)
        .is_some_and(|t| constant_time_eq(t.as_bytes(), st.token.as_bytes()));
    let cookie = cookie_name(st.port);
    let session_ok = cookie_session(h, &cookie)
        .is_some_and(|v| constant_time_eq(v.as_bytes(), st.session.as_bytes()));
    if !(token_ok || session_ok) {
        return ApiError::Unauthorized.into_response();
    }
    let set_cookie = (token_ok && !session_ok)
        .then(|| {
            HeaderValue::from_str(&format!(
                "{cookie}={}; Path=/; HttpOnly; SameSite=Strict",
                st.session
            ))
            .ok()
        })
        .flatten();
    // the page opened with ?token=: to `/` with the session cookie, so that the token stays in no URL
    // (history, bookmarks, an export link)
    if req.method() == axum::http::Method::GET
        && req.uri().path() == "/"
        && query.is_some()
        && token_ok
    {
        let mut r = (StatusCode::SEE_OTHER, [(header::LOCATION, "/")]).into_response();
        if let Some(c) = set_cookie {
            r.headers_mut().insert(header::SET_COOKIE, c);
        }
        return r;
    }
    let is_page = req.uri().path() == "/";
    let mut resp = next.run(req).await;
    if let (true, Some(c)) = (is_page, set_cookie) {
        resp.headers_mut().insert(header::SET_COOKIE, c);
    }
    resp
}

// ---------------------------------------------------------------------------------------------------------
// Handlers
// ---------------------------------------------------------------------------------------------------------

const PAGE: &str = include_str!("ui.html");

async fn page() -> Html<&'static str> {
    Html(PAGE)
}

async fn not_found() -> ApiError {
    ApiError::NotFound("no such page or endpoint".into())
}

/// The database's integrity and the compute pool's counters (`computations.running`: computations on a
/// worker now, a cancelled one until its worker is free). Never waits for the pool.
async fn health(State(st): State<Arc<AppState>>) -> ApiResult {
    let s = st.clone();
    let ok = storage(move || s.store.integrity()).await??;
    Ok(Json(json!({
        "ok": ok == "ok",
        "database": ok,
        "computations": st.jobs.counts(),
        "deadline_s": st.deadline.as_secs_f64(),
    }))
    .into_response())
}

/// `POST /api/cancel`: stops every computation of the tab (`X-Seigyo-Tab`); their requests are answered
/// `499 cancelled`. Returns how many were stopped.
async fn cancel(State(st): State<Arc<AppState>>, headers: HeaderMap) -> ApiResult {
    let tab = tab_of(&headers)?.ok_or_else(|| {
        ApiError::BadRequest("a cancel names its tab in the X-Seigyo-Tab header".into())
    })?;
    let n = st.jobs.cancel_tab(&tab);
    Ok(Json(json!({"cancelled": n})).into_response())
}

/// The core's tables of choices (methods, rules, forms, structures, placements, criteria) with their labels
/// and each method's parameter schema, the rules the design screen's "calculation optimize" runs, and the
/// methods that have a card of their own.
async fn schema() -> Json<Value> {
    let rules: Vec<seigyo::design::Choice> = crate::model::rules()
        .into_iter()
        .map(|r| seigyo::design::Choice {
            name: r.name(),
            label: r.label(),
        })
        .collect();
    let mut v = serde_json::to_value(seigyo::design::schema()).unwrap_or(Value::Null);
    v["studio_rules"] = json!(rules);
    // the methods with a card of their own; every other method of `methods` gets the generic card
    v["studio_cards"] = json!(crate::model::DEDICATED);
    Json(v)
}

async fn default_doc() -> Json<Doc> {
    Json(Doc::default())
}

/// `{"doc": Doc, "set": {"key": K, "value": V}}` (`set` optional).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvalRequest {
    doc: Doc,
    set: Option<SetParam>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SetParam {
    key: String,
    value: f64,
}

async fn run_eval(st: &AppState, headers: &HeaderMap, body: Bytes, solve: bool) -> ApiResult {
    let tab = tab_of(headers)?;
    let r: EvalRequest = parse_json(&body)?;
    let mut doc = r.doc;
    let mut solve = solve;
    if let Some(s) = r.set {
        compute::set_param(&mut doc, &s.key, s.value).map_err(|e| ApiError::Fields(vec![e]))?;
        // a target changed: solve again (seed 003 Table 4's "calculation optimize" on the new targets)
        solve |= s.key.starts_with("cdm.gamma") || s.key == "cdm.tau" || s.key == "smith.lambda";
    }
    let ev = compute(st, tab.as_deref(), Kind::Design, move || {
        compute::evaluate(&doc, solve)
    })
    .await??;
    let summary = compute::summary(&ev);
    let mut v = serde_json::to_value(&ev).map_err(|e| ApiError::Internal(e.to_string()))?;
    v["summary"] = summary;
    Ok(Json(v).into_response())
}

async fn evaluate(State(st): State<Arc<AppState>>, headers: HeaderMap, body: Bytes) -> ApiResult {
    run_eval(&st, &headers, body, false).await
}

async fn optimize(State(st): State<Arc<AppState>>, headers: HeaderMap, body: Bytes) -> ApiResult {
    run_eval(&st, &headers, body, true).await
}

async fn list(State(st): State<Arc<AppState>>) -> ApiResult {
    let s = st.clone();
    let rows = storage(move || s.store.list()).await??;
    Ok(Json(json!({"designs": rows})).into_response())
}

fn parse_id(id: &str) -> Result<i64, ApiError> {
    id.parse::<i64>()
        .ok()
        .filter(|x| *x > 0)
        .ok_or_else(|| ApiError::BadRequest(format!("'{id}' is not a design id")))
}

async fn fetch(State(st): State<Arc<AppState>>, Path(id): Path<String>) -> ApiResult {
    let id = parse_id(&id)?;
    let s = st.clone();
    let saved = storage(move || s.store.get(id)).await??;
    Ok(Json(saved).into_response())
}

/// Evaluates `doc` on the compute pool (so that the list's key figures are the design's own), then saves
/// it beside the pool.
async fn save(
    st: &Arc<AppState>,
    headers: &HeaderMap,
    doc: Doc,
    existing: Option<(i64, i64)>,
) -> ApiResult {
    let tab = tab_of(headers)?;
    let (doc, summary) = compute(st, tab.as_deref(), Kind::Save, move || {
        compute::evaluate(&doc, false).map(|ev| {
            let summary = compute::summary(&ev);
            (ev.doc, summary)
        })
    })
    .await??;
    let s = st.clone();
    let row = storage(move || match existing {
        None => s.store.create(&doc, &summary),
        Some((id, version)) => s.store.update(id, version, &doc, &summary),
    })
    .await??;
    Ok((StatusCode::OK, Json(row)).into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SaveRequest {
    doc: Doc,
    version: Option<i64>,
}

async fn create(State(st): State<Arc<AppState>>, headers: HeaderMap, body: Bytes) -> ApiResult {
    let r: SaveRequest = parse_json(&body)?;
    save(&st, &headers, r.doc, None).await
}

async fn update(
    State(st): State<Arc<AppState>>,
    Path(id): Path<String>,
    headers: HeaderMap,
    body: Bytes,
) -> ApiResult {
    let id = parse_id(&id)?;
    let r: SaveRequest = parse_json(&body)?;
    let version = r.version.ok_or_else(|| {
        ApiError::BadRequest("an update names the version it replaces (`version`)".into())
    })?;
    save(&st, &headers, r.doc, Some((id, version))).await
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenameRequest {
    name: String,
}

async fn rename(State(st): State<Arc<AppState>>, Path(id): Path<String>, body: Bytes) -> ApiResult {
    let id = parse_id(&id)?;
    let r: RenameRequest = parse_json(&body)?;
    let name = r.name.trim().to_string();
    if name.is_empty() || name.chars().count() > 120 {
        return Err(ApiError::Fields(vec![FieldError::new(
            "name",
            "a name of 1 to 120 characters",
        )]));
    }
    let s = st.clone();
    let row = storage(move || s.store.rename(id, &name)).await??;
    Ok(Json(row).into_response())
}

async fn duplicate(State(st): State<Arc<AppState>>, Path(id): Path<String>) -> ApiResult {
    let id = parse_id(&id)?;
    let s = st.clone();
    let row = storage(move || s.store.duplicate(id)).await??;
    Ok(Json(row).into_response())
}

async fn remove(State(st): State<Arc<AppState>>, Path(id): Path<String>) -> ApiResult {
    let id = parse_id(&id)?;
    let s = st.clone();
    storage(move || s.store.delete(id)).await??;
    Ok(Json(json!({"deleted": id})).into_response())
}

/// The query of `GET /api/designs/{id}/export`: `format` = `toml` (a design file for `seigyo design`),
/// `html` (the report) or `runtime` (Rust for `seigyo-runtime`, with the sample time `ts` in seconds,
/// default 0.01, and `algorithm` = `position` | `velocity`). Every value is read strictly: a `ts` that is
/// not a positive number is refused naming `ts`, an unknown parameter naming itself.
struct ExportQuery {
    format: String,
    ts: Option<f64>,
    algorithm: Option<String>,
}

impl ExportQuery {
    fn parse(pairs: Vec<(String, String)>) -> Result<ExportQuery, ApiError> {
        let mut q = ExportQuery {
            format: String::new(),
            ts: None,
            algorithm: None,
        };
        let mut format = None;
        for (k, v) in pairs {
            match k.as_str() {
                "format" => format = Some(v),
                "ts" => {
                    q.ts = Some(strict_number("ts", &v).map_err(|e| ApiError::Fields(vec![e]))?)
                }
                "algorithm" => q.algorithm = Some(v),
                "token" => {}
                other => {
                    return Err(ApiError::BadRequest(format!(
                        "unknown export parameter '{other}' (format, ts, algorithm)"
                    )));
                }
            }
        }
        q.format = format.ok_or_else(|| {
            ApiError::BadRequest("an export names its format: toml, html or runtime".into())
        })?;
        Ok(q)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExportRequest {
    doc: Doc,
    format: String,
    ts: Option<f64>,
    algorithm: Option<String>,
}

/// A file name from a design name: letters, digits, `-` and `_` only.
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(60)
        .collect();
    if s.trim_matches('_').is_empty() {
        "design".into()
    } else {
        s
    }
}

fn export_body(
    doc: &Doc,
    format: &str,
    ts: Option<f64>,
    alg: Option<&str>,
) -> Result<(String, &'static str, String), ApiError> {
    let stem = file_stem(&doc.name);
    match format {
        "toml" => {
            let f = compute::design_file(doc).map_err(ApiError::Fields)?;
            let text = toml::to_string(&f).map_err(|e| ApiError::Internal(e.to_string()))?;
            Ok((
                format!(
                    "# seigyo design file, exported by seigyo studio. Run: seigyo design {stem}.toml -o out\n{text}"
                ),
                "application/toml; charset=utf-8",
                format!("{stem}.toml"),
            ))
        }
        "html" => {
            let f = compute::design_file(doc).map_err(ApiError::Fields)?;
            let text = toml::to_string(&f).map_err(|e| ApiError::Internal(e.to_string()))?;
            let r = seigyo_report::design::build(&text, &stem)
                .map_err(|e| ApiError::Compute(e.to_string()))?;
            Ok((r.html, "text/html; charset=utf-8", format!("{stem}.html")))
        }
        "runtime" => {
            let ts = ts.unwrap_or(0.01);
            if !(ts > 0.0 && ts <= 1e4) {
                return Err(ApiError::Fields(vec![FieldError::new(
                    "ts",
                    format!("the sample time must be positive (s), at most 1e4 s, not {ts}"),
                )]));
            }
            let code = compute::runtime_code(doc, ts, alg.unwrap_or("position"))?;
            Ok((code, "text/x-rust; charset=utf-8", format!("{stem}.rs")))
        }
        other => Err(ApiError::BadRequest(format!(
            "export format must be toml, html or runtime, not '{other}'"
        ))),
    }
}

fn attachment(body: String, ctype: &'static str, file: String) -> Response {
    let mut h = HeaderMap::new();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(ctype));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{file}\"")) {
        h.insert(header::CONTENT_DISPOSITION, v);
    }
    (StatusCode::OK, h, body).into_response()
}

async fn export_doc(State(st): State<Arc<AppState>>, headers: HeaderMap, body: Bytes) -> ApiResult {
    let tab = tab_of(&headers)?;
    let r: ExportRequest = parse_json(&body)?;
    let (b, t, f) = compute(&st, tab.as_deref(), Kind::Export, move || {
        export_body(&r.doc, &r.format, r.ts, r.algorithm.as_deref())
    })
    .await??;
    Ok(attachment(b, t, f))
}

async fn export_saved(
    State(st): State<Arc<AppState>>,
    Path(id): Path<String>,
    headers: HeaderMap,
    Query(q): Query<Vec<(String, String)>>,
) -> ApiResult {
    let id = parse_id(&id)?;
    let tab = tab_of(&headers)?;
    let q = ExportQuery::parse(q)?;
    let s = st.clone();
    let saved = storage(move || s.store.get(id)).await??;
    let (b, t, f) = compute(&st, tab.as_deref(), Kind::Export, move || {
        export_body(&saved.doc, &q.format, q.ts, q.algorithm.as_deref())
    })
    .await??;
    Ok(attachment(b, t, f))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CompareRequest {
    a: i64,
    b: i64,
}

async fn compare(State(st): State<Arc<AppState>>, headers: HeaderMap, body: Bytes) -> ApiResult {
    let tab = tab_of(&headers)?;
    let r: CompareRequest = parse_json(&body)?;
    let s = st.clone();
    let (sa, sb) =
        storage(move || -> Result<_, ApiError> { Ok((s.store.get(r.a)?, s.store.get(r.b)?)) })
            .await??;
    let v = compute(
        &st,
        tab.as_deref(),
        Kind::Compare,
        move || -> Result<Value, ApiError> {
            let mut out = json!({});
            let (da, db) = (sa.doc.clone(), sb.doc.clone());
            out["overlay"] = compute::compare_figures(&da, &db)?
                .into_iter()
                .map(|(k, svg)| (k, Value::String(svg)))
                .collect::<serde_json::Map<_, _>>()
                .into();
            for (k, id, saved) in [("a", r.a, &sa), ("b", r.b, &sb)] {
                let ev = compute::evaluate(&saved.doc, false)?;
                let mut v =
                    serde_json::to_value(&ev).map_err(|e| ApiError::Internal(e.to_string()))?;
                v["id"] = json!(id);
                v["name"] = json!(saved.row.name);
                out[k] = v;
            }
            Ok(out)
        },
    )
    .await??;
    Ok(Json(v).into_response())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn numbers_are_read_strictly() {
        for (t, v) in [
            ("0.01", 0.01),
            ("1e-3", 1e-3),
            ("+2", 2.0),
            (".5", 0.5),
            ("5.", 5.0),
        ] {
            assert_eq!(strict_number("ts", t).unwrap(), v, "{t}");
        }
        for (t, words) in [
            ("0,01", "use a decimal point: 0.01"),
            ("", "enter a number"),
            ("abc", "not a number"),
            ("1e400", "out of range"),
            ("inf", "not a number"),
            ("NaN", "not a number"),
            ("0x10", "not a number"),
            ("1e", "not a number"),
            (".", "not a number"),
            ("1 2", "not a number"),
        ] {
            let e = strict_number("ts", t).unwrap_err();
            assert_eq!(e.field, "ts");
            assert!(e.message.contains(words), "{t}: {}", e.message);
        }
    }

    #[test]
    fn parser_errors_name_the_field_in_words() {
        #[derive(Deserialize, Debug)]
        #[allow(dead_code)]
        struct R {
            doc: Doc,
        }
        let fields = |body: &str| match parse_json::<R>(&Bytes::from(body.to_string())) {
            Err(ApiError::Fields(f)) => f,
            other => panic!("{body}: {other:?}"),
        };
        let f = fields(r#"{"doc": {"plant": {"delay": null}}}"#);
        assert_eq!(f[0].field, "plant.delay");
        assert!(f[0].message.starts_with("a number"), "{}", f[0].message);
        let f = fields(r#"{"doc": {"cdm": {"ac_deg": 1.5}}}"#);
        assert_eq!(f[0].field, "cdm.ac_deg");
        assert_eq!(
            f[0].message,
            "a whole number (0, 1, 2, ...) is required, not 1.5"
        );
        let f = fields(r#"{"doc": {"cdm": {"gamma": [2.5, "x"]}}}"#);
        assert_eq!(f[0].field, "cdm.gamma");
        assert!(
            f[0].message.starts_with("entry 2: a number"),
            "{}",
            f[0].message
        );
        let f = fields(r#"{"doc": {"spec": {"ms": 1e400}}}"#);
        assert_eq!(
            (f[0].field.as_str(), f[0].message.as_str()),
            ("spec.ms", "out of range: not a finite number")
        );
        assert!(matches!(
            parse_json::<R>(&Bytes::from("{\"doc\": {")),
            Err(ApiError::BadRequest(_))
        ));
    }
}
