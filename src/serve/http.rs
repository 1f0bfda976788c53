//! The HTTP side: reading and parsing a request head, routing it to the
//! embedded page or to a render job, and writing the answer.

use std::io::{Read, Write};
use std::net::{IpAddr, SocketAddr, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use super::jobs::{submit, JobError, JobKind, Shared};
use super::view::{MeshChoice, View};

/// Longest request head (request line and headers) accepted, in bytes.
pub const MAX_HEAD: usize = 8192;

pub(super) const INDEX_HTML: &str = include_str!("../../assets/serve/index.html");

/// The attribute of the page's `<html>` that tells its script which mesh
/// the server's views start on (the page writes only what differs from its
/// defaults into the address, so it must know the server's).
const MESH_ATTRIBUTE: &str = "data-mesh=\"uv-sphere\"";

/// The page as this server hands it out: its starting mesh in the
/// `data-mesh` attribute.
pub(super) fn page_for(initial: &View) -> String {
    let mesh = match initial.mesh {
        MeshChoice::Scene => "scene",
        MeshChoice::UvSphere { .. } => "uv-sphere",
        MeshChoice::Icosphere { .. } => "icosphere",
    };
    INDEX_HTML.replacen(MESH_ATTRIBUTE, &format!("data-mesh=\"{mesh}\""), 1)
}
pub(super) const APP_JS: &str = include_str!("../../assets/serve/app.js");
pub(super) const STYLE_CSS: &str = include_str!("../../assets/serve/style.css");

/// A parsed request: method, path and query.
#[derive(Debug, PartialEq)]
pub struct Request {
    /// GET or HEAD.
    pub head_only: bool,
    /// The path, not decoded.
    pub path: String,
    /// The query string after `?`, not decoded.
    pub query: String,
    /// The `Host` header, if any.
    pub host: Option<String>,
    /// The `Origin` header, if any.
    pub origin: Option<String>,
    /// The `Sec-Fetch-Site` header, if any.
    pub fetch_site: Option<String>,
}

/// Why a request is refused: status and reason.
#[derive(Debug, PartialEq)]
pub struct Refusal(pub u16, pub String);

/// Parses a request head (everything up to the blank line).
pub fn parse_head(head: &[u8]) -> Result<Request, Refusal> {
    let bad = |why: &str| Refusal(400, why.to_string());
    let text = std::str::from_utf8(head).map_err(|_| bad("the request head is not UTF-8"))?;
    let mut lines = text.split("\r\n");
    let request_line = lines.next().unwrap_or("");
    let parts: Vec<&str> = request_line.split(' ').collect();
    let [method, target, version] = parts.as_slice() else {
        return Err(bad("malformed request line"));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(Refusal(
            505,
            format!("unsupported protocol version '{version}'"),
        ));
    }
    let head_only = match *method {
        "GET" => false,
        "HEAD" => true,
        _ => {
            return Err(Refusal(
                405,
                format!("method {method} is not allowed; only GET and HEAD"),
            ))
        }
    };
    let (mut host, mut origin, mut fetch_site) = (None, None, None);
    for line in lines.filter(|l| !l.is_empty()) {
        let Some((name, value)) = line.split_once(':') else {
            return Err(bad("malformed header line"));
        };
        let name = name.trim().to_ascii_lowercase();
        let value = value.trim();
        if name == "transfer-encoding" || (name == "content-length" && value != "0") {
            return Err(bad("a GET request carries no body"));
        }
        let slot = match name.as_str() {
            "host" => &mut host,
            "origin" => &mut origin,
            "sec-fetch-site" => &mut fetch_site,
            _ => continue,
        };
        if slot.replace(value.to_string()).is_some() {
            return Err(bad(&format!("the {name} header is given twice")));
        }
    }
    if !target.starts_with('/') {
        return Err(bad("the request target must be a path starting with /"));
    }
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    Ok(Request {
        head_only,
        path: path.to_string(),
        query: query.to_string(),
        host,
        origin,
        fetch_site,
    })
}

/// Who the server answers: requests addressed to it, from its own page.
///
/// A web page elsewhere can make a browser send requests here, and with
/// DNS rebinding read the answers under a name of its own; so a `Host`
/// that is neither the address listened on nor `localhost` (for a
/// loopback address) is refused, and so are the render requests a page of
/// another origin makes (`Origin`, `Sec-Fetch-Site`), each of which costs
/// seconds of the machine. The page itself and its assets may be opened
/// from a link on another site: they carry nothing of the scene.
#[derive(Clone, Copy, Debug)]
pub struct Gate {
    /// The address listened on (the port the system chose for port 0).
    pub address: SocketAddr,
}

impl Gate {
    /// Whether `host` (a `Host` header, or the host part of an `Origin`)
    /// names this server: its IP and port, `localhost` when it listens on
    /// loopback, any IP literal when it listens on every interface (an IP
    /// literal cannot be rebound; a name can).
    pub fn host_allowed(&self, host: &str) -> bool {
        let (name, port) = match host.strip_prefix('[') {
            Some(rest) => match rest.split_once(']') {
                Some((ip, after)) => (ip, after.strip_prefix(':')),
                None => return false,
            },
            None => match host.rsplit_once(':') {
                Some((name, port)) => (name, Some(port)),
                None => (host, None),
            },
        };
        let port_ok = match port {
            Some(p) => p.parse::<u16>().ok() == Some(self.address.port()),
            None => self.address.port() == 80,
        };
        if !port_ok {
            return false;
        }
        let listened = self.address.ip();
        match name.parse::<IpAddr>() {
            Ok(ip) => {
                ip == listened
                    || listened.is_unspecified()
                    || (listened.is_loopback() && ip.is_loopback())
            }
            Err(_) => {
                name.eq_ignore_ascii_case("localhost")
                    && (listened.is_loopback() || listened.is_unspecified())
            }
        }
    }

    /// Refuses `request` when it is addressed to another host, or asks for
    /// a render on behalf of another origin.
    pub fn check(&self, request: &Request) -> Result<(), Refusal> {
        if let Some(host) = &request.host {
            if !self.host_allowed(host) {
                return Err(Refusal(
                    421,
                    format!(
                        "this server answers requests for {} only, not for host '{host}'",
                        self.address
                    ),
                ));
            }
        }
        let renders = matches!(request.path.as_str(), "/frame" | "/frame.raw" | "/save");
        if !renders {
            return Ok(());
        }
        let cross_site = matches!(
            request.fetch_site.as_deref(),
            Some("cross-site" | "same-site")
        );
        let foreign_origin = request.origin.as_deref().is_some_and(|origin| {
            origin
                .strip_prefix("http://")
                .is_none_or(|host| !self.host_allowed(host))
        });
        if cross_site || foreign_origin {
            return Err(Refusal(
                403,
                "renders are served to the explorer's own page only, not to other sites".into(),
            ));
        }
        Ok(())
    }
}

/// How long a request head may take to arrive, in all (not per read).
pub const HEAD_DEADLINE: Duration = Duration::from_secs(10);
/// The same while the server is short of workers: a connection that
/// trickles its head gives its worker up quickly to the ones waiting.
pub const HEAD_DEADLINE_BUSY: Duration = Duration::from_millis(250);
/// How long an answer may take to be written, in all.
pub const ANSWER_DEADLINE: Duration = Duration::from_secs(10);
/// How long a client may take none of its answer while the server is
/// short of workers: one that never reads its frames gives its worker up
/// to the connections waiting instead of holding it for the whole
/// [`ANSWER_DEADLINE`].
pub const ANSWER_STALL_BUSY: Duration = Duration::from_millis(250);

/// How busy the workers are, for the head and answer deadlines: the
/// server is short of workers when a connection waits in the queue or at
/// most one worker is neither reading a head nor stalled writing an answer
/// nobody takes (that one is the slot kept for new connections).
#[derive(Debug, Default)]
pub(super) struct Load {
    pub(super) workers: usize,
    /// Workers reading a request head.
    pub(super) reading: AtomicUsize,
    /// Connections accepted and not yet taken by a worker.
    pub(super) queued: AtomicUsize,
    /// Workers whose client has taken none of its answer for a while.
    pub(super) stalled: AtomicUsize,
}

impl Load {
    fn busy(&self) -> bool {
        self.queued.load(Ordering::Relaxed) > 0
            || self.reading.load(Ordering::Relaxed) + self.stalled.load(Ordering::Relaxed) + 1
                >= self.workers
    }
}

/// Reads the head of a request: up to the blank line, at most [`MAX_HEAD`],
/// within [`HEAD_DEADLINE`] in all ([`HEAD_DEADLINE_BUSY`] while the
/// workers are short, see [`Load`]). Also says whether bytes followed it
/// (a body, or a second request).
pub(super) fn read_head(stream: &mut TcpStream, load: &Load) -> Result<(Vec<u8>, bool), Refusal> {
    let start = Instant::now();
    let mut head = Vec::with_capacity(1024);
    let mut buf = [0u8; 2048];
    loop {
        let end = head.windows(4).position(|w| w == b"\r\n\r\n");
        if end.unwrap_or(head.len()) > MAX_HEAD {
            return Err(Refusal(
                431,
                format!("the request head exceeds {MAX_HEAD} bytes"),
            ));
        }
        if let Some(end) = end {
            let extra = head.len() > end + 4;
            head.truncate(end);
            return Ok((head, extra));
        }
        if head.len() > MAX_HEAD {
            return Err(Refusal(
                431,
                format!("the request head exceeds {MAX_HEAD} bytes"),
            ));
        }
        let limit = if load.busy() {
            HEAD_DEADLINE_BUSY
        } else {
            HEAD_DEADLINE
        };
        let left = limit.saturating_sub(start.elapsed());
        if left.is_zero() {
            return Err(Refusal(408, "the request did not arrive in time".into()));
        }
        // Woken at least every 100 ms, to see whether the deadline has
        // shortened since.
        let _ = stream.set_read_timeout(Some(left.min(Duration::from_millis(100))));
        match stream.read(&mut buf) {
            Ok(0) => return Err(Refusal(400, "the connection closed mid-request".into())),
            Ok(n) => head.extend_from_slice(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::Interrupted
                ) => {}
            Err(_) => return Err(Refusal(400, "the connection failed mid-request".into())),
        }
    }
}

/// Writes all of `bytes` before `deadline`: a client that reads slowly, or
/// not at all, loses its answer instead of holding a worker. While the
/// server is short of workers (see [`Load`]) a client that takes none of
/// its answer for [`ANSWER_STALL_BUSY`] loses it at once: twelve pages
/// that never read their frames cannot hold the workers for the whole
/// deadline each while others wait.
fn write_before(
    stream: &mut TcpStream,
    bytes: &[u8],
    deadline: Instant,
    load: &Load,
) -> std::io::Result<()> {
    let mut stalled = false;
    let result = write_watched(stream, bytes, deadline, load, &mut stalled);
    if stalled {
        load.stalled.fetch_sub(1, Ordering::Relaxed);
    }
    result
}

/// [`write_before`]'s loop; `stalled` says whether this writer is counted
/// in [`Load::stalled`] (the caller uncounts it).
fn write_watched(
    stream: &mut TcpStream,
    bytes: &[u8],
    deadline: Instant,
    load: &Load,
    stalled: &mut bool,
) -> std::io::Result<()> {
    let timed_out = |why: &str| std::io::Error::new(std::io::ErrorKind::TimedOut, why.to_string());
    let mut progress = Instant::now();
    for chunk in bytes.chunks(256 * 1024) {
        let mut rest = chunk;
        while !rest.is_empty() {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(timed_out("the answer was not read in time"));
            }
            // Woken at least every 50 ms, to see whether others wait.
            stream.set_write_timeout(Some(left.min(Duration::from_millis(50))))?;
            match stream.write(rest) {
                Ok(0) => return Err(std::io::ErrorKind::WriteZero.into()),
                Ok(n) => {
                    rest = &rest[n..];
                    progress = Instant::now();
                    if std::mem::take(stalled) {
                        load.stalled.fetch_sub(1, Ordering::Relaxed);
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if progress.elapsed() >= ANSWER_STALL_BUSY {
                        if !*stalled {
                            *stalled = true;
                            load.stalled.fetch_add(1, Ordering::Relaxed);
                        }
                        if load.busy() {
                            return Err(timed_out("the answer was not read while others waited"));
                        }
                    }
                }
                Err(e) => return Err(e),
            }
        }
    }
    Ok(())
}

pub(super) fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        403 => "Forbidden",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        421 => "Misdirected Request",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Error",
    }
}

