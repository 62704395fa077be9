//! The HTTP server: routes, request limits, worker threads.
//!
//! | method and path | answer |
//! | --- | --- |
//! | `GET /` and the page's files | the page (HTML, JavaScript, CSS, uPlot) |
//! | `GET /api/meta` | [`crate::api::meta`] |
//! | `POST /api/run` | [`crate::api::run`] |
//! | `POST /api/toml` | [`crate::api::export`] |
//! | `POST /api/import` | [`crate::api::import`] |
//!
//! Every answer to the API is JSON; an error is `{"error": {"field", "value", "allowed",
//! "message"}}` with a 4xx status (5xx for a failure of the server, which a panic in a
//! handler becomes rather than ending the thread). Bodies larger than
//! [`Limits::max_body_bytes`] are refused unread (413). The API's `POST`s must be sent as
//! `application/json`, which a page of another site cannot send without the server's
//! leave; and on loopback the `Host` must be this machine, so that no other site's page
//! can reach the server through a name of its own (DNS rebinding).

use crate::api::{self, ApiError, Limits};
use crate::assets;
use socket2::{Domain, Protocol, Socket, Type};
use std::io::{ErrorKind, Read};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

/// How to serve the explorer.
#[derive(Debug, Clone, PartialEq)]
pub struct ExploreOptions {
    /// Address to listen on. Default `127.0.0.1` (loopback: this machine only).
    pub host: IpAddr,
    /// Port; `0` picks a free one. Default [`ExploreOptions::DEFAULT_PORT`].
    pub port: u16,
    /// Worker threads answering requests at once (at least 1). Default 4.
    pub threads: usize,
    /// Bounds on each request's work and size.
    pub limits: Limits,
}

impl ExploreOptions {
    /// The port used unless told otherwise.
    pub const DEFAULT_PORT: u16 = 8421;
}

impl Default for ExploreOptions {
    fn default() -> Self {
        Self {
            host: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: Self::DEFAULT_PORT,
            threads: 4,
            limits: Limits::default(),
        }
    }
}

/// Why the server could not start.
#[derive(Debug)]
#[non_exhaustive]
pub enum ServeError {
    /// The address could not be listened on (in use, not this machine's, not allowed).
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The cause, in words.
        message: String,
        /// Whether the port is taken by another program.
        in_use: bool,
    },
    /// A worker thread could not be started (the system's limit on threads).
    Threads {
        /// The cause, in words.
        message: String,
    },
}

impl std::fmt::Display for ServeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServeError::Bind { addr, message, .. } => {
                write!(f, "cannot listen on {addr}: {message}")
            }
            ServeError::Threads { message } => {
                write!(f, "cannot start the server's threads: {message}")
            }
        }
    }
}

impl std::error::Error for ServeError {}

/// A bound server, not yet answering: [`Server::run`] answers until the process ends,
/// [`Server::spawn`] in the background until stopped.
pub struct Server {
    http: Arc<tiny_http::Server>,
    addr: SocketAddr,
    state: Arc<State>,
    threads: usize,
}

/// What every handler reads.
struct State {
    limits: Limits,
    /// `Host` headers accepted; empty: any (the server listens beyond loopback).
    hosts: Vec<String>,
}

/// Bind the explorer's server as `options` say. With `options.limits.read_files` the
/// measured-profile road is allowed only on a loopback address.
pub fn serve(options: &ExploreOptions) -> Result<Server, ServeError> {
    let addr = SocketAddr::new(options.host, options.port);
    let bind_error = |message: String, in_use: bool| ServeError::Bind {
        addr,
        message,
        in_use,
    };
    let listener =
        listen(addr).map_err(|e| bind_error(e.to_string(), e.kind() == ErrorKind::AddrInUse))?;
    let http = tiny_http::Server::from_listener(listener, None)
        .map_err(|e| bind_error(e.to_string(), false))?;
    let addr = http
        .server_addr()
        .to_ip()
        .unwrap_or(SocketAddr::new(options.host, options.port));
    let loopback = options.host.is_loopback();
    let mut limits = options.limits.clone();
    limits.read_files &= loopback;
    let hosts = if loopback {
        let port = addr.port();
        vec![
            format!("127.0.0.1:{port}"),
            format!("localhost:{port}"),
            format!("[::1]:{port}"),
            format!("{}", SocketAddr::new(options.host, port)),
        ]
    } else {
        Vec::new()
    };
    Ok(Server {
        http: Arc::new(http),
        addr,
        state: Arc::new(State { limits, hosts }),
        threads: options.threads.max(1),
    })
}

