//! The studio's security table (issue 18 item 8): every probe, what is expected and what was observed,
//! printed as a table (`cargo test -p seigyo-studio --test security -- --nocapture`) and asserted.
//!
//! | probe | expected |
//! |---|---|
//! | a client that sends half its headers, then nothing | the connection closed after the 5 s header timeout |
//! | a kept-alive connection left idle after its answer | closed after the same timeout |
//! | 50 such clients at once | all closed after the timeout; a normal request answered meanwhile |
//! | a body announced as 100 MB | 413 at once, without waiting for it |
//! | a body announced as 1000 bytes, 10 sent | 408 after the 10 s body timeout |
//! | two `Host` headers | 400 |
//! | an absolute request URL naming another host | 403 (this studio's own: 200) |
//! | no token, a wrong token, a wrong session cookie | 401, with the security headers |
//! | a foreign `Host`, a foreign `Origin` | 403, with the security headers |
//! | an unknown path, an oversized body, a late body | 404, 413, 408, with the security headers |
//! | the page's Content-Security-Policy | `script-src` only the page script's SHA-256, no `'unsafe-inline'` or `'unsafe-eval'`; `default-src 'none'`, `frame-ancestors 'none'` |
//! | the first visit with `?token=` | 303 to `/` with a session cookie `HttpOnly; SameSite=Strict`; the page and the API answer on the cookie alone; the page has no token in it |
//! | the database file | created `0600` (its WAL file too), its new directory `0700` |
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use common::{Answer, raw};

struct Table {
    rows: Vec<(String, String, String, bool)>,
}

impl Table {
    fn row(&mut self, probe: &str, expected: &str, observed: String, ok: bool) {
        self.rows
            .push((probe.into(), expected.into(), observed, ok));
    }
    fn finish(self) {
        println!("| probe | expected | observed | |\n|---|---|---|---|");
        for (p, e, o, ok) in &self.rows {
            println!("| {p} | {e} | {o} | {} |", if *ok { "ok" } else { "FAIL" });
        }
        let failed: Vec<&String> = self.rows.iter().filter(|r| !r.3).map(|r| &r.0).collect();
        assert!(failed.is_empty(), "failed probes: {failed:?}");
    }
}

fn studio() -> (seigyo_studio::Running, std::path::PathBuf) {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "seigyo-studio-security-{}-{}",
        std::process::id(),
        N.fetch_add(1, std::sync::atomic::Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let mut cfg = seigyo_studio::Config::new();
    cfg.port = 0;
    cfg.db = dir.join("data").join("studio.sqlite3");
    (seigyo_studio::start(cfg).unwrap(), dir)
}

/// Sends `head` (and `body`), then waits for the server: its answer, and how long it took to answer or
/// close the connection.
fn probe(port: u16, head: &str, body: &[u8]) -> (Option<Answer>, Duration) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(40))).unwrap();
    let t0 = Instant::now();
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body).unwrap();
    let mut buf = Vec::new();
    let _ = s.read_to_end(&mut buf);
    let dt = t0.elapsed();
    let text = String::from_utf8_lossy(&buf);
    let answer = text.split_once("\r\n\r\n").map(|(head, rest)| {
        let mut lines = head.lines();
        let status = lines
            .next()
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|c| c.parse().ok())
            .unwrap_or(0);
        let headers = lines
            .filter_map(|l| l.split_once(':'))
            .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
            .collect();
        Answer {
            status,
            headers,
            body: rest.to_string(),
        }
    });
    (answer, dt)
}

const SECURITY_HEADERS: [&str; 5] = [
    "content-security-policy",
    "x-content-type-options",
    "x-frame-options",
    "referrer-policy",
    "cache-control",
];

fn has_security_headers(a: &Answer) -> bool {
    SECURITY_HEADERS.iter().all(|h| a.header(h).is_some())
        && a.header("x-content-type-options") == Some("nosniff")
        && a.header("x-frame-options") == Some("DENY")
}

