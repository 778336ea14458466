//! The renderer process: the server's GPU work runs in a child process (`vkshade explore
//! --worker`), so that a shader that never ends can really be stopped.
//!
//! lavapipe cannot cancel a draw: after a GPU wait times out, its threads go on running the
//! shader. In one process they would keep both cores busy (for hours, for an endless loop) and
//! every later frame would be slow. So the renderer process answers the request with the
//! timeout's error and marks its reply *abandon*; the server then kills it, which stops that
//! work, and starts a new one, which opens the device anew, before it answers the client. A
//! renderer process that crashes or stops answering (the server waits a generous backstop beyond
//! the GPU timeout) is replaced the same way.
//!
//! Messages on the pipes: one line of JSON (with `body_len`), then that many bytes of body.

use std::ffi::OsString;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

use serde_json::{Value, json};

use super::ApiError;
use super::api::Reply;

/// Writes one message: the header as a JSON line with `body_len` added, then the body.
pub fn write_message(out: &mut impl Write, header: Value, body: &[u8]) -> std::io::Result<()> {
    let mut header = header;
    header["body_len"] = json!(body.len());
    let mut line = header.to_string();
    line.push('\n');
    out.write_all(line.as_bytes())?;
    out.write_all(body)?;
    out.flush()
}

/// Reads one message; `None` at the end of the stream.
pub fn read_message(input: &mut impl BufRead) -> std::io::Result<Option<(Value, Vec<u8>)>> {
    let mut line = String::new();
    if input.read_line(&mut line)? == 0 {
        return Ok(None);
    }
    let header: Value = serde_json::from_str(&line).map_err(std::io::Error::other)?;
    let length = header["body_len"]
        .as_u64()
        .ok_or_else(|| std::io::Error::other("a message without body_len"))?;
    let mut body = vec![0; usize::try_from(length).map_err(std::io::Error::other)?];
    input.read_exact(&mut body)?;
    Ok(Some((header, body)))
}

/// What a renderer process says when it is ready: the scene it serves and its device.
#[derive(Clone, Debug)]
pub struct Hello {
    pub label: String,
    pub device: String,
}

type Message = std::io::Result<Option<(Value, Vec<u8>)>>;

/// A running renderer process.
struct Running {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Message>,
}

/// The server's handle on its renderer process, replaced whenever it fails.
pub struct RenderProcess {
    program: PathBuf,
    args: Vec<OsString>,
    /// The first message each process reads: what to open (see `worker::WorkerOptions`).
    options: Value,
    /// How long a request may take in all before the process is taken for stuck.
    backstop: Duration,
    running: Mutex<Option<Running>>,
}