/// A socket listening on `addr` as `std::net::TcpListener::bind` makes one (address
/// reuse on Unix, where a restarted server would otherwise wait out the old sockets),
/// with `TCP_NODELAY` set: see this crate's manifest for why.
fn listen(addr: SocketAddr) -> std::io::Result<std::net::TcpListener> {
    let socket = Socket::new(Domain::for_address(addr), Type::STREAM, Some(Protocol::TCP))?;
    if cfg!(unix) {
        socket.set_reuse_address(true)?;
    }
    socket.set_tcp_nodelay(true)?;
    socket.bind(&addr.into())?;
    socket.listen(128)?;
    Ok(socket.into())
}

impl Server {
    /// The address it listens on (with the port picked when asked for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address, `http://127.0.0.1:PORT/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Answer requests on the worker threads, blocking this one, until the process ends.
    pub fn run(self) -> Result<(), ServeError> {
        let running = self.spawn()?;
        for w in running.workers {
            let _ = w.join();
        }
        Ok(())
    }

    /// Answer requests on background threads; the handle stops them.
    pub fn spawn(self) -> Result<Running, ServeError> {
        let mut running = Running {
            http: self.http,
            addr: self.addr,
            stop: Arc::new(AtomicBool::new(false)),
            workers: Vec::with_capacity(self.threads),
        };
        for i in 0..self.threads {
            let (http, state, stop) = (
                running.http.clone(),
                self.state.clone(),
                running.stop.clone(),
            );
            let started = std::thread::Builder::new()
                .name(format!("qcar-explore-{i}"))
                .spawn(move || worker(&http, &state, &stop));
            match started {
                Ok(w) => running.workers.push(w),
                Err(e) => {
                    running.stop();
                    return Err(ServeError::Threads {
                        message: e.to_string(),
                    });
                }
            }
        }
        Ok(running)
    }
}

/// A server answering on background threads ([`Server::spawn`]).
pub struct Running {
    http: Arc<tiny_http::Server>,
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    workers: Vec<JoinHandle<()>>,
}

impl Running {
    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address, `http://127.0.0.1:PORT/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Stop answering: each worker finishes the request it is on, then ends.
    pub fn stop(self) {
        self.stop.store(true, Ordering::SeqCst);
        for _ in &self.workers {
            self.http.unblock();
        }
        for w in self.workers {
            let _ = w.join();
        }
    }
}

fn worker(http: &tiny_http::Server, state: &State, stop: &AtomicBool) {
    while !stop.load(Ordering::SeqCst) {
        match http.recv() {
            Ok(req) => {
                // A panic in a handler (there should be none) answers 500 and keeps the
                // worker.
                let _ = catch_unwind(AssertUnwindSafe(|| handle(req, state)));
            }
            Err(_) => continue,
        }
    }
}

/// An answer: status, content type, body.
struct Reply {
    status: u16,
    content_type: &'static str,
    body: Vec<u8>,
    allow: Option<&'static str>,
}

impl Reply {
    fn json(status: u16, body: String) -> Self {
        Self {
            status,
            content_type: "application/json",
            body: body.into_bytes(),
            allow: None,
        }
    }

    fn error(e: &ApiError) -> Self {
        Self::json(e.status, e.to_json())
    }
}

/// A response header. Cannot fail: names and values are the server's own constants
/// (`'static`, never from a request), plain ASCII without line breaks, which is all
/// `tiny_http` asks of them.
fn header(name: &'static str, value: &'static str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes())
        .expect("the server's own headers are valid")
}

/// The header `name` of `req`, if given.
fn header_value(req: &tiny_http::Request, name: &'static str) -> Option<String> {
    req.headers()
        .iter()
        .find(|h| h.field.equiv(name))
        .map(|h| h.value.as_str().to_string())
}

fn handle(mut req: tiny_http::Request, state: &State) {
    let reply = catch_unwind(AssertUnwindSafe(|| route(&mut req, state))).unwrap_or_else(|_| {
        Reply::error(&ApiError::new(
            500,
            "the server failed on this request; it goes on answering others",
        ))
    });
    let mut response = tiny_http::Response::from_data(reply.body)
        .with_status_code(reply.status)
        // A length rather than chunks, however large: the answers are made whole first.
        .with_chunked_threshold(usize::MAX)
        .with_header(header("Content-Type", reply.content_type))
        .with_header(header("X-Content-Type-Options", "nosniff"))
        .with_header(header("Cache-Control", "no-store"))
        .with_header(header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; \
             connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'",
        ));
    if let Some(allow) = reply.allow {
        response = response.with_header(header("Allow", allow));
    }
    // A client that went away is no error of the server's.
    let _ = req.respond(response);
}

