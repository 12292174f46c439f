//! Running the binary and reading what it wrote.

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

/// The repository root (where `scenarios/` lives).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenario(name: &str) -> PathBuf {
    root().join("scenarios").join(format!("{name}.toml"))
}

/// Runs `coati` with `args` in `dir`.
pub fn coati_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coati")).args(args).current_dir(dir).output().expect("the coati binary runs")
}

pub fn coati(args: &[&str]) -> Output {
    coati_in(&root(), args)
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

/// A fresh temporary directory, removed when dropped.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// Writes `text` to `dir/name` and returns the path as a string.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write a test input");
    p.display().to_string()
}

/// A scenario file named `name`: the world from the origin to `max`, robots of radius 1,
/// max speed 1 and max accel 0.5 unless an entry says otherwise, `d_safe`, then `body`
/// (the robots and obstacles).
pub fn scenario_text(name: &str, max: [f64; 2], d_safe: f64, body: &str) -> String {
    format!(
        "name = \"{name}\"\n[world]\nmin = [0.0, 0.0]\nmax = [{:?}, {:?}]\n[robot]\nradius = 1.0\nmax_speed = 1.0\nmax_accel = 0.5\n[safety]\nd_safe = {d_safe:?}\n{body}",
        max[0], max[1]
    )
}

/// A JSON file read back (a report, a plan, a trace).
pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A `coati` process running in the background, its standard error read line by line as
/// it comes, so that a test can wait for the line a command prints once it is at work.
pub struct Running {
    child: Child,
    lines: Receiver<String>,
    stderr: Vec<String>,
    stdout: std::thread::JoinHandle<String>,
}

/// How long a test waits for a line or an exit before it fails.
const PATIENCE: Duration = Duration::from_secs(120);

impl Running {
    pub fn start(dir: &Path, args: &[&str]) -> Running {
        let mut child = Command::new(env!("CARGO_BIN_EXE_coati"))
            .args(args)
            .current_dir(dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the coati binary runs");
        let (tx, lines) = channel();
        let err = child.stderr.take().expect("piped");
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut out = child.stdout.take().expect("piped");
        let stdout = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            s
        });
        Running { child, lines, stderr: Vec::new(), stdout }
    }

    /// Waits for a line of standard error that contains `text`.
    pub fn wait_for(&mut self, text: &str) {
        let deadline = Instant::now() + PATIENCE;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    let found = line.contains(text);
                    self.stderr.push(line);
                    if found {
                        return;
                    }
                }
                Err(_) => panic!("no line with {text:?} on standard error; it said:\n{}", self.stderr.join("\n")),
            }
        }
    }

    /// Sends a signal (`INT`, `TERM`) to the process.
    pub fn signal(&self, name: &str) {
        let ok = Command::new("kill").args([&format!("-{name}"), &self.child.id().to_string()]).status();
        assert!(ok.is_ok_and(|s| s.success()), "kill -{name} failed");
    }

    /// Waits for the process to end: its exit code, standard output and standard error.
    pub fn finish(mut self) -> (i32, String, String) {
        let deadline = Instant::now() + PATIENCE;
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("the process can be waited for") {
                break status;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the process did not end; it said:\n{}", self.stderr.join("\n"));
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        self.stderr.extend(self.lines.iter());
        let stdout = self.stdout.join().unwrap_or_default();
        (status.code().unwrap_or(-1), stdout, self.stderr.join("\n"))
    }
}