pub(super) fn respond(
    stream: &mut TcpStream,
    load: &Load,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    respond_with(stream, load, status, content_type, body, head_only, "")
}

/// [`respond`] with `extra` header lines (each ending in CRLF).
pub(super) fn respond_with(
    stream: &mut TcpStream,
    load: &Load,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
    extra: &str,
) -> std::io::Result<()> {
    let allow = if status == 405 {
        "Allow: GET, HEAD\r\n"
    } else {
        ""
    };
    let head = format!(
        "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n{allow}{extra}Connection: close\r\n\r\n",
        reason(status),
        body.len()
    );
    // Nagle's algorithm off: with it, the last partial segment of a frame
    // could wait for the browser's delayed acknowledgement of the head.
    // Head and body are written one after the other, not joined: a frame's
    // megabytes of pixels are not copied once more.
    let _ = stream.set_nodelay(true);
    let deadline = Instant::now() + ANSWER_DEADLINE;
    write_before(stream, head.as_bytes(), deadline, load)?;
    if !head_only {
        write_before(stream, body, deadline, load)?;
    }
    stream.flush()
}

pub(super) fn handle(
    stream: &mut TcpStream,
    shared: &Shared,
    gate: &Gate,
    load: &Load,
) -> std::io::Result<()> {
    load.reading.fetch_add(1, Ordering::Relaxed);
    let head = read_head(stream, load);
    load.reading.fetch_sub(1, Ordering::Relaxed);
    let parsed = head.and_then(|(head, extra)| {
        let request = parse_head(&head)?;
        if extra {
            return Err(Refusal(400, "a GET request carries no body".into()));
        }
        gate.check(&request)?;
        Ok(request)
    });
    let request = match parsed {
        Ok(r) => r,
        Err(Refusal(status, why)) => {
            return respond(
                stream,
                load,
                status,
                "text/plain; charset=utf-8",
                format!("{why}\n").as_bytes(),
                false,
            );
        }
    };
    let text = "text/plain; charset=utf-8";
    let head_only = request.head_only;
    match request.path.as_str() {
        "/" | "/index.html" => respond(
            stream,
            load,
            200,
            "text/html; charset=utf-8",
            shared.index_html.as_bytes(),
            head_only,
        ),
        "/app.js" => respond(
            stream,
            load,
            200,
            "text/javascript; charset=utf-8",
            APP_JS.as_bytes(),
            head_only,
        ),
        "/style.css" => respond(
            stream,
            load,
            200,
            "text/css; charset=utf-8",
            STYLE_CSS.as_bytes(),
            head_only,
        ),
        "/frame" | "/frame.raw" | "/save" => {
            let kind = if request.path == "/save" {
                JobKind::Save
            } else {
                JobKind::Frame
            };
            let raw = request.path == "/frame.raw";
            let (view, client) = match View::from_query_on(&request.query, &shared.initial) {
                Ok(v) => v,
                Err(why) => {
                    return respond(
                        stream,
                        load,
                        400,
                        text,
                        format!("{why}\n").as_bytes(),
                        head_only,
                    )
                }
            };
            let received = Instant::now();
            match submit(shared, kind, raw, client, view) {
                // The time from the parsed request to the answer ready to
                // send (waiting for the renderer, the job, its JSON), for
                // the page's breakdown of where a frame's time goes.
                Ok(body) => respond_with(
                    stream,
                    load,
                    200,
                    if raw {
                        "application/octet-stream"
                    } else {
                        "application/json"
                    },
                    &body,
                    head_only,
                    &format!(
                        "Server-Timing: handled;dur={:.2}\r\n",
                        received.elapsed().as_secs_f64() * 1e3
                    ),
                ),
                Err(JobError::Superseded) => respond(
                    stream,
                    load,
                    409,
                    text,
                    b"superseded by a newer request from the same page\n",
                    head_only,
                ),
                Err(JobError::Failed(why)) => respond(
                    stream,
                    load,
                    400,
                    text,
                    format!("{why}\n").as_bytes(),
                    head_only,
                ),
            }
        }
        _ => respond(stream, load, 404, text, b"not found\n", head_only),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_heads_are_parsed_strictly() {
        let ok = parse_head(b"GET /frame?az=1 HTTP/1.1\r\nHost: x").unwrap();
        assert_eq!((ok.path.as_str(), ok.query.as_str()), ("/frame", "az=1"));
        assert_eq!(ok.host.as_deref(), Some("x"));
        for (head, status) in [
            (&b"POST / HTTP/1.1"[..], 405),
            (b"GET / HTTP/2.0", 505),
            (b"GET / HTTP/1.1\r\nContent-Length: 5", 400),
            (b"GET / HTTP/1.1\r\nTransfer-Encoding: chunked", 400),
            (b"GET  / HTTP/1.1", 400),
            (b"GET http://x/ HTTP/1.1", 400),
            (b"GET / HTTP/1.1\r\nbroken", 400),
            (b"\xff\xfe", 400),
            (b"GET / HTTP/1.1\r\nHost: a\r\nHost: b", 400),
        ] {
            assert_eq!(
                parse_head(head).unwrap_err().0,
                status,
                "{:?}",
                String::from_utf8_lossy(head)
            );
        }
    }

    fn request(head: &str) -> Request {
        parse_head(head.as_bytes()).unwrap()
    }

    #[test]
    fn only_its_own_host_and_page_are_answered() {
        let loopback = Gate {
            address: "127.0.0.1:8470".parse().unwrap(),
        };
        for host in [
            "127.0.0.1:8470",
            "localhost:8470",
            "LOCALHOST:8470",
            "[::1]:8470",
        ] {
            assert!(loopback.host_allowed(host), "{host}");
        }
        for host in [
            "evil.example:8470",
            "127.0.0.1:80",
            "127.0.0.1",
            "10.0.0.2:8470",
            "[::1",
            "localhost.evil.example:8470",
        ] {
            assert!(!loopback.host_allowed(host), "{host}");
        }
        let everywhere = Gate {
            address: "0.0.0.0:8470".parse().unwrap(),
        };
        assert!(everywhere.host_allowed("10.0.0.2:8470"));
        assert!(!everywhere.host_allowed("rebound.example:8470"));

        let ok = "GET /frame HTTP/1.1\r\nHost: 127.0.0.1:8470";
        assert_eq!(loopback.check(&request(ok)), Ok(()));
        assert_eq!(
            loopback.check(&request(&format!("{ok}\r\nSec-Fetch-Site: same-origin"))),
            Ok(())
        );
        assert_eq!(
            loopback.check(&request(&format!("{ok}\r\nOrigin: http://127.0.0.1:8470"))),
            Ok(())
        );
        let refused = |head: &str| loopback.check(&request(head)).unwrap_err().0;
        assert_eq!(refused("GET / HTTP/1.1\r\nHost: evil.example:8470"), 421);
        assert_eq!(refused(&format!("{ok}\r\nSec-Fetch-Site: cross-site")), 403);
        assert_eq!(
            refused(&format!("{ok}\r\nOrigin: http://evil.example")),
            403
        );
        assert_eq!(refused(&format!("{ok}\r\nOrigin: null")), 403);
        assert_eq!(
            refused("GET /save HTTP/1.1\r\nHost: localhost:8470\r\nSec-Fetch-Site: same-site"),
            403
        );
        // The page itself may be opened from a link elsewhere.
        assert_eq!(
            loopback.check(&request(
                "GET / HTTP/1.1\r\nHost: 127.0.0.1:8470\r\nSec-Fetch-Site: cross-site"
            )),
            Ok(())
        );
    }
}
