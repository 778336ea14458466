//! The renderer process: the server's GPU work runs in a child process (`vkshade explore
//! --worker`), so that a shader that never ends can really be stopped.
//!
//! lavapipe cannot cancel a draw: after a GPU wait times out, its threads go on running the
//! shader. In one process they would keep both cores busy (for hours, for an endless loop) and
//! every later frame would be slow. So the renderer process answers the request with the
//! timeout's error and marks its reply *abandon*; the server then kills it, which stops that
//! work, and starts a new one, which opens the device anew, before it answers the client. A
//! renderer process that crashes or stops answering (the server waits a generous backstop beyond
//! the GPU timeout) is replaced the same way, and the answer says how it ended: a stack overflow
//! (Rust's runtime says so on stderr, which the server reads and passes on), a signal, an exit
//! code. A process whose compiled shaders hold too many bytes (they live as long as it does)
//! asks to be retired: the server ends it after the answer, and the next request starts another.
//!
//! Messages on the pipes: one line of JSON (with `body_len`), then that many bytes of body.

use std::collections::VecDeque;
use std::ffi::OsString;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::sync::{Arc, Mutex};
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
    /// Its last lines on stderr (which the server writes on its own stderr as they come).
    stderr: Arc<Mutex<VecDeque<String>>>,
    /// Ends when its stderr does.
    stderr_done: Receiver<()>,
}

/// How many of a renderer process's last stderr lines are kept, to tell how it ended.
const STDERR_LINES: usize = 32;

/// What Rust's runtime writes when a thread overflows its stack (before it aborts).
const STACK_OVERFLOW: &str = "has overflowed its stack";

impl Running {
    /// Ends the process: kills it (it may have ended already).
    fn end(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Waits for a process whose stdout ended (it is dying) and says how it ended: "it
    /// overflowed its stack", "it was killed by signal 11 (SIGSEGV…)", "it exited with code 1";
    /// one that still runs after 2 s is killed.
    fn ended(mut self) -> String {
        let mut status = None;
        for _ in 0..40 {
            status = self.child.try_wait().ok().flatten();
            if status.is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        let Some(status) = status else {
            return "it stopped answering and was killed".to_string();
        };
        // Whatever it wrote before it ended has been passed on once its stderr is closed.
        let _ = self.stderr_done.recv_timeout(Duration::from_secs(2));
        let tail = self.stderr.lock().unwrap_or_else(|e| e.into_inner());
        if tail.iter().any(|line| line.contains(STACK_OVERFLOW)) {
            return "it overflowed its stack".to_string();
        }
        describe_exit(status)
    }
}

/// An exit status in words.
fn describe_exit(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    if let Some(code) = status.code() {
        return format!("it exited with code {code}");
    }
    match status.signal() {
        Some(signal) => {
            let (name, what) = match signal {
                libc::SIGSEGV => ("SIGSEGV", ": a crash, in the driver or the compiler?"),
                libc::SIGBUS => ("SIGBUS", ": a crash, in the driver?"),
                libc::SIGILL => ("SIGILL", ": a crash, in the driver?"),
                libc::SIGFPE => ("SIGFPE", ": a crash, in the driver?"),
                libc::SIGABRT => ("SIGABRT", ": it aborted"),
                libc::SIGKILL => ("SIGKILL", ": killed from outside, out of memory?"),
                libc::SIGTERM => ("SIGTERM", ": stopped from outside"),
                _ => ("", ""),
            };
            if name.is_empty() {
                format!("it was killed by signal {signal}")
            } else {
                format!("it was killed by signal {signal} ({name}{what})")
            }
        }
        None => "it ended".to_string(),
    }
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
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                format!(
                    "cannot start the renderer process ({}): {e}",
                    self.program.display()
                )
            })?;
        let mut stdin = child.stdin.take().expect("piped");
        let stdout = child.stdout.take().expect("piped");
        let stderr = child.stderr.take().expect("piped");
        // Its stderr, passed on line by line (control characters escaped), the last lines kept.
        let tail = Arc::new(Mutex::new(VecDeque::new()));
        let (stderr_sender, stderr_done) = channel();
        let kept = tail.clone();
        std::thread::spawn(move || {
            let mut lines = BufReader::new(stderr);
            let mut line = Vec::new();
            while matches!(lines.read_until(b'\n', &mut line), Ok(n) if n > 0) {
                let text = String::from_utf8_lossy(&line);
                let text = text.trim_end_matches(['\n', '\r']);
                eprintln!("{}", crate::escape::text(text));
                let mut kept = kept.lock().unwrap_or_else(|e| e.into_inner());
                if kept.len() == STDERR_LINES {
                    kept.pop_front();
                }
                kept.push_back(text.chars().take(1000).collect::<String>());
                drop(kept);
                line.clear();
            }
            let _ = stderr_sender.send(());
        });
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
        let running = Running {
            child,
            stdin,
            messages,
            stderr: tail,
            stderr_done,
        };
        let failed = |running: Running, why: String| {
            running.end();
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
                failed(running, why)
            }
            _ => failed(
                running,
                "the renderer process ended before it was ready (see the lines above)".into(),
            ),
        }
    }

    /// Ends the running process (if any) and starts another; says what happened, for the reply.
    fn replace(&self, slot: &mut Option<Running>, why: &str) -> String {
        if let Some(old) = slot.take() {
            let pid = old.child.id();
            old.end();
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
            let pid = running.child.id();
            let how = slot
                .take()
                .map_or_else(|| "it had ended".to_string(), Running::ended);
            eprintln!("vkshade explore: the renderer process {pid} had ended: {how}");
            let note = self.replace(&mut slot, "it had ended");
            return Reply::from(ApiError::unavailable(format!(
                "the renderer process had ended ({how}); {note}: send the request again"
            )));
        }
        match running.messages.recv_timeout(self.backstop) {
            Ok(Ok(Some((header, body)))) => {
                let mut reply = Reply::from_message(&header, body);
                if reply.abandon {
                    let note = self.replace(&mut slot, "its GPU work did not finish");
                    reply.add_to_error(&note);
                } else if let Some(bytes) = reply.retire
                    && let Some(old) = slot.take()
                {
                    // Its compiled shaders are freed with it; the next request starts another.
                    let pid = old.child.id();
                    old.end();
                    eprintln!(
                        "vkshade explore: stopped the renderer process {pid} (its compiled \
                         shaders hold {:.1} MiB, which only a new process frees)",
                        bytes as f64 / (1 << 20) as f64
                    );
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
                let pid = running.child.id();
                let how = slot
                    .take()
                    .map_or_else(|| "it had ended".to_string(), Running::ended);
                eprintln!("vkshade explore: the renderer process {pid} ended: {how}");
                let note = self.replace(&mut slot, "it ended");
                let what = if how.contains("overflowed") {
                    format!(
                        "the renderer process overflowed its stack while answering {method} \
                         {path} (a shader nested too deeply for the compiler?)"
                    )
                } else {
                    format!("the renderer process ended while answering {method} {path} ({how})")
                };
                Reply::from(ApiError::internal(format!("{what}; {note}")))
            }
        }
    }
}

impl Drop for RenderProcess {
    fn drop(&mut self) {
        if let Some(running) = self.lock().take() {
            running.end();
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