impl RenderProcess {
    /// Starts `program args…`, hands it `options` and waits until it is ready.
    pub fn start(
        program: PathBuf,
        args: Vec<OsString>,
        options: Value,
        backstop: Duration,
    ) -> Result<(RenderProcess, Hello), String> {
        let process = RenderProcess {
            program,
            args,
            options,
            backstop,
            running: Mutex::new(None),
        };
        let (running, hello) = process.spawn()?;
        *process.lock() = Some(running);
        Ok((process, hello))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Running>> {
        self.running.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn spawn(&self) -> Result<(Running, Hello), String> {
        let mut child = Command::new(&self.program)
            .args(&self.args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                format!(
                    "cannot start the renderer process ({}): {e}",
                    self.program.display()
                )
            })?;
        let mut stdin = child.stdin.take().expect("piped");
        let stdout = child.stdout.take().expect("piped");
        // A process that cannot read its options ends, and says so below.
        let _ = write_message(&mut stdin, self.options.clone(), &[]);
        let (sender, messages) = channel();
        std::thread::spawn(move || {
            let mut stdout = BufReader::new(stdout);
            loop {
                let message = read_message(&mut stdout);
                let last = !matches!(message, Ok(Some(_)));
                if sender.send(message).is_err() || last {
                    break;
                }
            }
        });
        let mut running = Running {
            child,
            stdin,
            messages,
        };
        let failed = |running: &mut Running, why: String| {
            let _ = running.child.kill();
            let _ = running.child.wait();
            Err(why)
        };
        match running.messages.recv_timeout(Duration::from_secs(300)) {
            Ok(Ok(Some((header, _)))) if header.get("hello").is_some() => {
                let text = |key: &str| header["hello"][key].as_str().unwrap_or("").to_string();
                let hello = Hello {
                    label: text("label"),
                    device: text("device"),
                };
                Ok((running, hello))
            }
            Ok(Ok(Some((header, _)))) => {
                let why = header["failed"]
                    .as_str()
                    .unwrap_or("the renderer process did not start")
                    .to_string();
                failed(&mut running, why)
            }
            _ => failed(
                &mut running,
                "the renderer process ended before it was ready (see the lines above)".into(),
            ),
        }
    }

    /// Ends the running process (if any) and starts another; says what happened, for the reply.
    fn replace(&self, slot: &mut Option<Running>, why: &str) -> String {
        if let Some(mut old) = slot.take() {
            let pid = old.child.id();
            let _ = old.child.kill();
            let _ = old.child.wait();
            eprintln!("vkshade explore: stopped the renderer process {pid} ({why})");
        }
        match self.spawn() {
            Ok((running, _)) => {
                eprintln!(
                    "vkshade explore: a new renderer process {} opened the device",
                    running.child.id()
                );
                *slot = Some(running);
                "the device was reopened".to_string()
            }
            Err(e) => format!(
                "a new renderer process could not start ({e}); the next request tries again"
            ),
        }
    }

    /// Hands a request to the renderer process and returns its reply, replacing the process when
    /// it gave up on the GPU, crashed or did not answer.
    pub fn forward(&self, method: &str, path: &str, body: &[u8]) -> Reply {
        let mut slot = self.lock();
        if slot.is_none() {
            match self.spawn() {
                Ok((running, _)) => *slot = Some(running),
                Err(e) => return Reply::from(ApiError::unavailable(e)),
            }
        }
        let running = slot.as_mut().expect("started above");
        let request = json!({ "method": method, "path": path });
        if write_message(&mut running.stdin, request, body).is_err() {
            let note = self.replace(&mut slot, "it had stopped");
            return Reply::from(ApiError::unavailable(format!(
                "the renderer process had stopped; {note}: send the request again"
            )));
        }
        match running.messages.recv_timeout(self.backstop) {
            Ok(Ok(Some((header, body)))) => {
                let mut reply = Reply::from_message(&header, body);
                if header["abandon"] == true {
                    let note = self.replace(&mut slot, "its GPU work did not finish");
                    reply.add_to_error(&note);
                }
                reply
            }
            Err(RecvTimeoutError::Timeout) => {
                let seconds = self.backstop.as_secs();
                let note = self.replace(&mut slot, "it did not answer");
                Reply::from(ApiError::gpu_failed(format!(
                    "the renderer did not answer within {seconds} s; {note}"
                )))
            }
            _ => {
                let note = self.replace(&mut slot, "it ended");
                Reply::from(ApiError::internal(format!(
                    "the renderer process ended while answering (a crash of the driver?); {note}"
                )))
            }
        }
    }
}

impl Drop for RenderProcess {
    fn drop(&mut self) {
        if let Some(mut running) = self.lock().take() {
            let _ = running.child.kill();
            let _ = running.child.wait();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip() {
        let mut pipe = Vec::new();
        write_message(&mut pipe, json!({ "path": "/api/render" }), b"{\n\"a\": 1}").unwrap();
        write_message(&mut pipe, json!({ "status": 200 }), &[0, 159, 255]).unwrap();
        let mut input = std::io::Cursor::new(pipe);
        let (header, body) = read_message(&mut input).unwrap().unwrap();
        assert_eq!(header["path"], "/api/render");
        assert_eq!(body, b"{\n\"a\": 1}");
        let (header, body) = read_message(&mut input).unwrap().unwrap();
        assert_eq!(header["status"], 200);
        assert_eq!(body, [0, 159, 255]);
        assert!(read_message(&mut input).unwrap().is_none());
    }
}
