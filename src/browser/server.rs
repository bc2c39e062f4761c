//! The page's server: a small HTTP/1.1 server on 127.0.0.1 (std::net, one thread a connection)
//! that serves the replay page (embedded from `browser/`) and the files of one trace folder, and
//! receives what the page sends back by POST. A `file://` page could not `fetch` the trace, and
//! a server of our own also collects the results without a DevTools client.
//!
//! Routes: `GET /replay.html`, `GET /replay.js`, `GET /trace/<path>` (a file below the trace
//! folder; a path with anything but letters, digits, `_`, `-`, `.` and `/`, or with a `..`
//! component, is refused); `POST /result/<mark>/<output>` (raw read-back bytes), `POST /done`
//! and `POST /caps` (JSON). Anything else is 404; a malformed request 400.

use anyhow::{Context, Result};
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// The page, kept in the repository and embedded so the binary serves it from anywhere.
pub const REPLAY_HTML: &str = include_str!("../../browser/replay.html");
pub const REPLAY_JS: &str = include_str!("../../browser/replay.js");

/// Largest request body accepted (a 4096x4096 RGBA float read-back is 256 MiB).
const MAX_BODY: usize = 512 << 20;
/// Largest request head (request line and headers).
const MAX_HEAD: usize = 64 << 10;

/// What the page sent.
#[derive(Debug)]
pub enum Event {
    /// The read-back of output `output` of mark `mark`.
    Result {
        mark: usize,
        output: usize,
        bytes: Vec<u8>,
    },
    /// The replay's summary (or `{"fatal": ...}` when the page could not run).
    Done(String),
    /// The capabilities JSON of `replay.html?caps`.
    Caps(String),
}

pub struct Server {
    addr: SocketAddr,
    events: Receiver<Event>,
    stop: Arc<AtomicBool>,
    accept: Option<JoinHandle<()>>,
}

impl Server {
    /// Listen on an ephemeral port of 127.0.0.1, serving the page and, when given, the files of
    /// `trace_dir`.
    pub fn start(trace_dir: Option<&Path>) -> Result<Server> {
        let listener =
            TcpListener::bind("127.0.0.1:0").context("cannot listen on 127.0.0.1 for the page")?;
        let addr = listener.local_addr()?;
        listener.set_nonblocking(true)?;
        let (tx, events) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let root = trace_dir.map(Path::to_path_buf);
        let accept = {
            let stop = stop.clone();
            std::thread::spawn(move || accept_loop(listener, root, tx, stop))
        };
        Ok(Server {
            addr,
            events,
            stop,
            accept: Some(accept),
        })
    }

    /// Where the page comes from: `http://127.0.0.1:PORT/`.
    pub fn origin(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// The page's URL with `query` (e.g. `trace=trace/trace.json&report`).
    pub fn page_url(&self, query: &str) -> String {
        format!("http://{}/replay.html?{query}", self.addr)
    }

    /// The next event, waiting at most `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<Event> {
        self.events.recv_timeout(timeout).ok()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.accept.take() {
            h.join().ok();
        }
    }
}

