//! Helpers shared by the tests that drive the `rosa` binary.
#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary from the crate root (where `config/` is).
pub fn rosa(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rosa"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the rosa binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The JSON a successful run printed.
pub fn json(o: &Output) -> Value {
    assert!(o.status.success(), "rosa failed: {}", stderr(o));
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(o)))
}

/// The rows `rosa bench study --json` printed, without the compute-time row (wall time
/// differs from run to run).
pub fn study_rows(o: &Output) -> Vec<Value> {
    let rows = json(o);
    rows.as_array()
        .expect("bench study prints an array")
        .iter()
        .filter(|r| r["metric"] != "compute_s_per_window")
        .cloned()
        .collect()
}

/// Starts the binary from the crate root with its output captured.
pub fn spawn(args: &[&str]) -> std::process::Child {
    spawn_with_log(args, None)
}

/// [`spawn`] with `RUST_LOG` set to `filter` (to wait for what a node logs).
pub fn spawn_with_log(args: &[&str], filter: Option<&str>) -> std::process::Child {
    let mut command = Command::new(env!("CARGO_BIN_EXE_rosa"));
    if let Some(filter) = filter {
        command.env("RUST_LOG", filter);
    }
    command
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the rosa binary starts")
}

/// A test authority and a certificate for every node (`rosa certs`) in `dir`; returns the
/// directory as `--secure` takes it.
pub fn certificates(dir: &std::path::Path) -> String {
    let out = dir.display().to_string();
    let made = rosa(&["certs", "--out", &out]);
    assert!(made.status.success(), "{}", stderr(&made));
    out
}

/// A loopback port nobody listens on right now.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Runs the binary on input it must refuse (exit code 2) and returns what it said.
pub fn refused(args: &[&str]) -> String {
    let o = rosa(args);
    let said = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?} was not refused: {said}");
    said
}

/// A node started from the binary, killed and reaped when dropped (so a failing assertion
/// leaves no process behind), whose output is read as it comes so that a test can wait for
/// what the node says instead of sleeping.
pub struct Node {
    child: Option<std::process::Child>,
    stdout: Option<std::thread::JoinHandle<Vec<u8>>>,
    stderr: std::sync::Arc<(std::sync::Mutex<(String, bool)>, std::sync::Condvar)>,
}

impl Node {
    pub fn start(args: &[&str]) -> Node {
        Node::start_with_log(args, None)
    }

    /// A node whose log is filtered by `filter` (`RUST_LOG`).
    pub fn start_with_log(args: &[&str], filter: Option<&str>) -> Node {
        use std::io::{BufRead, Read};
        let mut child = spawn_with_log(args, filter);
        let mut out = child.stdout.take().expect("piped stdout");
        let stdout = std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = out.read_to_end(&mut bytes);
            bytes
        });
        let err = child.stderr.take().expect("piped stderr");
        let stderr = std::sync::Arc::new((
            std::sync::Mutex::new((String::new(), false)),
            std::sync::Condvar::new(),
        ));
        let shared = stderr.clone();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(err).lines().map_while(Result::ok) {
                let (text, cv) = &*shared;
                let mut t = text.lock().unwrap();
                t.0.push_str(&line);
                t.0.push('\n');
                cv.notify_all();
            }
            let (text, cv) = &*shared;
            text.lock().unwrap().1 = true;
            cv.notify_all();
        });
        Node {
            child: Some(child),
            stdout: Some(stdout),
            stderr,
        }
    }

    /// Waits until the node has written `needle` on stderr; panics with what it wrote if it
    /// ends or `timeout` passes first.
    pub fn wait_for_stderr(&self, needle: &str, timeout: std::time::Duration) {
        self.wait_for_stderr_times(needle, 1, timeout);
    }

    /// Waits until the node has written `needle` `times` times on stderr.
    pub fn wait_for_stderr_times(&self, needle: &str, times: usize, timeout: std::time::Duration) {
        let (text, cv) = &*self.stderr;
        let deadline = std::time::Instant::now() + timeout;
        let mut t = text.lock().unwrap();
        while t.0.matches(needle).count() < times {
            let now = std::time::Instant::now();
            assert!(
                !t.1 && now < deadline,
                "the node did not say \"{needle}\"; it said: {}",
                t.0
            );
            t = cv.wait_timeout(t, deadline - now).unwrap().0;
        }
    }

    /// Asks the node to stop as Ctrl-C would (SIGINT).
    pub fn interrupt(&self) {
        let pid = self.child.as_ref().expect("running").id().to_string();
        // The shell's own `kill`: no procps needed.
        let sent = std::process::Command::new("sh")
            .args(["-c", &format!("kill -INT {pid}")])
            .status()
            .expect("sh runs");
        assert!(sent.success(), "could not interrupt node {pid}");
    }

    /// Waits for the node to end by itself; its exit status and everything it wrote.
    pub fn wait_with_output(mut self) -> Output {
        let status = self.child.take().unwrap().wait().expect("the node ends");
        let stdout = self.stdout.take().unwrap().join().unwrap();
        let (text, cv) = &*self.stderr;
        let mut t = text.lock().unwrap();
        while !t.1 {
            t = cv.wait(t).unwrap();
        }
        Output {
            status,
            stdout,
            stderr: t.0.clone().into_bytes(),
        }
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// `rosa node recorder` listening on `endpoint` and writing `out` (plus `extra` options),
/// once it says it records.
pub fn recorder_node(endpoint: &str, out: &Path, extra: &[&str]) -> Node {
    let out = out.display().to_string();
    let args = [
        &["node", "recorder", "--listen", endpoint, "--out", &out][..],
        extra,
    ]
    .concat();
    let recorder = Node::start(&args);
    recorder.wait_for_stderr("recording ", std::time::Duration::from_secs(60));
    recorder
}

/// A Python interpreter with `modules` importable: $ROSA_PYTHON, or the venv `.ci/run`
/// makes. Outside CI a missing one skips the test (with a note); in CI it fails.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("ROSA_PYTHON").map(PathBuf::from),
        Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("target/ci-venv/bin/python")),
    ];
    for p in candidates.into_iter().flatten() {
        let ok = Command::new(&p)
            .args(["-c", &format!("import {}", modules.join(", "))])
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            return Some(p);
        }
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must provide Python with {modules:?} (.ci/run installs them into target/ci-venv)"
    );
    eprintln!("skipping: no Python with {modules:?} (run .ci/run or set ROSA_PYTHON)");
    None
}
