//! The HTTP side: hyper does the protocol, on a tokio runtime; this file decides who may ask, how
//! much and for how long, and writes one log line per request on stderr.
//!
//! What a hostile or broken client can do, and what stops it:
//!
//! | a client that … | is stopped by |
//! |---|---|
//! | sends a header that never ends (or too many headers) | hyper's limit, [`MAX_HEAD`] bytes: 431, the connection closed |
//! | sends its header slowly, or nothing at all, or sits idle between requests | hyper's header read timeout (`--client-timeout`): the connection closed |
//! | declares a huge body (`Content-Length: 99999999999`) | 413 before any of it is read (nothing is allocated for it); a body of up to [`DRAINED_BODY`] over the limit is read and dropped first, so the client sees the 413 rather than a broken pipe |
//! | sends its body slowly | the body's deadline (`--client-timeout`): 408, the connection closed |
//! | does not read its answer | the write timeout (`--client-timeout`): the connection closed |
//! | opens many connections | at most `max_connections` at once; more wait in the kernel's queue until one closes |
//! | … so many that the process runs out of file descriptors | the accept loop waits and tries again (tiny_http's ended on the first `EMFILE`) |
//!
//! Each connection is a task, not a thread, so a slow client costs a few KiB and blocks nobody;
//! the renderer process's requests run on tokio's blocking threads.

use std::convert::Infallible;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::sync::Arc;
use std::time::{Duration, Instant};

use http_body_util::{BodyExt, Full, LengthLimitError, Limited};
use hyper::body::{Body, Bytes, Incoming};
use hyper::header::{HeaderMap, HeaderValue};
use hyper::{Method, Request, Response, StatusCode};

use super::api::{Reply, page_reply};
use super::{ApiError, MAX_BODY, State, page};
use crate::escape;

/// The most bytes of a request's line and headers together; a larger head gets 431.
pub const MAX_HEAD: usize = 64 * 1024;

/// How long clients may take, and how many may be connected at once.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// For a request's head, for its body, for an idle connection between requests, and for
    /// each write of the answer that does not progress.
    pub client_timeout: Duration,
    /// Connections open at once.
    pub max_connections: usize,
}

/// The `Host` values that name this server, with its port: the loopback names (`localhost`,
/// `127.0.0.1`, `[::1]`), the address it listens on, and — when it listens on every address
/// (`0.0.0.0`, `::`) — this machine's own addresses and host name; and the names given with
/// `--allow-host`. Anything else is refused, so that a page of another site whose name was
/// re-pointed at this machine (DNS rebinding) cannot use it, and [`Hosts::allows_origin`] checks
/// a POST's `Origin` against the same list, so that the page of another site cannot make a
/// visitor's browser send renders and shaders here.
pub struct Hosts {
    port: u16,
    /// Lower case, without brackets or port: `localhost`, `127.0.0.1`, `::1`, `mybox`.
    names: Vec<String>,
    ips: Vec<IpAddr>,
}

impl Hosts {
    /// The hosts of a server listening on `address`: the loopback names and that address, and
    /// `allowed` (names or addresses).
    pub fn new(address: SocketAddr, allowed: &[String]) -> Hosts {
        let mut hosts = Hosts {
            port: address.port(),
            names: vec!["localhost".to_string()],
            ips: vec![
                IpAddr::V4(Ipv4Addr::LOCALHOST),
                IpAddr::V6(Ipv6Addr::LOCALHOST),
            ],
        };
        if !address.ip().is_unspecified() {
            hosts.ips.push(address.ip());
        }
        for name in allowed {
            hosts.add(name);
        }
        hosts
    }

    /// [`Hosts::new`], plus, for a server listening on every address, this machine's addresses
    /// (of every network interface) and its host name, as far as they can be found.
    pub fn of_this_machine(address: SocketAddr, allowed: &[String]) -> Hosts {
        let mut hosts = Hosts::new(address, allowed);
        if address.ip().is_unspecified() {
            if let Ok(interfaces) = if_addrs::get_if_addrs() {
                hosts.ips.extend(interfaces.iter().map(|i| i.ip()));
            }
            if let Some(name) = gethostname::gethostname().to_str() {
                hosts.add(name);
            }
        }
        hosts
    }

    fn add(&mut self, name: &str) {
        let bare = unbracket(name);
        match bare.parse::<IpAddr>() {
            Ok(ip) => self.ips.push(ip),
            Err(_) if !bare.is_empty() => self.names.push(bare.to_ascii_lowercase()),
            Err(_) => {}
        }
    }

