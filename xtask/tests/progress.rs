//! Progress without a terminal: `cargo xtask train` with stderr on a pipe (as in a log file or a Slurm output file)
//! writes progress lines while it runs, an interrupt prints the exact command that resumes it, and that command
//! resumes from the checkpoint rather than from scratch.
//!
//! Synchronisation is by reading the child's stderr line by line (blocking reads), never by sleeping: the budget is
//! far larger than the test lets either process train, and each process is interrupted by the test itself.

mod common;

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, ChildStderr, Command, Stdio};

fn scratch(name: &str) -> PathBuf {
    common::scratch("progress", name)
}

/// The fields of a `train` progress line: (budget done, episodes of this process).
fn parse_line(line: &str) -> Option<(u64, u64)> {
    let rest = line.strip_prefix("progress: ")?;
    let mut parts = rest.split(" | ");
    let _runs = parts.next()?;
    let budget = parts.next()?.strip_suffix(" episodes")?;
    let done: u64 = budget.split_once('/')?.0.parse().ok()?;
    let this = parts.next()?.strip_prefix("this process: ")?;
    let episodes: u64 = this.split_once(" episodes")?.0.parse().ok()?;
    Some((done, episodes))
}

/// Reads stderr until a progress line satisfies `wanted`; every line read is appended to `log`. Gives up after
/// 5,000 lines (minutes at one line per 0.05 s), so that a line format that never matches fails instead of waiting
/// for the million-episode budget.
fn read_until(
    stderr: &mut BufReader<ChildStderr>,
    log: &mut String,
    wanted: impl Fn((u64, u64)) -> bool,
) -> (u64, u64) {
    for _ in 0..5_000 {
        let mut line = String::new();
        let n = stderr.read_line(&mut line).expect("readable stderr");
        assert!(
            n > 0,
            "stderr ended before the expected progress line:\n{log}"
        );
        log.push_str(&line);
        if let Some(fields) = parse_line(line.trim_end())
            && wanted(fields)
        {
            return fields;
        }
    }
    let tail: Vec<&str> = log.lines().rev().take(5).collect();
    panic!("no matching progress line in 5,000 lines; the last ones:\n{tail:#?}");
}

/// Kills the child if the test fails before interrupting it, so no trainer outlives the test.
struct Running(Option<Child>);

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(child) = &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Sends SIGINT to the child (through kill(1): the tests use no unsafe code), appends the rest of its stderr to
/// `log` and returns its exit code.
fn interrupt(
    mut running: Running,
    mut stderr: BufReader<ChildStderr>,
    log: &mut String,
) -> Option<i32> {
    let mut child = running.0.take().expect("a running child");
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).expect("readable stderr");
    log.push_str(&rest);
    child.wait().expect("child ends").code()
}

fn spawn(command: &mut Command) -> (Running, BufReader<ChildStderr>) {
    let mut child = command
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .stdin(Stdio::null())
        .spawn()
        .expect("xtask starts");
    let stderr = BufReader::new(child.stderr.take().expect("piped stderr"));
    (Running(Some(child)), stderr)
}

/// The command printed after "resume with (in DIR):", and DIR.
fn resume_command(log: &str) -> (PathBuf, String) {
    let mut lines = log.lines();
    while let Some(line) = lines.next() {
        if let Some(dir) = line
            .strip_prefix("resume with (in ")
            .and_then(|l| l.strip_suffix("):"))
        {
            let command = lines.next().expect("a command line").trim().to_owned();
            return (PathBuf::from(dir), command);
        }
    }
    panic!("no resume command in:\n{log}");
}

#[test]
fn train_without_a_terminal_logs_progress_and_resumes_from_the_printed_command() {
    let out = scratch("train");
    let run_dir = out.join("run");
    let mut command = Command::new(env!("CARGO_BIN_EXE_xtask"));
    command
        .args(["train", "--task", "pendulum", "--algo", "ppo-clip"])
        .args(["--profile", "paper", "--episodes", "1000000"])
        .args([
            "--set",
            "run.checkpoint_every=5",
            "--progress-every",
            "0.05",
        ])
        .arg("--out")
        .arg(&run_dir)
        // Not started by cargo: the resume hint names this binary, as inside a Slurm job.
        .env_remove("CARGO")
        .env_remove("XTASK_RESUME_HINT");
    let (child, mut stderr) = spawn(&mut command);
    let mut log = String::new();
    // A line past the second checkpoint (updates = episodes under `paper`), while the process still runs.
    let (done, this) = read_until(&mut stderr, &mut log, |(done, _)| done >= 10);
    assert_eq!(done, this, "a fresh run restores nothing:\n{log}");
    let mut child = child;
    assert!(
        child
            .0
            .as_mut()
            .expect("a running child")
            .try_wait()
            .expect("status")
            .is_none(),
        "the process ended before its progress line was read:\n{log}"
    );
    let code = interrupt(child, stderr, &mut log);
    assert_eq!(code, Some(130), "SIGINT exits with 128 + 2:\n{log}");
    assert!(log.contains("interrupted by SIGINT"), "{log}");
    assert!(run_dir.join("checkpoint.bin").is_file());
    assert!(!run_dir.join("eval.json").exists());

    let (cwd, resume) = resume_command(&log);
    assert_eq!(cwd, std::env::current_dir().expect("cwd"));
    assert!(
        resume.starts_with(&format!(
            "{} train --task pendulum",
            env!("CARGO_BIN_EXE_xtask")
        )),
        "{resume}"
    );
    // The printed command, run by a shell as a person would paste it, resumes from the checkpoint: its first line
    // with work of its own shows more episodes done than it trained itself.
    let mut again = Command::new("sh");
    again
        .args(["-c", &format!("exec {resume}")])
        .current_dir(&cwd)
        .env_remove("CARGO");
    let (child, mut stderr) = spawn(&mut again);
    let mut log = String::new();
    let (done, this) = read_until(&mut stderr, &mut log, |(_, this)| this > 0);
    assert!(
        done >= this + 5,
        "resumed from scratch: {done} episodes done, {this} by this process:\n{log}"
    );
    let code = interrupt(child, stderr, &mut log);
    assert_eq!(code, Some(130), "{log}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn progress_lines_parse() {
    assert_eq!(
        parse_line(
            "progress: runs 0/1 done, 1 running | 812/1000000 episodes | this process: 800 episodes, 12000 \
             steps/s, 100.0 episodes/s | elapsed 8s | eta 2h46m"
        ),
        Some((812, 800))
    );
    assert_eq!(parse_line("something else"), None);
}
