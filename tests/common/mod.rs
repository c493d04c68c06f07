//! Helpers shared by the tests that drive the `rosa` binary.
#![allow(dead_code)]

use serde_json::Value;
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
    Command::new(env!("CARGO_BIN_EXE_rosa"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the rosa binary starts")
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
