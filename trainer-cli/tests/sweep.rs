//! `trainer-cli sweep`, end to end on one machine: a four-task sweep of short training runs is
//! planned, one task is stopped by SIGTERM after a checkpoint (status 75) and the rest run with
//! `--local --parallel 2`, which resumes it; its network is the same, bit for bit, as the same
//! task run straight through in another sweep folder. A finished task run again does nothing;
//! `gather` refuses while a task is missing, naming it, and then writes the table.
#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_trainer-cli");

/// Four tiny training runs: two algorithms, two seeds; checkpoints every 3 episodes (the
/// sweep scripts/slurm-local.sh runs through Slurm too).
const SWEEP: &str = include_str!("../../tests/data/sweep-tiny.toml");

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyharvest-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sweep(args: &[&str]) -> Output {
    Command::new(BIN).arg("sweep").args(args).output().unwrap()
}

fn said(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn plan(file: &Path, dir: &Path) {
    let o = sweep(&[
        "plan",
        file.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", said(&o));
}

/// A network's numbers (its layers, μ and σ), without its provenance.
fn numbers(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("meta");
    v.as_object_mut().unwrap().remove("name");
    v
}

#[test]
fn a_sweep_interrupted_and_resumed_gives_the_networks_of_a_straight_run() {
    let root = temp_dir("root");
    let file = root.join("tiny.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let dir = root.join("sweep");
    plan(&file, &dir);
    let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-3\n"), "{script}");
    // Planning again is harmless; another sweep into the same folder is refused.
    plan(&file, &dir);
    let other = root.join("other.toml");
    std::fs::write(&other, SWEEP.replace("values = [3, 4]", "values = [3, 5]")).unwrap();
    let o = sweep(&[
        "plan",
        other.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && said(&o).contains("holds another sweep"),
        "{}",
        said(&o)
    );

    // Task 1 stopped by SIGTERM once it has a checkpoint: it exits with 75 and says so.
    let run1 = dir.join("runs/d3qn-seed4");
    let child = Command::new(BIN)
        .args(["sweep", "run", dir.to_str().unwrap(), "--task", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !run1.join("checkpoint/actor.json").exists() {
        assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    #[allow(unsafe_code)]
    // SAFETY: kill(2) with the pid of a child this test spawned and has not reaped.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(75), "{err}");
    assert!(
        err.contains("task 1 (d3qn-seed4): interrupted after a checkpoint"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("status/d3qn-seed4")).unwrap(),
        "interrupted\n"
    );
    assert!(!dir.join("done/d3qn-seed4.json").exists());

    // gather refuses while tasks are missing, naming each and why.
    let o = sweep(&["gather", dir.to_str().unwrap()]);
    let text = said(&o);
    assert!(!o.status.success(), "{text}");
    assert!(text.contains("4 of 4 tasks are not finished"), "{text}");
    assert!(text.contains("task 1 (d3qn-seed4): interrupted"), "{text}");
    assert!(text.contains("task 0 (d3qn-seed3): never run"), "{text}");

    // The rest, two at a time; task 1 resumes from its checkpoint.
    let o = sweep(&["run", dir.to_str().unwrap(), "--local", "--parallel", "2"]);
    assert!(o.status.success(), "{}", said(&o));
    let log1 = std::fs::read_to_string(dir.join("logs/task-1.log")).unwrap();
    assert!(log1.contains("resuming after episode"), "{log1}");
    for name in ["d3qn-seed3", "d3qn-seed4", "dqn-seed3", "dqn-seed4"] {
        assert!(
            dir.join("done").join(format!("{name}.json")).exists(),
            "{name}"
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("status").join(name)).unwrap(),
            "done\n"
        );
    }
    // A finished task run again does nothing.
    let o = sweep(&["run", dir.to_str().unwrap(), "--task", "1"]);
    assert!(
        o.status.success() && said(&o).contains("done; nothing to run"),
        "{}",
        said(&o)
    );

    // Task 1 straight through in another folder: the same network, bit for bit.
    let straight = root.join("straight");
    plan(&file, &straight);
    let o = sweep(&["run", straight.to_str().unwrap(), "--task", "1"]);
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(
        numbers(&dir.join("done/d3qn-seed4.json")),
        numbers(&straight.join("done/d3qn-seed4.json")),
        "the interrupted task's network differs from the straight run's"
    );

    // The table: a row per task, per algorithm, and the paired difference.
    let o = sweep(&["gather", dir.to_str().unwrap()]);
    let text = said(&o);
    assert!(o.status.success(), "{text}");
    let md = std::fs::read_to_string(dir.join("results.md")).unwrap();
    for needle in [
        "| d3qn-seed4 | d3qn | 4 |",
        "| dqn | 2 |",
        "| d3qn − dqn | 2 |",
        " +4.1 |",
    ] {
        assert!(md.contains(needle), "{needle:?} not in\n{md}");
    }
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with("task,algo,seed,episodes,sr,"), "{csv}");
    let _ = std::fs::remove_dir_all(&root);
}
