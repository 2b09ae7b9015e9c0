//! A small HTTP/1.1 client for the studio's tests (raw TCP, so that a test can forge `Host` and `Origin`).
#![allow(dead_code)]

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// An answer: status, headers (lower-case names), body.
pub struct Answer {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Answer {
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {} {}", self.status, self.body))
    }
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Sends one request with exactly these headers (plus Content-Length and Connection: close).
pub fn raw(port: u16, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Answer {
    try_raw(port, method, path, headers, body).expect("request")
}

/// [`raw`], with a connection failure (a killed server) as an error.
pub fn try_raw(
    port: u16,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> std::io::Result<Answer> {
    let mut s = TcpStream::connect(("127.0.0.1", port))?;
    s.set_read_timeout(Some(Duration::from_secs(60)))?;
    let mut req = format!("{method} {path} HTTP/1.1\r\n");
    for (k, v) in headers {
        req += &format!("{k}: {v}\r\n");
    }
    req += &format!(
        "Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(req.as_bytes())?;
    s.write_all(body)?;
    let mut buf = Vec::new();
    s.read_to_end(&mut buf)?;
    if !buf.windows(4).any(|w| w == b"\r\n\r\n") {
        return Err(std::io::Error::other("incomplete answer"));
    }
    Ok(parse(&buf))
}

fn parse(buf: &[u8]) -> Answer {
    let text = String::from_utf8_lossy(buf);
    let (head, rest) = text.split_once("\r\n\r\n").expect("no header end");
    let mut lines = head.lines();
    let status: u16 = lines
        .next()
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|c| c.parse().ok())
        .expect("status line");
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let chunked = headers
        .iter()
        .any(|(k, v)| k == "transfer-encoding" && v.contains("chunked"));
    let body = if chunked {
        let mut out = String::new();
        let mut r = rest;
        loop {
            let (size, after) = r.split_once("\r\n").unwrap_or(("0", ""));
            let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
            if n == 0 {
                break;
            }
            out += &after[..n];
            r = &after[n + 2..];
        }
        out
    } else {
        rest.to_string()
    };
    Answer {
        status,
        headers,
        body,
    }
}

/// A client of one studio: the right Host and token on every request.
#[derive(Clone)]
pub struct Client {
    pub port: u16,
    pub token: String,
}

impl Client {
    pub fn host(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }
    pub fn get(&self, path: &str) -> Answer {
        let h = self.host();
        raw(
            self.port,
            "GET",
            path,
            &[("Host", &h), ("X-Seigyo-Token", &self.token)],
            b"",
        )
    }
    pub fn send(&self, method: &str, path: &str, body: &serde_json::Value) -> Answer {
        self.try_send(method, path, body).expect("request")
    }
    /// A request from the page's tab `tab` (`X-Seigyo-Tab`).
    pub fn send_tab(
        &self,
        tab: &str,
        method: &str,
        path: &str,
        body: &serde_json::Value,
    ) -> Answer {
        let h = self.host();
        raw(
            self.port,
            method,
            path,
            &[
                ("Host", &h),
                ("X-Seigyo-Token", &self.token),
                ("X-Seigyo-Tab", tab),
                ("Content-Type", "application/json"),
            ],
            body.to_string().as_bytes(),
        )
    }
    /// `GET /api/health`'s `computations.running`.
    pub fn running(&self) -> u64 {
        self.get("/api/health").json()["computations"]["running"]
            .as_u64()
            .expect("computations.running")
    }
    /// Waits until `computations.running` is `n` (at most `limit`); returns the time it took.
    pub fn wait_running(&self, n: u64, limit: Duration) -> Duration {
        let t0 = std::time::Instant::now();
        loop {
            let r = self.running();
            if r == n {
                return t0.elapsed();
            }
            assert!(
                t0.elapsed() < limit,
                "{r} computations running after {limit:?}, {n} expected"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    pub fn try_send(
        &self,
        method: &str,
        path: &str,
        body: &serde_json::Value,
    ) -> std::io::Result<Answer> {
        let h = self.host();
        try_raw(
            self.port,
            method,
            path,
            &[
                ("Host", &h),
                ("X-Seigyo-Token", &self.token),
                ("Content-Type", "application/json"),
            ],
            body.to_string().as_bytes(),
        )
    }
}
