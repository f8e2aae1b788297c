//! The viewer's HTTP server: 127.0.0.1 only, a fixed set of routes answered from memory (the
//! page embedded in the binary and the data computed at start), so nothing in a URL ever names
//! a file.

use anyhow::{Result, anyhow};
use tiny_http::{Header, Method, Request, Response, Server};

const INDEX_HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const STYLE_CSS: &str = include_str!("page/style.css");

/// An answer to one request.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct Reply<'a> {
    pub(crate) status: u16,
    pub(crate) content_type: &'static str,
    pub(crate) body: &'a [u8],
}

impl Reply<'_> {
    fn text(status: u16, body: &'static str) -> Reply<'static> {
        Reply { status, content_type: "text/plain; charset=utf-8", body: body.as_bytes() }
    }
}

/// Whether a `Host` header names this server on the loopback address (a page of another site
/// that resolves its own name to 127.0.0.1 sends its own name, and is refused).
fn host_allowed(host: Option<&str>, port: u16) -> bool {
    let Some(host) = host else { return false };
    let host = host.trim().to_ascii_lowercase();
    ["127.0.0.1", "localhost"].iter().any(|name| host == *name || host == format!("{name}:{port}"))
}

/// The answer to `method url` with `host`: one of the fixed routes, or an error status.
pub(crate) fn route<'a>(
    method: &Method,
    url: &str,
    host: Option<&str>,
    port: u16,
    data: &'a [u8],
) -> Reply<'a> {
    if !host_allowed(host, port) {
        return Reply::text(403, "forbidden: open the address that `mosum view` printed\n");
    }
    if !matches!(method, Method::Get | Method::Head) {
        return Reply::text(405, "method not allowed\n");
    }
    let path = url.split(['?', '#']).next().unwrap_or("");
    match path {
        "/" | "/index.html" => Reply {
            status: 200,
            content_type: "text/html; charset=utf-8",
            body: INDEX_HTML.as_bytes(),
        },
        "/app.js" => Reply {
            status: 200,
            content_type: "text/javascript; charset=utf-8",
            body: APP_JS.as_bytes(),
        },
        "/style.css" => Reply {
            status: 200,
            content_type: "text/css; charset=utf-8",
            body: STYLE_CSS.as_bytes(),
        },
        "/motions.json" => Reply { status: 200, content_type: "application/json", body: data },
        _ => Reply::text(404, "not found\n"),
    }
}

fn header(name: &str, value: &str) -> Option<Header> {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).ok()
}

/// Answers one request (a client that went away is not an error of the server).
fn answer(request: Request, port: u16, data: &[u8]) {
    let host = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| h.value.as_str().to_string());
    let reply = route(request.method(), request.url(), host.as_deref(), port, data);
    let mut response = Response::from_data(reply.body).with_status_code(reply.status);
    let headers = [
        ("Content-Type", reply.content_type),
        ("Cache-Control", "no-store"),
        ("X-Content-Type-Options", "nosniff"),
        ("Referrer-Policy", "no-referrer"),
        (
            "Content-Security-Policy",
            "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; \
             img-src 'self' data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'",
        ),
    ];
    for (name, value) in headers {
        if let Some(h) = header(name, value) {
            response.add_header(h);
        }
    }
    let _ = request.respond(response);
}

/// A bound server and its port.
pub(crate) struct Listening {
    server: Server,
    pub(crate) port: u16,
}

impl std::fmt::Debug for Listening {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Listening").field("port", &self.port).finish_non_exhaustive()
    }
}

/// Binds 127.0.0.1:`port` (0 picks a free port).
pub(crate) fn listen(port: u16) -> Result<Listening> {
    let server = Server::http(("127.0.0.1", port)).map_err(|error| {
        anyhow!("127.0.0.1:{port}: cannot listen: {error} (choose another --port, or --port 0)")
    })?;
    let port = server
        .server_addr()
        .to_ip()
        .map(|a| a.port())
        .ok_or_else(|| anyhow!("127.0.0.1:{port}: the server has no IP address"))?;
    Ok(Listening { server, port })
}

impl Listening {
    /// Answers requests until the process is stopped (Ctrl-C: see the interrupt handler).
    pub(crate) fn serve(self, data: &[u8]) {
        for request in self.server.incoming_requests() {
            answer(request, self.port, data);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_fixed_routes_answer() {
        let host = Some("127.0.0.1:9000");
        let ok = |url: &str| route(&Method::Get, url, host, 9000, b"{}").status;
        assert_eq!(ok("/"), 200);
        assert_eq!(ok("/?autoplay=1"), 200);
        assert_eq!(ok("/app.js"), 200);
        assert_eq!(ok("/style.css"), 200);
        assert_eq!(route(&Method::Get, "/motions.json", host, 9000, b"{}").body, b"{}");
        for url in ["/../Cargo.toml", "/etc/passwd", "//etc/passwd", "/app.js/..", "/%2e%2e/x", ""]
        {
            assert_eq!(ok(url), 404, "{url}");
        }
        assert_eq!(route(&Method::Post, "/", host, 9000, b"").status, 405);
        assert_eq!(route(&Method::Get, "/", Some("evil.example:9000"), 9000, b"").status, 403);
        assert_eq!(route(&Method::Get, "/", Some("localhost:9000"), 9000, b"").status, 200);
        assert_eq!(route(&Method::Get, "/", None, 9000, b"").status, 403);
    }
}
