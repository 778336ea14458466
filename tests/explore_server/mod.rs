//! Shared by the explore tests: a `vkshade explore` server as a subprocess (lavapipe, validation
//! on: a validation message fails the request that caused it, and the server logs it), and HTTP
//! to it.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::common::vkshade;

/// A running `vkshade explore`, killed when dropped.
pub struct Server {
    child: Child,
    /// `http://127.0.0.1:PORT` (no trailing slash).
    pub base: String,
    pub port: u16,
    log: Arc<Mutex<String>>,
    agent: ureq::Agent,
}

/// An answer: status, headers we look at, body.
pub struct Answer {
    pub status: u16,
    pub content_type: String,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Answer {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    pub fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body[..self.body.len().min(500)])
            )
        })
    }

    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    /// The one-line message of an error answer.
    pub fn error(&self) -> String {
        assert_eq!(self.content_type, "application/json", "an error is JSON");
        let json = self.json();
        let message = json["error"]
            .as_str()
            .unwrap_or_else(|| panic!("no \"error\" in {json}"))
            .to_string();
        assert!(!message.contains('\n'), "one line: {message:?}");
        assert_eq!(
            json.as_object().map(|o| o.len()),
            Some(1),
            "only the error: {json}"
        );
        message
    }
}

/// An HTTP client that hands back 4xx and 5xx answers instead of failing on them.
pub fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(300)))
        .build()
        .into()
}

fn answer(response: Result<ureq::http::Response<ureq::Body>, ureq::Error>) -> Answer {
    let mut response = response.expect("the server answers");
    let status = response.status().as_u16();
    let headers: Vec<(String, String)> = response
        .headers()
        .iter()
        .map(|(n, v)| (n.to_string(), v.to_str().unwrap_or_default().to_string()))
        .collect();
    let content_type = headers
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case("content-type"))
        .map(|(_, v)| v.clone())
        .unwrap_or_default();
    let mut body = Vec::new();
    response
        .body_mut()
        .as_reader()
        .read_to_end(&mut body)
        .expect("read the body");
    Answer {
        status,
        content_type,
        headers,
        body,
    }
}

impl Server {
    /// `vkshade explore ARGS --port 0`, once it has printed its URL.
    pub fn start(args: &[&str]) -> Server {
        Server::start_with(args, true)
    }

    /// [`Server::start`], with the validation layer on or (for timings) off.
    pub fn start_with(args: &[&str], validation: bool) -> Server {
        Server::start_with_env(args, validation, &[])
    }

    /// [`Server::start_with`], with more environment variables (for the server and its renderer
    /// processes).
    pub fn start_with_env(args: &[&str], validation: bool, env: &[(&str, &str)]) -> Server {
        let mut command = vkshade();
        if !validation {
            command.env_remove("VKSHADE_VALIDATION");
        }
        command.envs(env.iter().copied());
        command.arg("explore").args(args).args(["--port", "0"]);
        Server::spawn(command)
    }

    /// [`Server::start`] with at most `files` file descriptors open in the server (and its
    /// renderer processes): `ulimit -n FILES`.
    pub fn start_with_file_limit(args: &[&str], files: u32) -> Server {
        let vkshade = vkshade();
        let mut shell = Command::new("sh");
        for (name, value) in vkshade.get_envs() {
            match value {
                Some(value) => shell.env(name, value),
                None => shell.env_remove(name),
            };
        }
        shell
            .arg("-c")
            .arg("ulimit -n \"$0\" && exec \"$@\"")
            .arg(files.to_string())
            .arg(vkshade.get_program())
            .arg("explore")
            .args(args)
            .args(["--port", "0"]);
        Server::spawn(shell)
    }

