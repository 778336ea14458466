//! `vkshade explore` against hostile and broken clients (issue 31): every attack is sent to
//! 127.0.0.1 only, bounded in count and time, and after each the server still answers. Each test
//! failed against the tiny_http server that came before (named in its comment).

mod common;
mod explore_server;

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use explore_server::Server;
use serde_json::json;

/// How long a test waits for an answer that a working server gives at once (or after its
/// `--client-timeout` of a few seconds): only a server that never answers reaches it.
const PATIENCE: Duration = Duration::from_secs(60);

/// Reads an answer's head (up to the blank line): its status, or `None` when the connection
/// closed (or was reset) first.
fn read_status(stream: &mut TcpStream) -> Option<u16> {
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    let started = Instant::now();
    while !head.ends_with(b"\r\n\r\n") && started.elapsed() < PATIENCE {
        match stream.read(&mut byte) {
            Ok(0) => return None,
            Ok(_) => head.push(byte[0]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => return None,
        }
    }
    let head = String::from_utf8_lossy(&head);
    head.split_whitespace().nth(1)?.parse().ok()
}

/// The page still answers.
fn assert_serves(server: &Server) {
    let page = server
        .get_within("/", PATIENCE)
        .unwrap_or_else(|| panic!("GET / got no answer; log:\n{}", server.log()));
    assert_eq!(page.status, 200);
    assert_eq!(server.post("/api/render", "{}").status, 200);
}

#[test]
fn a_huge_declared_body_gets_413_and_the_server_goes_on() {
    // tiny_http answered 413, then allocated the unread body's size on drop and the server died
    // ("memory allocation of 99999999999 bytes failed").
    let server = Server::start(&[]);
    let mut stream = server.connect(PATIENCE);
    let request = format!(
        "POST /api/render HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\n\
         Content-Length: 99999999999\r\n\r\n{{",
        server.host()
    );
    stream.write_all(request.as_bytes()).unwrap();
    assert_eq!(read_status(&mut stream), Some(413));
    drop(stream);
    // A body without a declared length (chunked) is cut off at the limit too.
    let mut stream = server.connect(PATIENCE);
    let head = format!(
        "POST /api/render HTTP/1.1\r\nHost: {}\r\nTransfer-Encoding: chunked\r\n\r\n",
        server.host()
    );
    stream.write_all(head.as_bytes()).unwrap();
    let chunk = format!("10000\r\n{}\r\n", "x".repeat(0x10000));
    for _ in 0..20 {
        if stream.write_all(chunk.as_bytes()).is_err() {
            break;
        }
    }
    assert_eq!(read_status(&mut stream), Some(413));
    drop(stream);
    assert_serves(&server);
    let log = server.log();
    assert!(!log.contains("memory allocation"), "{log}");
}

#[test]
fn an_endless_header_is_cut_off_at_64_kib() {
    // tiny_http read a header line for as long as it came: +1 MB of memory per MB sent.
    let server = Server::start(&[]);
    let mut stream = server.connect(PATIENCE);
    let start = format!("GET / HTTP/1.1\r\nHost: {}\r\nX-Endless: ", server.host());
    stream.write_all(start.as_bytes()).unwrap();
    let chunk = vec![b'a'; 64 * 1024];
    let most = 64 << 20;
    let mut sent = 0usize;
    while sent < most {
        match stream.write(&chunk) {
            Ok(n) => sent += n,
            Err(_) => break,
        }
    }
    // The server closed the connection (a 431, then a reset for the bytes it did not read);
    // what the kernel's buffers took before is all that was sent.
    assert!(
        sent < most,
        "the server read {} MiB of one header",
        sent >> 20
    );
    drop(stream);
    // Too many headers, each short, are refused the same way.
    let mut stream = server.connect(PATIENCE);
    let mut request = format!("GET / HTTP/1.1\r\nHost: {}\r\n", server.host());
    for i in 0..200 {
        request.push_str(&format!("X-H{i}: {i}\r\n"));
    }
    request.push_str("\r\n");
    let _ = stream.write_all(request.as_bytes());
    assert_ne!(read_status(&mut stream), Some(200));
    drop(stream);
    assert_serves(&server);
}

/// Sends `head` and then one byte of `rest` every 200 ms, for [`PATIENCE`] at most; returns the
/// status the server answered (`None`: it closed the connection without one) and how many bytes
/// of `rest` went out.
fn trickle(port: u16, head: String, rest: Vec<u8>) -> (Option<u16>, usize) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    stream.write_all(head.as_bytes()).unwrap();
    let started = Instant::now();
    let mut sent = 0;
    let mut byte = [0u8; 1];
    while started.elapsed() < PATIENCE {
        match stream.read(&mut byte) {
            Ok(0) => return (None, sent),
            Ok(_) => {
                // The answer's first byte: read the rest of its status line.
                let mut line = vec![byte[0]];
                while !line.ends_with(b"\r\n") && stream.read(&mut byte).is_ok_and(|n| n == 1) {
                    line.push(byte[0]);
                }
                let line = String::from_utf8_lossy(&line);
                return (
                    line.split_whitespace().nth(1).and_then(|s| s.parse().ok()),
                    sent,
                );
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => return (None, sent),
        }
        if sent < rest.len() && stream.write_all(&rest[sent..=sent]).is_ok() {
            sent += 1;
        }
    }
    panic!("the server neither answered nor closed a connection that trickled for {PATIENCE:?}");
}

#[test]
fn slow_clients_do_not_keep_the_page_from_answering_and_are_cut_off() {
    // With tiny_http, four clients that sent a POST's header and then a byte a second held its
    // four threads (bodies over 1 KiB were read with no timeout): GET / got no answer.
    let server = Server::start(&["--client-timeout", "3"]);
    let port = server.port;
    let host = server.host();
    let body = json!({ "pad": "x".repeat(1900) }).to_string().into_bytes();
    let slow_bodies: Vec<_> = (0..8)
        .map(|_| {
            let head = format!(
                "POST /api/render HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n\
                 Content-Length: {}\r\n\r\n",
                body.len()
            );
            let body = body.clone();
            std::thread::spawn(move || trickle(port, head, body))
        })
        .collect();
    // Slow headers (slowloris), and a client that connects and says nothing.
    let slow_heads: Vec<_> = (0..4)
        .map(|_| {
            let rest = format!("Host: {host}\r\nX-Slow: {}\r\n\r\n", "y".repeat(500)).into_bytes();
            std::thread::spawn(move || trickle(port, "GET / HTTP/1.1\r\n".to_string(), rest))
        })
        .collect();
    let silent = server.connect(PATIENCE);
    std::thread::sleep(Duration::from_millis(500));
    let page = server
        .get_within("/", PATIENCE)
        .expect("GET / is answered while slow clients are connected");
    assert_eq!(page.status, 200);
    for slow in slow_bodies {
        let (status, sent) = slow.join().unwrap();
        assert_eq!(status, Some(408), "a body trickled for {sent} bytes");
        assert!(sent < body.len());
    }
    for slow in slow_heads {
        let (status, sent) = slow.join().unwrap();
        assert_ne!(status, Some(200), "a header trickled for {sent} bytes");
    }
    // The silent one was closed too.
    let mut silent = silent;
    let mut byte = [0u8; 1];
    let closed = matches!(silent.read(&mut byte), Ok(0) | Err(_));
    assert!(closed, "a connection that sent nothing was closed");
    let log = server.log_when(|l| l.contains(" 408 "));
    assert!(log.contains("the body did not arrive within 3 s"), "{log}");
    assert_serves(&server);
}

#[test]
fn out_of_file_descriptors_the_server_accepts_again_once_idle_connections_close() {
    // tiny_http's accept loop ended on the first EMFILE (300 idle connections under
    // `ulimit -n 256`): the server lived on but never accepted another connection.
    let server = Server::start_with_file_limit(&["--client-timeout", "2"], 64);
    let idle: Vec<TcpStream> = (0..150)
        .map(|_| TcpStream::connect(("127.0.0.1", server.port)).expect("queued"))
        .collect();
    let log = server.log_when(|l| l.contains("cannot accept a connection"));
    assert!(
        log.contains("Too many open files"),
        "the server ran out of file descriptors: {log}"
    );
    // While they are still open: the idle ones time out, and the server accepts again.
    let page = server
        .get_within("/", PATIENCE)
        .unwrap_or_else(|| panic!("GET / got no answer; log:\n{}", server.log()));
    assert_eq!(page.status, 200);
    assert!(server.log().contains("accepting connections again"));
    drop(idle);
    assert_serves(&server);
}

#[test]
fn on_every_address_only_this_machine_s_names_are_its_host() {
    // With --listen 0.0.0.0 any IP address passed as the Host, and the Origin check reused it:
    // the page of any site served from an IP address on the same port could POST renders here.
    let server = Server::start(&["--listen", "0.0.0.0"]);
    let port = server.port;
    let foreign = format!("192.0.2.7:{port}");
    let answer = server.get_with("/api/scene", &[("Host", &foreign)]);
    assert_eq!(answer.status, 403);
    assert!(
        answer.error().contains("is not this server"),
        "{}",
        answer.error()
    );
    let origin = format!("http://{foreign}");
    let answer = server.post_with("/api/render", "{}", &[("Origin", &origin)]);
    assert_eq!(answer.status, 403);
    assert!(
        answer.error().contains("from another origin"),
        "{}",
        answer.error()
    );
    for own in [format!("127.0.0.1:{port}"), format!("localhost:{port}")] {
        assert_eq!(server.get_with("/", &[("Host", &own)]).status, 200, "{own}");
    }
    // Names given with --allow-host are its names too.
    let named = Server::start(&[
        "--listen",
        "0.0.0.0",
        "--allow-host",
        "192.0.2.7",
        "--allow-host",
        "Lab-PC.example",
    ]);
    let port = named.port;
    for host in [
        format!("192.0.2.7:{port}"),
        format!("lab-pc.example:{port}"),
    ] {
        assert_eq!(
            named.get_with("/", &[("Host", &host)]).status,
            200,
            "{host}"
        );
        let origin = format!("http://{host}");
        let answer = named.post_with("/api/render", "{}", &[("Origin", &origin)]);
        assert_eq!(answer.status, 200, "{origin}: {}", answer.text());
    }
    let other = format!("192.0.2.8:{port}");
    assert_eq!(named.get_with("/", &[("Host", &other)]).status, 403);
}

#[test]
fn log_lines_show_control_characters_escaped() {
    // The 404 "no such page: PATH", the Host and Origin 403 texts and any message quoting a
    // request's text were printed raw: an escape sequence reached the terminal.
    let server = Server::start(&[]);
    let answer = server.post("/api/render", "{\"\\u001b[2J\\u0007\": 1}");
    assert_eq!(answer.status, 400);
    let mut stream = server.connect(PATIENCE);
    let request = format!(
        "GET /api/scene HTTP/1.1\r\nHost: evil\u{202e}txt.example:{}\r\nConnection: close\r\n\r\n",
        server.port
    );
    stream.write_all(request.as_bytes()).unwrap();
    assert_ne!(read_status(&mut stream), Some(200));
    let mut stream = server.connect(PATIENCE);
    let request = format!(
        "POST /api/render HTTP/1.1\r\nHost: {}\r\nOrigin: http://\u{202e}evil\r\n\
         Content-Length: 2\r\nConnection: close\r\n\r\n{{}}",
        server.host()
    );
    stream.write_all(request.as_bytes()).unwrap();
    assert_ne!(read_status(&mut stream), Some(200));
    let mut stream = server.connect(PATIENCE);
    let request = format!(
        "GET /no\u{1b}[2Jpage\u{85} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
        server.host()
    );
    stream.write_all(request.as_bytes()).unwrap();
    assert_ne!(read_status(&mut stream), Some(200));
    let log = server.log_when(|l| l.contains("from another origin") && l.contains("evil"));
    assert!(log.contains("unknown key `\\u{1b}[2J\\u{7}`"), "{log}");
    assert!(log.contains("evil\\u{202e}txt.example"), "{log}");
    assert!(log.contains("http://\\u{202e}evil"), "{log}");
    for c in ['\u{1b}', '\u{7}', '\u{202e}', '\u{85}'] {
        assert!(!log.contains(c), "a raw {c:?} in the log:\n{log}");
    }
    assert_serves(&server);
}

#[test]
fn a_sphere_whose_triangle_count_wraps_in_u64_is_refused_with_400() {
    // 2 × 4294901775 × 2147516409 = 2⁶⁴ + 1900334: wrapped, 1.9 M triangles passed the limit of
    // 4 M and the render then failed with a 500.
    let server = Server::start(&[]);
    let body = json!({ "objects": [{ "mesh": { "sphere": {
        "segments": 4_294_901_775u64, "rings": 2_147_516_409u64 } } }] });
    let answer = server.post("/api/render", &body.to_string());
    assert_eq!(answer.status, 400, "{}", answer.text());
    assert!(
        answer.error().contains("explore renders at most 4000000"),
        "{}",
        answer.error()
    );
    assert_serves(&server);
}

/// A shader whose SPIR-V is large: `lines` distinct statements.
fn large_shader(seed: usize, lines: usize) -> String {
    let mut source = String::from(
        "#include \"interface.glsl\"\n\
         layout(location = 0) in vec3 v_position;\n\
         layout(location = 1) in vec3 v_normal;\n\
         layout(location = 0) out vec4 out_color;\n\
         void main() {\n    float x = v_position.x;\n",
    );
    for i in 0..lines {
        source.push_str(&format!(
            "    x = sin(x * {}.0 + {}.5) + cos(x + {}.25);\n",
            seed + i,
            i,
            seed
        ));
    }
    source.push_str("    out_color = vec4(x, v_normal.y, 0.0, 1.0);\n}\n");
    source
}

#[test]
fn compiled_shaders_are_freed_with_a_renderer_process_replaced_after_its_share() {
    // Every distinct /api/compile leaked its module for as long as the renderer process lived
    // (~0.9 MB per 470 KB source), and the process was replaced only after a GPU failure.
    let server = Server::start(&["--shader-memory-mib", "1"]);
    let mut compiled = 0;
    while compiled < 200 && !server.log().contains("compiled shaders hold") {
        let request = json!({ "stage": "frag", "source": large_shader(compiled, 200) });
        let answer = server.post("/api/compile", &request.to_string());
        assert_eq!(answer.status, 200, "{}", answer.text());
        assert_eq!(answer.json()["ok"], true, "{}", answer.text());
        compiled += 1;
    }
    let log = server.log_when(|l| l.contains("compiled shaders hold"));
    assert!(
        log.contains("compiled shaders hold 1.0 MiB")
            || log.contains("compiled shaders hold 1.1 MiB"),
        "the renderer process was replaced once its shaders held 1 MiB ({compiled} compiled):\n{log}"
    );
    // The next requests start a new process and work, with a shader too.
    let request = json!({ "shader": { "frag": large_shader(0, 20) },
                          "image": { "width": 64, "height": 64 } });
    let answer = server.post("/api/render", &request.to_string());
    assert_eq!(answer.status, 200, "{}", answer.text());
    assert_serves(&server);
    server.assert_no_validation_messages();
}

/// A stand-in renderer process that says hello, then dies on its first request the way `how`
/// says (a shell script: what a real one writes and how it ends, without a real crash).
fn dying_renderer(dir: &std::path::Path, how: &str) -> std::path::PathBuf {
    let script = dir.join(format!("renderer-{}.sh", how.len()));
    let text = format!(
        "#!/bin/sh\nread -r options\n\
         printf '%s\\n' '{{\"hello\":{{\"label\":\"fake\",\"device\":\"fake\"}},\"body_len\":0}}'\n\
         read -r request\nlength=${{request##*\"body_len\":}}\n\
         head -c \"${{length%%[!0-9]*}}\" >/dev/null\n{how}\n"
    );
    std::fs::write(&script, text).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    script
}

#[test]
fn a_renderer_process_that_overflowed_its_stack_is_named_so() {
    // The answer blamed "a crash of the driver?" for a compile that overflowed naga's stack.
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "printf '\\nthread '\"'\"'main'\"'\"' has overflowed its stack\\nfatal runtime error: \
             stack overflow\\n' >&2; kill -ABRT $$",
            "the renderer process overflowed its stack while answering POST /api/compile (a shader \
             nested too deeply for the compiler?)",
        ),
        (
            "kill -SEGV $$",
            "the renderer process ended while answering POST /api/compile (it was killed by \
             signal 11 (SIGSEGV",
        ),
        (
            "exit 3",
            "the renderer process ended while answering POST /api/compile (it exited with code 3)",
        ),
    ];
    for (how, says) in cases {
        let options = vkshade::explore::ExploreOptions {
            program: Some(dying_renderer(dir.path(), how)),
            ..Default::default()
        };
        let server = vkshade::explore::Server::start(&options).expect("the stand-in starts");
        let url = server.url();
        std::thread::spawn(move || server.serve());
        let answer = explore_server::agent()
            .post(&format!("{url}api/compile"))
            .send(r#"{"stage": "frag", "source": "void main() {}"}"#)
            .expect("an answer");
        assert_eq!(answer.status().as_u16(), 500);
        let mut answer = answer;
        let body: serde_json::Value =
            serde_json::from_reader(answer.body_mut().as_reader()).unwrap();
        let error = body["error"].as_str().unwrap();
        assert!(error.starts_with(says), "{how}: {error}");
        assert!(error.ends_with("the device was reopened"), "{error}");
        assert!(!error.contains("driver?)"), "{error}");
    }
}

#[test]
fn a_shader_nested_too_deeply_is_a_compile_error_or_a_named_stack_overflow() {
    // 10000 parentheses overflowed naga's parser stack; whether the compiler now has the stack
    // for it or not, the answer says what happened and the next request works.
    let server = Server::start(&[]);
    let depth = 10_000;
    let source = format!(
        "#include \"interface.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
         void main() {{ float x = {}1.0{}; out_color = vec4(x); }}\n",
        "(".repeat(depth),
        ")".repeat(depth)
    );
    let request = json!({ "stage": "frag", "source": source });
    let answer = server.post("/api/compile", &request.to_string());
    let text = answer.text();
    match answer.status {
        200 => assert_eq!(answer.json()["ok"], false, "{text}"),
        500 => assert!(text.contains("overflowed its stack"), "{text}"),
        other => panic!("{other}: {text}"),
    }
    assert!(!text.contains("crash of the driver"), "{text}");
    assert_serves(&server);
}