    /// Whether a `Host` header's value names this server.
    pub fn allows(&self, host: &str) -> bool {
        let (name, port) = match host.rsplit_once(':') {
            // "[::1]:80", "localhost:80", "127.0.0.1:80"; not the colons of a bare IPv6 address.
            Some((name, port)) if !name.contains(':') || name.ends_with(']') => {
                match port.parse::<u16>() {
                    Ok(port) => (name, port),
                    Err(_) => return false,
                }
            }
            _ => (host, 80),
        };
        if port != self.port {
            return false;
        }
        let bare = unbracket(name);
        match bare.parse::<IpAddr>() {
            // An IPv6 address needs its brackets in a Host header.
            Ok(IpAddr::V6(_)) if bare == name => false,
            Ok(ip) => self.ips.contains(&ip),
            Err(_) => self.names.iter().any(|n| n.eq_ignore_ascii_case(bare)),
        }
    }

    /// Whether an `Origin` header's value is this server's own page.
    pub fn allows_origin(&self, origin: &str) -> bool {
        origin
            .strip_prefix("http://")
            .is_some_and(|host| self.allows(host))
    }

    /// The names and addresses allowed, for messages.
    fn describe(&self) -> String {
        let mut all: Vec<String> = self.names.clone();
        for ip in &self.ips {
            let shown = match ip {
                IpAddr::V6(v6) => format!("[{v6}]"),
                IpAddr::V4(v4) => v4.to_string(),
            };
            if !all.contains(&shown) {
                all.push(shown);
            }
        }
        all.join(", ")
    }
}

fn unbracket(name: &str) -> &str {
    name.strip_prefix('[')
        .and_then(|n| n.strip_suffix(']'))
        .unwrap_or(name)
}

/// A header's value as text (bytes that are not UTF-8 shown as U+FFFD); `None` when absent.
fn header(headers: &HeaderMap, name: &str) -> Option<String> {
    headers
        .get(name)
        .map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned())
}

/// Refuses requests that are not from this server's page or a local client.
fn check_origin(
    state: &State,
    method: &Method,
    headers: &HeaderMap,
    authority: Option<&str>,
) -> Result<(), ApiError> {
    let hosts = &state.hosts;
    let mut names = headers.get_all("Host").iter();
    let (Some(host), None) = (names.next(), names.next()) else {
        return Err(ApiError::bad_request(
            "the request needs one Host header (it has none, or several)",
        ));
    };
    let host = String::from_utf8_lossy(host.as_bytes());
    // A request line with an absolute URL names its host there too: both must be this server.
    for host in std::iter::once(host.as_ref()).chain(authority) {
        if !hosts.allows(host) {
            return Err(ApiError::forbidden(format!(
                "Host \"{}\" is not this server (it answers to {}, with its port; \
                 more with --allow-host)",
                escape::text(host),
                hosts.describe()
            )));
        }
    }
    let reads_only = matches!(*method, Method::GET | Method::HEAD);
    if !reads_only
        && let Some(origin) = header(headers, "Origin")
        && !hosts.allows_origin(&origin)
    {
        return Err(ApiError::forbidden(format!(
            "a {method} from another origin (\"{}\") is refused",
            escape::text(&origin)
        )));
    }
    Ok(())
}

/// A refused body up to this long is read and dropped before the 413, so that a client still
/// sending it gets the answer instead of a broken pipe; a longer one is refused at once.
const DRAINED_BODY: u64 = 8 << 20;

/// The body, at most [`MAX_BODY`] bytes, within the client timeout. A declared length over the
/// limit is refused without being kept (read and dropped up to [`DRAINED_BODY`], beyond it not
/// read at all).
async fn read_body(mut body: Incoming, limits: Limits) -> Result<Bytes, ApiError> {
    let too_large = || {
        ApiError::too_large(format!(
            "the body is larger than {} MiB, the most explore reads",
            MAX_BODY >> 20
        ))
    };
    let declared = body.size_hint().lower();
    if declared > MAX_BODY as u64 {
        if declared <= DRAINED_BODY {
            let drain = async { while let Some(Ok(_)) = body.frame().await {} };
            let _ = tokio::time::timeout(limits.client_timeout, drain).await;
        }
        return Err(too_large());
    }
    let seconds = limits.client_timeout.as_secs_f64();
    match tokio::time::timeout(
        limits.client_timeout,
        Limited::new(body, MAX_BODY).collect(),
    )
    .await
    {
        Err(_) => Err(ApiError::new(
            408,
            format!("the body did not arrive within {seconds} s"),
        )),
        Ok(Err(e)) if e.is::<LengthLimitError>() => Err(too_large()),
        Ok(Err(e)) => Err(ApiError::bad_request(format!("cannot read the body: {e}"))),
        Ok(Ok(collected)) => Ok(collected.to_bytes()),
    }
}