fn route(req: &mut tiny_http::Request, state: &State) -> Reply {
    let url = req.url().to_string();
    let path = url.split(['?', '#']).next().unwrap_or("/");
    if !state.hosts.is_empty() {
        let host = header_value(req, "Host").unwrap_or_default();
        if !state.hosts.iter().any(|h| h.eq_ignore_ascii_case(&host)) {
            return Reply::error(&ApiError::new(
                403,
                format!(
                    "this server answers requests to {} only, not to Host {host:?}",
                    state.hosts[0]
                ),
            ));
        }
    }
    let method = req.method().clone();
    let get = matches!(method, tiny_http::Method::Get | tiny_http::Method::Head);
    let post = method == tiny_http::Method::Post;
    if let Some(a) = assets::find(path) {
        if !get {
            return not_allowed(&method, path, "GET");
        }
        return Reply {
            status: 200,
            content_type: a.content_type,
            body: a.body.to_vec(),
            allow: None,
        };
    }
    let limits = &state.limits;
    let handler: fn(&[u8], &Limits) -> Result<String, ApiError> = match path {
        "/api/meta" => {
            if !get {
                return not_allowed(&method, path, "GET");
            }
            return Reply::json(200, api::meta(limits));
        }
        "/api/run" => api::run,
        "/api/toml" => api::export,
        "/api/import" => api::import,
        _ => {
            return Reply::error(&ApiError::new(
                404,
                format!("no such page or API: {}", qcar::error::Value::from(path)),
            ))
        }
    };
    if !post {
        return not_allowed(&method, path, "POST");
    }
    if path != "/api/import" {
        let ct = header_value(req, "Content-Type").unwrap_or_default();
        if !ct
            .trim()
            .to_ascii_lowercase()
            .starts_with("application/json")
        {
            return Reply::error(&ApiError::new(
                415,
                format!(
                    "{path} takes a JSON body, sent as Content-Type: application/json (not {ct:?})"
                ),
            ));
        }
    }
    let body = match read_body(req, limits.max_body_bytes) {
        Ok(b) => b,
        Err(e) => return Reply::error(&e),
    };
    match handler(&body, limits) {
        Ok(json) => Reply::json(200, json),
        Err(e) => Reply::error(&e),
    }
}

fn not_allowed(method: &tiny_http::Method, path: &str, allow: &'static str) -> Reply {
    let mut r = Reply::error(&ApiError::new(
        405,
        format!("{path} answers {allow}, not {method}"),
    ));
    r.allow = Some(allow);
    r
}

/// The request's body, at most `max` bytes: a larger one (by its `Content-Length`, or
/// as read) is a 413, read no further.
fn read_body(req: &mut tiny_http::Request, max: usize) -> Result<Vec<u8>, ApiError> {
    let too_large = |n: String| {
        ApiError::new(
            413,
            format!("the request body is {n} bytes; the explorer takes at most {max}"),
        )
    };
    if let Some(n) = req.body_length() {
        if n > max {
            return Err(too_large(n.to_string()));
        }
    }
    let mut body = Vec::new();
    req.as_reader()
        .take(max as u64 + 1)
        .read_to_end(&mut body)
        .map_err(|e| ApiError::new(400, format!("reading the request body: {e}")))?;
    if body.len() > max {
        return Err(too_large(format!("more than {max}")));
    }
    Ok(body)
}

/// Open `url` in the default browser: `$BROWSER` when set, else the desktop's opener
/// (`xdg-open`, `open`, `start`). An error says why it could not be, for a message; the
/// server runs either way.
pub fn open_browser(url: &str) -> Result<(), String> {
    use std::process::{Command, Stdio};
    let mut cmd = if let Some(b) = std::env::var_os("BROWSER").filter(|b| !b.is_empty()) {
        let mut c = Command::new(b);
        c.arg(url);
        c
    } else if cfg!(target_os = "macos") {
        let mut c = Command::new("open");
        c.arg(url);
        c
    } else if cfg!(windows) {
        let mut c = Command::new("cmd");
        c.args(["/C", "start", "", url]);
        c
    } else {
        let display = ["DISPLAY", "WAYLAND_DISPLAY"]
            .iter()
            .any(|v| std::env::var_os(v).is_some_and(|d| !d.is_empty()));
        if !display {
            return Err("no graphical display (DISPLAY and WAYLAND_DISPLAY are unset)".into());
        }
        let mut c = Command::new("xdg-open");
        c.arg(url);
        c
    };
    let program = format!("{:?}", cmd.get_program());
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("{program} could not be started: {e}"))?;
    // The opener returns once the browser has the page; a failure is only a message.
    std::thread::spawn(move || match child.wait() {
        Ok(s) if !s.success() => {
            eprintln!("note: {program} could not open the browser ({s}); open the address yourself")
        }
        _ => {}
    });
    Ok(())
}
