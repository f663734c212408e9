//! A tiny threaded HTTP/1.1 server on 127.0.0.1, for tests (feature `loopback`).
//!
//! Why real sockets: the download tests (here and in the dataset plugins) exercise exactly
//! the client used in production, against a server whose misbehaviour is scripted. Each
//! route serves fixed bytes with a [`Behaviour`] (honour Range, ignore it, drop the
//! connection mid-body a number of times, fail with a status a number of times). Every
//! request is recorded ([`Seen`]) so tests can assert what the client sent. Not meant to
//! face a network: it binds loopback only and answers one request per connection.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::{Arc, Mutex};

/// How a route answers.
#[derive(Debug, Clone)]
pub enum Behaviour {
    /// 200, or 206 for a `Range: bytes=N-` request.
    Normal,
    /// Always 200 with the whole body, whatever Range says.
    IgnoreRange,
    /// The first `times` requests send the headers of the full answer, then only
    /// `after` bytes of the body, then close. Later requests are Normal.
    DropAfter {
        /// Body bytes sent before the connection is closed.
        after: usize,
        /// How many requests are cut short.
        times: usize,
    },
    /// The first `times` requests get `status`; later ones are Normal.
    FailWith {
        /// The HTTP status.
        status: u16,
        /// How many requests fail.
        times: usize,
    },
}

/// One served path.
#[derive(Debug, Clone)]
struct Route {
    body: Vec<u8>,
    behaviour: Behaviour,
    content_type: &'static str,
}

/// What the client sent.
#[derive(Debug, Clone)]
pub struct Seen {
    /// The request path (with its query).
    pub path: String,
    /// The Range header, if any.
    pub range: Option<String>,
    /// The User-Agent header, if any.
    pub user_agent: Option<String>,
}

#[derive(Default)]
struct State {
    routes: HashMap<String, (Route, usize)>,
    seen: Vec<Seen>,
}

/// A running server (threads live until the test process ends).
pub struct Server {
    /// The bound address (127.0.0.1 and a free port).
    pub addr: SocketAddr,
    state: Arc<Mutex<State>>,
}

impl Server {
    /// Binds a free loopback port and serves in background threads.
    pub fn start() -> std::io::Result<Self> {
        let listener = TcpListener::bind("127.0.0.1:0")?;
        let addr = listener.local_addr()?;
        let state = Arc::new(Mutex::new(State::default()));
        let shared = state.clone();
        std::thread::spawn(move || {
            for stream in listener.incoming().flatten() {
                let state = shared.clone();
                std::thread::spawn(move || serve(stream, &state));
            }
        });
        Ok(Self { addr, state })
    }

    /// `http://127.0.0.1:PORT<path>`.
    pub fn url(&self, path: &str) -> String {
        format!("http://{}{}", self.addr, path)
    }

    /// Serves `body` at `path` (binary content type).
    pub fn route(&self, path: &str, body: Vec<u8>, behaviour: Behaviour) {
        self.route_typed(path, body, behaviour, "application/octet-stream");
    }

    /// Serves `body` at `path` with a content type.
    pub fn route_typed(&self, path: &str, body: Vec<u8>, behaviour: Behaviour, ct: &'static str) {
        let route = Route {
            body,
            behaviour,
            content_type: ct,
        };
        lock(&self.state)
            .routes
            .insert(path.to_string(), (route, 0));
    }

    /// The requests received so far.
    pub fn seen(&self) -> Vec<Seen> {
        lock(&self.state).seen.clone()
    }
}

/// The state, even after a serving thread panicked.
fn lock(state: &Mutex<State>) -> std::sync::MutexGuard<'_, State> {
    state.lock().unwrap_or_else(|p| p.into_inner())
}

fn serve(stream: TcpStream, state: &Mutex<State>) {
    let mut reader = BufReader::new(match stream.try_clone() {
        Ok(s) => s,
        Err(_) => return,
    });
    let mut line = String::new();
    if reader.read_line(&mut line).unwrap_or(0) == 0 {
        return;
    }
    let path = line.split_whitespace().nth(1).unwrap_or("/").to_string();
    let mut range = None;
    let mut user_agent = None;
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h).unwrap_or(0) == 0 || h == "\r\n" || h == "\n" {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            match k.trim().to_ascii_lowercase().as_str() {
                "range" => range = Some(v.trim().to_string()),
                "user-agent" => user_agent = Some(v.trim().to_string()),
                _ => {}
            }
        }
    }
    let route = {
        let mut st = lock(state);
        st.seen.push(Seen {
            path: path.clone(),
            range: range.clone(),
            user_agent,
        });
        match st.routes.get_mut(&path) {
            Some((route, count)) => {
                *count += 1;
                Some((route.clone(), *count))
            }
            None => None,
        }
    };
    let mut out = stream;
    let Some((route, count)) = route else {
        let _ = out
            .write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
        return;
    };
    let body = &route.body;
    let total = body.len();
    let head = |status: &str, extra: String, len: usize| {
        format!(
            "HTTP/1.1 {status}\r\nContent-Type: {}\r\nContent-Length: {len}\r\n{extra}Connection: close\r\n\r\n",
            route.content_type
        )
    };
    match route.behaviour {
        Behaviour::FailWith { status, times } if count <= times => {
            let _ = out.write_all(head(&format!("{status} Failing"), String::new(), 0).as_bytes());
            return;
        }
        Behaviour::DropAfter { after, times } if count <= times => {
            let _ = out.write_all(head("200 OK", String::new(), total).as_bytes());
            let _ = out.write_all(&body[..after.min(total)]);
            let _ = out.flush();
            let _ = out.shutdown(std::net::Shutdown::Both);
            return;
        }
        _ => {}
    }
    let honour_range = !matches!(route.behaviour, Behaviour::IgnoreRange);
    let start = range
        .as_deref()
        .filter(|_| honour_range)
        .and_then(|r| r.strip_prefix("bytes="))
        .and_then(|r| r.strip_suffix('-'))
        .and_then(|s| s.parse::<usize>().ok());
    match start {
        Some(s) if s >= total => {
            let extra = format!("Content-Range: bytes */{total}\r\n");
            let _ = out.write_all(head("416 Range Not Satisfiable", extra, 0).as_bytes());
        }
        Some(s) => {
            let extra = format!("Content-Range: bytes {s}-{}/{total}\r\n", total - 1);
            let _ = out.write_all(head("206 Partial Content", extra, total - s).as_bytes());
            let _ = out.write_all(&body[s..]);
        }
        None => {
            let _ = out.write_all(head("200 OK", String::new(), total).as_bytes());
            let _ = out.write_all(body);
        }
    }
    let _ = out.flush();
}