#[test]
fn slow_and_partial_requests_are_cut_off() {
    let (running, dir) = studio();
    let port = running.port;
    let host = format!("127.0.0.1:{port}");
    let token = running.token.clone();
    let mut t = Table { rows: vec![] };

    // half the headers, then nothing (slowloris)
    let (a, dt) = probe(port, &format!("GET / HTTP/1.1\r\nHost: {host}\r\n"), b"");
    t.row(
        "half the headers, then nothing",
        "closed after the 5 s header timeout",
        format!(
            "closed after {:.1} s ({})",
            dt.as_secs_f64(),
            a.map_or("no answer".into(), |a| format!("status {}", a.status))
        ),
        dt >= Duration::from_millis(4500) && dt < Duration::from_secs(9),
    );

    // a kept-alive connection left idle after its answer
    let idle = {
        let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(40))).unwrap();
        s.write_all(
            format!("GET /api/default HTTP/1.1\r\nHost: {host}\r\nX-Seigyo-Token: {token}\r\n\r\n")
                .as_bytes(),
        )
        .unwrap();
        // the answer (Content-Length bytes after the head), then the wait for the server to close
        let mut buf = Vec::new();
        let mut chunk = [0u8; 4096];
        let answered = loop {
            let n = s.read(&mut chunk).unwrap_or(0);
            if n == 0 {
                break false;
            }
            buf.extend_from_slice(&chunk[..n]);
            let text = String::from_utf8_lossy(&buf).to_string();
            if let Some((head, body)) = text.split_once("\r\n\r\n") {
                let len = head
                    .lines()
                    .find_map(|l| {
                        l.to_ascii_lowercase()
                            .strip_prefix("content-length:")
                            .map(|v| v.trim().to_string())
                    })
                    .and_then(|v| v.parse::<usize>().ok())
                    .unwrap_or(0);
                if body.len() >= len {
                    break true;
                }
            }
        };
        let t0 = Instant::now();
        let closed = matches!(s.read(&mut chunk), Ok(0) | Err(_));
        (answered, closed, t0.elapsed())
    };
    t.row(
        "a kept-alive connection, idle after its answer",
        "closed after the 5 s header timeout",
        format!(
            "answered: {}; closed: {} after {:.1} s",
            idle.0,
            idle.1,
            idle.2.as_secs_f64()
        ),
        idle.0
            && idle.1
            && idle.2 >= Duration::from_millis(4500)
            && idle.2 < Duration::from_secs(9),
    );

    // 50 of them at once; a normal request answered meanwhile
    let t0 = Instant::now();
    let slow: Vec<_> = (0..50)
        .map(|_| {
            let h = host.clone();
            std::thread::spawn(move || {
                probe(port, &format!("GET / HTTP/1.1\r\nHost: {h}\r\n"), b"").1
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let t1 = Instant::now();
    let ok = raw(
        port,
        "GET",
        "/api/default",
        &[("Host", &host), ("X-Seigyo-Token", &token)],
        b"",
    );
    let normal = t1.elapsed();
    let held: Vec<Duration> = slow.into_iter().map(|h| h.join().unwrap()).collect();
    let longest = held.iter().max().copied().unwrap_or_default();
    t.row(
        "50 slow-header clients at once",
        "all closed after the timeout; a normal request answered meanwhile",
        format!(
            "all closed within {:.1} s of their start ({:.1} s in all); the normal request: {} in {} ms",
            longest.as_secs_f64(),
            t0.elapsed().as_secs_f64(),
            ok.status,
            normal.as_millis()
        ),
        longest < Duration::from_secs(9) && ok.status == 200 && normal < Duration::from_secs(2),
    );

    // a body announced as 100 MB: refused at once
    let (a, dt) = probe(
        port,
        &format!(
            "POST /api/evaluate HTTP/1.1\r\nHost: {host}\r\nX-Seigyo-Token: {token}\r\nContent-Type: application/json\r\nContent-Length: 100000000\r\n\r\n"
        ),
        b"{\"doc\":",
    );
    let status = a.as_ref().map_or(0, |a| a.status);
    t.row(
        "a body announced as 100 MB, not sent",
        "413 at once",
        format!("{status} after {} ms", dt.as_millis()),
        status == 413
            && dt < Duration::from_secs(2)
            && a.as_ref().is_some_and(has_security_headers),
    );

    // a body announced as 1000 bytes, 10 sent: 408 after the body timeout
    let (a, dt) = probe(
        port,
        &format!(
            "POST /api/evaluate HTTP/1.1\r\nHost: {host}\r\nX-Seigyo-Token: {token}\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n"
        ),
        b"{\"doc\": {}",
    );
    let status = a.as_ref().map_or(0, |a| a.status);
    t.row(
        "a body announced as 1000 bytes, 10 sent",
        "408 after the 10 s body timeout",
        format!("{status} after {:.1} s", dt.as_secs_f64()),
        status == 408
            && dt >= Duration::from_millis(9500)
            && dt < Duration::from_secs(15)
            && a.as_ref().is_some_and(has_security_headers),
    );
    // the server still serves
    let after = raw(
        port,
        "GET",
        "/api/health",
        &[("Host", &host), ("X-Seigyo-Token", &token)],
        b"",
    );
    t.row(
        "a request after the slow ones",
        "200",
        after.status.to_string(),
        after.status == 200,
    );
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
    t.finish();
}

#[test]
fn hosts_tokens_headers_policy_cookie_and_file_mode() {
    let (running, dir) = studio();
    let port = running.port;
    let host = format!("127.0.0.1:{port}");
    let token = running.token.clone();
    let mut t = Table { rows: vec![] };
    let get = |path: &str, headers: &[(&str, &str)]| raw(port, "GET", path, headers, b"");

    // two Host headers
    let (a, _) = probe(
        port,
        &format!(
            "GET /api/designs HTTP/1.1\r\nHost: {host}\r\nHost: evil.example\r\nX-Seigyo-Token: {token}\r\nConnection: close\r\n\r\n"
        ),
        b"",
    );
    let s = a.as_ref().map_or(0, |a| a.status);
    t.row(
        "two Host headers",
        "400",
        s.to_string(),
        s == 400 && a.as_ref().is_some_and(has_security_headers),
    );
    let (a, _) = probe(
        port,
        &format!(
            "GET /api/designs HTTP/1.1\r\nHost: evil.example\r\nHost: {host}\r\nX-Seigyo-Token: {token}\r\nConnection: close\r\n\r\n"
        ),
        b"",
    );
    let s = a.map_or(0, |a| a.status);
    t.row(
        "two Host headers, ours second",
        "400",
        s.to_string(),
        s == 400,
    );

    // an absolute request URL naming another host (with our Host header), and naming ours
    for (url, want) in [
        ("http://evil.example/api/designs".to_string(), 403),
        (format!("http://127.0.0.2:{port}/api/designs"), 403),
        (format!("https://{host}/api/designs"), 403),
        (format!("http://{host}/api/designs"), 200),
    ] {
        let (a, _) = probe(
            port,
            &format!(
                "GET {url} HTTP/1.1\r\nHost: {host}\r\nX-Seigyo-Token: {token}\r\nConnection: close\r\n\r\n"
            ),
            b"",
        );
        let s = a.as_ref().map_or(0, |a| a.status);
        t.row(
            &format!("request line GET {url}"),
            &want.to_string(),
            s.to_string(),
            s == want && a.as_ref().is_some_and(has_security_headers),
        );
    }

    // refusals carry the security headers
    let cookie_name = format!("seigyo_session_{port}");
    let wrong_cookie = format!("{cookie_name}=0123456789abcdef0123456789abcdef");
    for (probe_name, want, a) in [
        ("no token", 401, get("/api/designs", &[("Host", &host)])),
        (
            "a wrong token",
            401,
            get(
                "/api/designs",
                &[("Host", &host), ("X-Seigyo-Token", "0123456789abcdef")],
            ),
        ),
        (
            "a wrong session cookie",
            401,
            get("/", &[("Host", &host), ("Cookie", &wrong_cookie)]),
        ),
        (
            "a foreign Host with the token",
            403,
            get(
                "/api/designs",
                &[("Host", "evil.example"), ("X-Seigyo-Token", &token)],
            ),
        ),
        (
            "a foreign Origin with the token",
            403,
            get(
                "/api/designs",
                &[
                    ("Host", &host),
                    ("X-Seigyo-Token", &token),
                    ("Origin", "http://evil.example"),
                ],
            ),
        ),
        (
            "an unknown path",
            404,
            get("/nothing", &[("Host", &host), ("X-Seigyo-Token", &token)]),
        ),
        (
            "a body over 256 KiB",
            413,
            raw(
                port,
                "POST",
                "/api/evaluate",
                &[("Host", &host), ("X-Seigyo-Token", &token)],
                &vec![b' '; 300 * 1024],
            ),
        ),
    ] {
        t.row(
            probe_name,
            &format!("{want}, with the security headers"),
            format!(
                "{}, headers {}",
                a.status,
                if has_security_headers(&a) {
                    "present"
                } else {
                    "MISSING"
                }
            ),
            a.status == want && has_security_headers(&a),
        );
    }

    // the first visit: 303 to / with the session cookie
    let first = get(&format!("/?token={token}"), &[("Host", &host)]);
    let set = first.header("set-cookie").unwrap_or("").to_string();
    let cookie = set.split(';').next().unwrap_or("").to_string();
    t.row(
        "the first visit, GET /?token=...",
        "303 to /, a session cookie HttpOnly; SameSite=Strict; Path=/",
        format!(
            "{} to {}, Set-Cookie: {}",
            first.status,
            first.header("location").unwrap_or("-"),
            set.replace(&cookie, &format!("{cookie_name}=…"))
        ),
        first.status == 303
            && first.header("location") == Some("/")
            && cookie.starts_with(&format!("{cookie_name}="))
            && set.contains("HttpOnly")
            && set.contains("SameSite=Strict")
            && set.contains("Path=/")
            && !set.contains(&token)
            && has_security_headers(&first),
    );
    let page = get("/", &[("Host", &host), ("Cookie", &cookie)]);
    let api = get("/api/designs", &[("Host", &host), ("Cookie", &cookie)]);
    t.row(
        "the page and the API on the cookie alone",
        "200, 200; the page holds no token",
        format!(
            "{}, {}; token in the page: {}",
            page.status,
            api.status,
            page.body.contains(&token)
        ),
        page.status == 200 && api.status == 200 && !page.body.contains(&token),
    );

    // the Content-Security-Policy
    let csp = page
        .header("content-security-policy")
        .unwrap_or("")
        .to_string();
    let directive = |name: &str| {
        csp.split(';')
            .map(str::trim)
            .find(|d| d.split_whitespace().next() == Some(name))
            .unwrap_or("")
            .to_string()
    };
    let script_src = directive("script-src");
    let hash = seigyo_studio::http::script_hash(&page.body).unwrap_or_default();
    t.row(
        "the page's Content-Security-Policy",
        "script-src only the page script's sha256; no 'unsafe-inline' or 'unsafe-eval' for scripts; default-src 'none'; frame-ancestors 'none'",
        csp.clone(),
        script_src == format!("script-src 'sha256-{hash}'")
            && !script_src.contains("unsafe")
            && !csp.contains("unsafe-eval")
            && directive("default-src") == "default-src 'none'"
            && directive("frame-ancestors") == "frame-ancestors 'none'"
            && page.body.matches("<script").count() == 1
            && !page.body.contains("<script src"),
    );
    // the hash is of the script as served (checked here with an independent decoding of the page)
    let start = page.body.find("<script>").unwrap() + 8;
    let end = start + page.body[start..].find("</script>").unwrap();
    let script = &page.body[start..end];
    t.row(
        "the hash names the served script",
        "the base64 SHA-256 of the text between <script> and </script>",
        format!("{} bytes of script, hash {hash}", script.len()),
        seigyo_studio::http::base64(&seigyo_studio::http::sha256(script.as_bytes())) == hash
            && !script.contains("X-Seigyo-Token"),
    );

    // the database file and its directory
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let db = dir.join("data").join("studio.sqlite3");
        let mode = |p: &std::path::Path| {
            std::fs::metadata(p)
                .map(|m| m.permissions().mode() & 0o777)
                .unwrap_or(0)
        };
        let mut wal = db.as_os_str().to_owned();
        wal.push("-wal");
        let wal = std::path::PathBuf::from(wal);
        t.row(
            "the database file, its WAL, its directory",
            "0600, 0600, 0700",
            format!(
                "{:04o}, {:04o}, {:04o}",
                mode(&db),
                mode(&wal),
                mode(&dir.join("data"))
            ),
            mode(&db) == 0o600 && mode(&wal) == 0o600 && mode(&dir.join("data")) == 0o700,
        );
    }
    running.stop();

    // an existing database readable by others is restricted when the studio opens it
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let db = dir.join("data").join("studio.sqlite3");
        std::fs::set_permissions(&db, std::fs::Permissions::from_mode(0o644)).unwrap();
        let mut cfg = seigyo_studio::Config::new();
        cfg.port = 0;
        cfg.db = db.clone();
        let again = seigyo_studio::start(cfg).unwrap();
        let m = std::fs::metadata(&db).unwrap().permissions().mode() & 0o777;
        again.stop();
        t.row(
            "an existing database file of mode 0644",
            "restricted to 0600 when opened",
            format!("{m:04o}"),
            m == 0o600,
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    t.finish();
}