/// The page's own files, answered here; everything else goes to the renderer process.
fn page_file(path: &str) -> Option<Reply> {
    Some(match path {
        "/" => page_reply(page::INDEX_HTML, "text/html; charset=utf-8"),
        "/app.js" => page_reply(page::APP_JS, "text/javascript; charset=utf-8"),
        "/style.css" => page_reply(page::STYLE_CSS, "text/css; charset=utf-8"),
        _ => match path.strip_prefix("/docs/").and_then(page::course_page) {
            Some(text) => page_reply(text, "text/plain; charset=utf-8"),
            None => return None,
        },
    })
}

/// Answers one request and logs it.
async fn answer(
    state: Arc<State>,
    request: Request<Incoming>,
    limits: Limits,
) -> Result<Response<Full<Bytes>>, Infallible> {
    let started = Instant::now();
    let (parts, body) = request.into_parts();
    let method = parts.method;
    let path = parts.uri.path().to_string();
    // The renderer process sees the query too (`/api/scene?scene=…`).
    let forwarded = parts
        .uri
        .path_and_query()
        .map_or_else(|| path.clone(), |p| p.as_str().to_string());
    let authority = parts.uri.authority().map(|a| a.as_str());
    let reads_only = matches!(method, Method::GET | Method::HEAD);
    let reply = match check_origin(&state, &method, &parts.headers, authority) {
        Err(e) => Reply::from(e),
        Ok(()) => match page_file(&path) {
            Some(file) if reads_only => file,
            Some(_) => Reply::from(ApiError::method_not_allowed(format!(
                "{path} answers GET, not {method}"
            ))),
            None => {
                let body = match method {
                    Method::POST => read_body(body, limits).await,
                    _ => Ok(Bytes::new()),
                };
                match body {
                    Ok(body) => {
                        let state = state.clone();
                        let (method, path) = (method.to_string(), forwarded);
                        tokio::task::spawn_blocking(move || {
                            state.renderer.forward(&method, &path, &body)
                        })
                        .await
                        .unwrap_or_else(|e| {
                            Reply::from(ApiError::internal(format!(
                                "the request to the renderer process failed: {e}"
                            )))
                        })
                    }
                    Err(e) => Reply::from(e),
                }
            }
        },
    };
    let status = reply.status;
    let bytes = reply.body.len();
    // A refused body may still be arriving: the connection is closed after the answer.
    let close = matches!(status, 408 | 413);
    let mut response = Response::new(Full::new(Bytes::from(reply.body)));
    *response.status_mut() =
        StatusCode::from_u16(status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    let mut headers = vec![
        ("Content-Type".to_string(), reply.content_type),
        ("Cache-Control".to_string(), "no-store".to_string()),
        ("X-Content-Type-Options".to_string(), "nosniff".to_string()),
        ("Referrer-Policy".to_string(), "no-referrer".to_string()),
    ];
    if close {
        headers.push(("Connection".to_string(), "close".to_string()));
    }
    headers.extend(reply.headers);
    for (name, value) in headers {
        if let (Ok(name), Ok(value)) = (
            hyper::header::HeaderName::from_bytes(name.as_bytes()),
            HeaderValue::from_str(&value),
        ) {
            response.headers_mut().append(name, value);
        }
    }
    let elapsed = started.elapsed().as_secs_f64() * 1e3;
    let shown: String = path.chars().take(200).collect();
    if state.log_requests {
        eprintln!(
            "vkshade explore: {method} {} {status} {elapsed:.1} ms, {bytes} B{}",
            escape::text(&shown),
            escape::text(&reply.note)
        );
    }
    Ok(response)
}

/// Serves one connection until it closes, fails or times out.
async fn connection(stream: tokio::net::TcpStream, state: Arc<State>, limits: Limits) {
    let _ = stream.set_nodelay(true);
    // A write that does not progress (a client that does not read its answer) ends the
    // connection. (No read timeout here: hyper reads while a request is answered, to see the
    // client hang up, and a render may take long; its header read timeout bounds the reads.)
    let mut stream = tokio_io_timeout::TimeoutStream::new(stream);
    stream.set_write_timeout(Some(limits.client_timeout));
    let io = hyper_util::rt::TokioIo::new(Box::pin(stream));
    let service = hyper::service::service_fn(move |request| answer(state.clone(), request, limits));
    let served = hyper::server::conn::http1::Builder::new()
        .timer(hyper_util::rt::TokioTimer::new())
        .header_read_timeout(limits.client_timeout)
        .max_buf_size(MAX_HEAD)
        .max_header_size(MAX_HEAD)
        .serve_connection(io, service)
        .await;
    // A client that went away, timed out or spoke no HTTP: nothing to answer.
    drop(served);
}

/// Accepts connections until the process ends: at most `max_connections` at once, and an accept
/// that fails (out of file descriptors, say) is tried again after a pause, with one log line
/// per burst of failures.
pub async fn serve(listener: tokio::net::TcpListener, state: Arc<State>, limits: Limits) {
    let permits = Arc::new(tokio::sync::Semaphore::new(limits.max_connections.max(1)));
    let mut failing_since: Option<Instant> = None;
    loop {
        let Ok(permit) = permits.clone().acquire_owned().await else {
            return;
        };
        match listener.accept().await {
            Ok((stream, _)) => {
                if let Some(since) = failing_since.take() {
                    eprintln!(
                        "vkshade explore: accepting connections again (after {:.1} s)",
                        since.elapsed().as_secs_f64()
                    );
                }
                let state = state.clone();
                tokio::spawn(async move {
                    connection(stream, state, limits).await;
                    drop(permit);
                });
            }
            Err(e) => {
                drop(permit);
                if failing_since.is_none() {
                    failing_since = Some(Instant::now());
                    eprintln!(
                        "vkshade explore: cannot accept a connection ({e}); trying again until \
                         it works"
                    );
                }
                // EMFILE leaves the connection queued; a pause lets idle connections time out
                // instead of spinning on the same error.
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosts_of_a_loopback_server() {
        let hosts = Hosts::new("127.0.0.1:8080".parse().unwrap(), &[]);
        assert!(hosts.allows("127.0.0.1:8080"));
        assert!(hosts.allows("localhost:8080"));
        assert!(hosts.allows("LocalHost:8080"));
        assert!(hosts.allows("[::1]:8080"));
        assert!(!hosts.allows("127.0.0.1:8081"));
        assert!(!hosts.allows("127.0.0.1"));
        assert!(!hosts.allows("evil.example:8080"));
        assert!(!hosts.allows("localhost.evil.example:8080"));
        assert!(!hosts.allows("127.0.0.1:x"));
        assert!(!hosts.allows("::1:8080"));
        assert!(hosts.allows_origin("http://localhost:8080"));
        assert!(!hosts.allows_origin("https://localhost:8080"));
        assert!(!hosts.allows_origin("http://evil.example:8080"));
        assert!(!hosts.allows_origin("null"));
    }

    #[test]
    fn hosts_of_servers_on_other_addresses() {
        let v6 = Hosts::new("[::1]:80".parse().unwrap(), &[]);
        assert!(v6.allows("[::1]"));
        assert!(v6.allows("[::1]:80"));
        assert!(v6.allows("localhost"));
        let lan = Hosts::new("192.168.1.20:9000".parse().unwrap(), &[]);
        assert!(lan.allows("192.168.1.20:9000"));
        assert!(!lan.allows("192.168.1.21:9000"));
    }

    #[test]
    fn a_server_on_every_address_allows_no_other_ip_address() {
        // Before: any IP address was allowed, and the Origin check reused it, so the page of
        // any site served from an IP address on the same port could POST here.
        let any = Hosts::new("0.0.0.0:9000".parse().unwrap(), &[]);
        assert!(any.allows("localhost:9000"));
        assert!(any.allows("127.0.0.1:9000"));
        assert!(!any.allows("192.0.2.7:9000"));
        assert!(!any.allows("[2001:db8::1]:9000"));
        assert!(!any.allows("0.0.0.0:9000"));
        assert!(!any.allows_origin("http://192.0.2.7:9000"));
        assert!(!any.allows("rebound.example:9000"));
        let named = Hosts::new(
            "0.0.0.0:9000".parse().unwrap(),
            &["MyBox.lan".to_string(), "192.0.2.7".to_string()],
        );
        assert!(named.allows("mybox.lan:9000"));
        assert!(named.allows("192.0.2.7:9000"));
        assert!(named.allows_origin("http://192.0.2.7:9000"));
        assert!(!named.allows("192.0.2.8:9000"));
        // This machine's own addresses: every interface's, loopback included.
        let machine = Hosts::of_this_machine("0.0.0.0:9000".parse().unwrap(), &[]);
        assert!(machine.allows("127.0.0.1:9000"));
        assert!(!machine.allows("192.0.2.7:9000"));
    }
}