    /// Runs `command` (a `vkshade explore`) until it has printed its URL.
    fn spawn(mut command: Command) -> Server {
        let mut child = command
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start vkshade explore");
        let log = Arc::new(Mutex::new(String::new()));
        let stderr = child.stderr.take().expect("stderr");
        let sink = log.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let mut log = sink.lock().unwrap();
                log.push_str(&line);
                log.push('\n');
            }
        });
        let stdout = child.stdout.take().expect("stdout");
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        let deadline = Instant::now() + Duration::from_secs(120);
        let url = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match receiver.recv_timeout(left) {
                Ok(line) => {
                    if let Some(at) = line.find("http://") {
                        let url = line[at..].split_whitespace().next().unwrap().to_string();
                        break url;
                    }
                }
                Err(_) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    panic!(
                        "vkshade explore printed no URL; stderr:\n{}",
                        log.lock().unwrap()
                    );
                }
            }
        };
        let base = url.trim_end_matches('/').to_string();
        let port = base
            .rsplit(':')
            .next()
            .and_then(|p| p.parse().ok())
            .expect("a port in the URL");
        Server {
            child,
            base,
            port,
            log,
            agent: agent(),
        }
    }

    pub fn get(&self, path: &str) -> Answer {
        answer(self.agent.get(&format!("{}{path}", self.base)).call())
    }

    /// POSTs `body` (JSON text) to `path`.
    pub fn post(&self, path: &str, body: &str) -> Answer {
        answer(
            self.agent
                .post(&format!("{}{path}", self.base))
                .header("Content-Type", "application/json")
                .send(body),
        )
    }

    /// POSTs with extra headers.
    pub fn post_with(&self, path: &str, body: &str, headers: &[(&str, &str)]) -> Answer {
        let mut request = self
            .agent
            .post(&format!("{}{path}", self.base))
            .header("Content-Type", "application/json");
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        answer(request.send(body))
    }

    /// GETs with extra headers.
    pub fn get_with(&self, path: &str, headers: &[(&str, &str)]) -> Answer {
        let mut request = self.agent.get(&format!("{}{path}", self.base));
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        answer(request.call())
    }

    /// A raw connection to the server (for requests no HTTP client sends), whose reads give up
    /// after `read_timeout`.
    pub fn connect(&self, read_timeout: Duration) -> TcpStream {
        let stream = TcpStream::connect(("127.0.0.1", self.port)).expect("connect");
        stream.set_read_timeout(Some(read_timeout)).unwrap();
        stream.set_write_timeout(Some(read_timeout)).unwrap();
        stream
    }

    /// `GET path` with a client that waits at most `timeout` for the answer: `None` without one.
    pub fn get_within(&self, path: &str, timeout: Duration) -> Option<Answer> {
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(timeout))
            .build()
            .into();
        agent
            .get(&format!("{}{path}", self.base))
            .call()
            .ok()
            .map(|r| answer(Ok(r)))
    }

    /// The `Host` header's value that names this server.
    pub fn host(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    /// What the server wrote on stderr so far.
    pub fn log(&self) -> String {
        self.log.lock().unwrap().clone()
    }

    /// The log once `done` holds for it (the server writes a request's line before it answers,
    /// but the pipe is read by another thread), or after 10 s whatever it is.
    pub fn log_when(&self, done: impl Fn(&str) -> bool) -> String {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            let log = self.log();
            if done(&log) || Instant::now() > deadline {
                return log;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Fails if the validation layer reported anything (the server logs each message).
    pub fn assert_no_validation_messages(&self) {
        // What the server wrote before its last answer, read by the other thread.
        std::thread::sleep(Duration::from_millis(100));
        let log = self.log();
        assert!(
            !log.contains("validation:"),
            "the validation layer reported:\n{log}"
        );
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Decodes PNG bytes with vkshade's reader (through a temporary file).
pub fn decode_png(bytes: &[u8]) -> vkshade::image::Srgb8Image {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("image.png");
    std::fs::write(&path, bytes).unwrap();
    vkshade::image::read_png(&path).expect("a PNG")
}

/// `vkshade render SCENE -o SCENE.png --quiet` (the command line, as a user saves and renders),
/// read back.
pub fn render_with_vkshade(scene: &std::path::Path) -> vkshade::image::Srgb8Image {
    let out = scene.with_extension("png");
    let run = vkshade()
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    vkshade::image::read_png(&out).unwrap()
}