fn accept_loop(
    listener: TcpListener,
    root: Option<PathBuf>,
    tx: Sender<Event>,
    stop: Arc<AtomicBool>,
) {
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, _)) => {
                let (root, tx) = (root.clone(), tx.clone());
                std::thread::spawn(move || {
                    // A connection that breaks off is the browser's business, not a result.
                    handle(stream, root.as_deref(), &tx).ok();
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// A parsed request: method, path (without the query) and body.
#[derive(Debug, PartialEq)]
pub struct Request {
    pub method: String,
    pub path: String,
    pub body: Vec<u8>,
}

/// Read one request from `r`; an error names what was malformed.
pub fn read_request(r: &mut impl BufRead) -> Result<Request, String> {
    let mut head = Vec::new();
    let mut lines = Vec::new();
    loop {
        let mut line = Vec::new();
        let n = r
            .read_until(b'\n', &mut line)
            .map_err(|e| format!("read: {e}"))?;
        if n == 0 {
            return Err("the connection closed inside the request head".into());
        }
        head.extend_from_slice(&line);
        if head.len() > MAX_HEAD {
            return Err(format!("request head over {MAX_HEAD} bytes"));
        }
        let text = String::from_utf8(line).map_err(|_| "request head is not UTF-8")?;
        let text = text.trim_end_matches(['\r', '\n']).to_string();
        if text.is_empty() {
            break;
        }
        lines.push(text);
    }
    let request_line = lines.first().ok_or("empty request")?;
    let mut parts = request_line.split(' ');
    let (Some(method), Some(target), Some(version)) = (parts.next(), parts.next(), parts.next())
    else {
        return Err(format!("malformed request line {request_line:?}"));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(format!("unsupported protocol {version:?}"));
    }
    let mut length = 0usize;
    for h in &lines[1..] {
        let Some((name, value)) = h.split_once(':') else {
            return Err(format!("malformed header {h:?}"));
        };
        if name.trim().eq_ignore_ascii_case("content-length") {
            length = value
                .trim()
                .parse()
                .map_err(|_| format!("bad Content-Length {value:?}"))?;
        }
        if name.trim().eq_ignore_ascii_case("transfer-encoding") {
            return Err("chunked bodies are not accepted; send a Content-Length".into());
        }
    }
    if length > MAX_BODY {
        return Err(format!("body of {length} bytes, over {MAX_BODY}"));
    }
    let mut body = vec![0u8; length];
    r.read_exact(&mut body)
        .map_err(|e| format!("body shorter than its Content-Length {length}: {e}"))?;
    let path = target.split(['?', '#']).next().unwrap_or("").to_string();
    Ok(Request {
        method: method.to_string(),
        path,
        body,
    })
}

/// The file of the trace folder `root` that URL path `rel` (below `/trace/`) names, or None when
/// `rel` could name anything outside it.
pub fn trace_file(root: &Path, rel: &str) -> Option<PathBuf> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/');
    if rel.is_empty() || !rel.chars().all(allowed) {
        return None;
    }
    // Every segment a plain name: no empty, `.` or `..` segment, no leading `/`.
    if !rel
        .split('/')
        .all(|s| !s.is_empty() && s != "." && s != "..")
    {
        return None;
    }
    Some(root.join(rel))
}

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("json") => "application/json",
        Some("vert") | Some("frag") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

fn respond(stream: &mut TcpStream, status: &str, ty: &str, body: &[u8]) -> std::io::Result<()> {
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {ty}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    stream.write_all(body)?;
    stream.flush()
}

fn handle(mut stream: TcpStream, root: Option<&Path>, tx: &Sender<Event>) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(Duration::from_secs(60)))?;
    let request = match read_request(&mut BufReader::new(stream.try_clone()?)) {
        Ok(r) => r,
        Err(e) => return respond(&mut stream, "400 Bad Request", "text/plain", e.as_bytes()),
    };
    let not_found = |s: &mut TcpStream| respond(s, "404 Not Found", "text/plain", b"not found");
    let path = request.path.as_str();
    match request.method.as_str() {
        "GET" => match path {
            "/" | "/replay.html" => respond(
                &mut stream,
                "200 OK",
                content_type("replay.html"),
                REPLAY_HTML.as_bytes(),
            ),
            "/replay.js" => respond(
                &mut stream,
                "200 OK",
                content_type("replay.js"),
                REPLAY_JS.as_bytes(),
            ),
            _ => {
                let file = path
                    .strip_prefix("/trace/")
                    .zip(root)
                    .and_then(|(rel, root)| trace_file(root, rel));
                match file.and_then(|f| std::fs::read(f).ok()) {
                    Some(bytes) => respond(&mut stream, "200 OK", content_type(path), &bytes),
                    None => not_found(&mut stream),
                }
            }
        },
        "POST" => {
            let event = match path.split('/').collect::<Vec<_>>().as_slice() {
                ["", "result", mark, output] => match (mark.parse(), output.parse()) {
                    (Ok(mark), Ok(output)) => Some(Event::Result {
                        mark,
                        output,
                        bytes: request.body,
                    }),
                    _ => None,
                },
                ["", "done"] => Some(Event::Done(
                    String::from_utf8_lossy(&request.body).into_owned(),
                )),
                ["", "caps"] => Some(Event::Caps(
                    String::from_utf8_lossy(&request.body).into_owned(),
                )),
                _ => None,
            };
            match event {
                Some(e) => {
                    tx.send(e).ok();
                    respond(&mut stream, "200 OK", "text/plain", b"ok")
                }
                None => not_found(&mut stream),
            }
        }
        _ => respond(
            &mut stream,
            "405 Method Not Allowed",
            "text/plain",
            b"GET or POST",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn trace_paths_stay_inside_the_trace_folder() {
        let root = Path::new("/runs/out/trace");
        assert_eq!(
            trace_file(root, "blobs/000004.bin"),
            Some(root.join("blobs/000004.bin"))
        );
        for hostile in [
            "../run.json",
            "blobs/../../x",
            "/etc/passwd",
            "a//b",
            "",
            "%2e%2e/run.json",
            "blobs\\x",
            "a/./b",
            "x\0y",
        ] {
            assert_eq!(
                trace_file(root, hostile),
                None,
                "{hostile:?} was let through"
            );
        }
    }

    #[test]
    fn requests_parse_and_malformed_ones_say_what_is_wrong() {
        let r = read_request(
            &mut &b"POST /result/3/0?x=1 HTTP/1.1\r\nHost: a\r\nContent-Length: 4\r\n\r\nabcd"[..],
        )
        .unwrap();
        assert_eq!(
            r,
            Request {
                method: "POST".into(),
                path: "/result/3/0".into(),
                body: b"abcd".to_vec()
            }
        );
        let e = read_request(&mut &b"GET /x HTTP/1.1\r\nContent-Length: 10\r\n\r\nabc"[..])
            .unwrap_err();
        assert!(e.contains("Content-Length 10"), "{e}");
        let e = read_request(&mut &b"garbage\r\n\r\n"[..]).unwrap_err();
        assert!(e.contains("malformed request line"), "{e}");
        let e = read_request(&mut &b"GET / HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n"[..])
            .unwrap_err();
        assert!(e.contains("over"), "{e}");
    }

    #[test]
    fn the_server_serves_the_page_and_trace_files_and_refuses_the_rest() {
        let dir = tempfile::tempdir().unwrap();
        let trace = dir.path().join("trace");
        std::fs::create_dir_all(trace.join("blobs")).unwrap();
        std::fs::write(trace.join("blobs/1.bin"), b"\x01\x02").unwrap();
        std::fs::write(dir.path().join("secret.txt"), b"no").unwrap();
        let server = Server::start(Some(&trace)).unwrap();
        let get = |path: &str| -> String {
            let mut s = TcpStream::connect(server.addr).unwrap();
            write!(s, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
            let mut out = String::new();
            s.read_to_string(&mut out).ok();
            out
        };
        assert!(get("/replay.html").starts_with("HTTP/1.1 200"));
        assert!(get("/replay.js").contains("portloss-webgl-trace"));
        assert!(get("/trace/blobs/1.bin").starts_with("HTTP/1.1 200"));
        assert!(get("/trace/../secret.txt").starts_with("HTTP/1.1 404"));
        assert!(get("/trace/%2e%2e/secret.txt").starts_with("HTTP/1.1 404"));
        assert!(get("/secret.txt").starts_with("HTTP/1.1 404"));
        let mut s = TcpStream::connect(server.addr).unwrap();
        write!(
            s,
            "POST /result/2/1 HTTP/1.1\r\nContent-Length: 3\r\n\r\nxyz"
        )
        .unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).ok();
        match server.next_event(Duration::from_secs(5)) {
            Some(Event::Result {
                mark: 2,
                output: 1,
                bytes,
            }) => assert_eq!(bytes, b"xyz"),
            other => panic!("{other:?}"),
        }
    }
}
