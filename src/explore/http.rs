//! The HTTP side (tiny_http does the protocol): who may ask, how much, and one log line per
//! request on stderr.

use std::io::Read;
use std::net::{IpAddr, SocketAddr};
use std::time::Instant;

use super::api::{Reply, page_reply};
use super::{ApiError, MAX_BODY, State, page};

/// The `Host` values that name this server: its own address or `localhost`, with its port.
/// Anything else is refused, so that a page of another site whose name was re-pointed at
/// 127.0.0.1 (DNS rebinding) cannot use it. A server listening on every address (0.0.0.0)
/// accepts any IP address as the host, which no rebinding can produce.
pub struct Hosts {
    ip: IpAddr,
    port: u16,
}

impl Hosts {
    pub fn new(address: SocketAddr) -> Hosts {
        Hosts {
            ip: address.ip(),
            port: address.port(),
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
        if name.eq_ignore_ascii_case("localhost") {
            return true;
        }
        let bare = name
            .strip_prefix('[')
            .and_then(|n| n.strip_suffix(']'))
            .unwrap_or(name);
        match bare.parse::<IpAddr>() {
            Ok(ip) => ip == self.ip || self.ip.is_unspecified(),
            Err(_) => false,
        }
    }

    /// Whether an `Origin` header's value is this server's own page.
    pub fn allows_origin(&self, origin: &str) -> bool {
        origin
            .strip_prefix("http://")
            .is_some_and(|host| self.allows(host))
    }
}

fn header<'a>(request: &'a tiny_http::Request, name: &str) -> Option<&'a str> {
    request
        .headers()
        .iter()
        .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name))
        .map(|h| h.value.as_str())
}

/// Refuses requests that are not from this server's page or a local client.
fn check_origin(state: &State, request: &tiny_http::Request) -> Result<(), ApiError> {
    let Some(host) = header(request, "Host") else {
        return Err(ApiError::bad_request("the request has no Host header"));
    };
    if !state.hosts.allows(host) {
        return Err(ApiError::forbidden(format!(
            "Host \"{host}\" is not this server (it answers to its own address and localhost)"
        )));
    }
    let reads_only = matches!(
        request.method(),
        tiny_http::Method::Get | tiny_http::Method::Head
    );
    if !reads_only
        && let Some(origin) = header(request, "Origin")
        && !state.hosts.allows_origin(origin)
    {
        return Err(ApiError::forbidden(format!(
            "a {} from another origin (\"{origin}\") is refused",
            request.method()
        )));
    }
    Ok(())
}

/// The body, at most [`MAX_BODY`] bytes.
fn read_body(request: &mut tiny_http::Request) -> Result<Vec<u8>, ApiError> {
    let too_large = || {
        ApiError::too_large(format!(
            "the body is larger than {} MiB, the most explore reads",
            MAX_BODY >> 20
        ))
    };
    if request.body_length().is_some_and(|n| n > MAX_BODY) {
        return Err(too_large());
    }
    let mut body = Vec::new();
    request
        .as_reader()
        .take(MAX_BODY as u64 + 1)
        .read_to_end(&mut body)
        .map_err(|e| ApiError::bad_request(format!("cannot read the body: {e}")))?;
    if body.len() > MAX_BODY {
        return Err(too_large());
    }
    Ok(body)
}

/// The page's own files, answered here; everything else goes to the renderer process.
fn page_file(path: &str) -> Option<Reply> {
    Some(match path {
        "/" => page_reply(page::INDEX_HTML, "text/html; charset=utf-8"),
        "/app.js" => page_reply(page::APP_JS, "text/javascript; charset=utf-8"),
        "/style.css" => page_reply(page::STYLE_CSS, "text/css; charset=utf-8"),
        _ => return None,
    })
}

/// Answers one request and logs it.
pub fn answer(state: &State, mut request: tiny_http::Request) {
    let started = Instant::now();
    let method = request.method().clone();
    let url = request.url().to_string();
    let path = url.split('?').next().unwrap_or_default().to_string();
    let reads_only = matches!(method, tiny_http::Method::Get | tiny_http::Method::Head);
    let reply = match check_origin(state, &request) {
        Err(e) => Reply::from(e),
        Ok(()) => match page_file(&path) {
            Some(file) if reads_only => file,
            Some(_) => Reply::from(ApiError::method_not_allowed(format!(
                "{path} answers GET, not {method}"
            ))),
            None => {
                let body = match method {
                    tiny_http::Method::Post => read_body(&mut request),
                    _ => Ok(Vec::new()),
                };
                match body {
                    Ok(body) => state.renderer.forward(method.as_str(), &path, &body),
                    Err(e) => Reply::from(e),
                }
            }
        },
    };
    let status = reply.status;
    let bytes = reply.body.len();
    let note = reply.note.clone();
    let close = status == 413;
    let mut response = tiny_http::Response::from_data(reply.body).with_status_code(status);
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
        if let Ok(h) = tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()) {
            response.add_header(h);
        }
    }
    let elapsed = started.elapsed().as_secs_f64() * 1e3;
    let shown: String = path.chars().filter(|c| !c.is_control()).take(200).collect();
    if state.log_requests {
        eprintln!("vkshade explore: {method} {shown} {status} {elapsed:.1} ms, {bytes} B{note}");
    }
    // A client that went away gets no answer; nothing to do about it.
    let _ = request.respond(response);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosts_of_a_loopback_server() {
        let hosts = Hosts::new("127.0.0.1:8080".parse().unwrap());
        assert!(hosts.allows("127.0.0.1:8080"));
        assert!(hosts.allows("localhost:8080"));
        assert!(hosts.allows("LocalHost:8080"));
        assert!(!hosts.allows("127.0.0.1:8081"));
        assert!(!hosts.allows("127.0.0.1"));
        assert!(!hosts.allows("evil.example:8080"));
        assert!(!hosts.allows("localhost.evil.example:8080"));
        assert!(!hosts.allows("[::1]:8080"));
        assert!(!hosts.allows("127.0.0.1:x"));
        assert!(hosts.allows_origin("http://localhost:8080"));
        assert!(!hosts.allows_origin("https://localhost:8080"));
        assert!(!hosts.allows_origin("http://evil.example:8080"));
        assert!(!hosts.allows_origin("null"));
    }

    #[test]
    fn hosts_of_servers_on_other_addresses() {
        let v6 = Hosts::new("[::1]:80".parse().unwrap());
        assert!(v6.allows("[::1]"));
        assert!(v6.allows("[::1]:80"));
        assert!(v6.allows("localhost"));
        assert!(!v6.allows("127.0.0.1"));
        let any = Hosts::new("0.0.0.0:9000".parse().unwrap());
        assert!(any.allows("192.168.1.20:9000"));
        assert!(any.allows("localhost:9000"));
        assert!(!any.allows("rebound.example:9000"));
    }
}
