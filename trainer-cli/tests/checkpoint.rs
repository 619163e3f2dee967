//! Training survives a full disk and a damaged checkpoint: a checkpoint that cannot be written
//! (the disk fills, simulated by a file-size limit, under which every write past it fails as a
//! full disk's does) leaves the previous one intact, the run says so, and `--resume` from it
//! ends with the policy of a run never stopped, bit for bit; a checkpoint with a truncated file
//! is refused on `--resume`, naming the file.

#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_trainer-cli");

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "skyharvest-checkpoint-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A tiny run of `episodes` episodes, checkpointed every 3, in `runs` (a bash line: the
/// limit on file size, if any, and the command).
fn train(runs: &Path, episodes: u64, resume: bool, limit_kib: Option<u64>) -> Output {
    let mut line = String::new();
    if let Some(kib) = limit_kib {
        // A write past the limit fails with EFBIG, as one on a full disk fails with ENOSPC
        // (SIGXFSZ ignored, so that the write returns the error instead of killing the run).
        line.push_str(&format!("trap '' XFSZ; ulimit -f {kib}; "));
    }
    line.push_str(&format!(
        "exec {BIN} train --name tiny --seed 5 --episodes {episodes} --epsilon 1 0.1 9 --hidden 16 16 --batch 16 --replay 4000 --learn-start 32 --target-update 20 --stats-samples 500 --checkpoint-every 3 --others 2 4 --quiet --runs {}{}",
        runs.display(),
        if resume { " --resume" } else { "" }
    ));
    Command::new("bash").args(["-c", &line]).output().unwrap()
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The numbers of a policy file (its network, μ and σ), without its provenance.
fn numbers(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("meta");
    v
}

/// The episode a checkpoint folder was written after.
fn episodes_of(checkpoint: &Path) -> u64 {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(checkpoint.join("actor.json")).unwrap())
            .unwrap();
    v["next_episode"].as_u64().unwrap()
}

fn largest_file(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .max()
        .unwrap()
}

#[test]
fn a_checkpoint_that_cannot_be_written_keeps_the_previous_one_and_the_run_resumes_bit_for_bit() {
    // The run never stopped.
    let straight = temp_dir("straight");
    let out = train(&straight, 9, false, None);
    assert!(out.status.success(), "{}", text(&out));

    // The checkpoint after episode 3 fits under the limit; the one after episode 6 holds more
    // of the replay memory and does not.
    let probe = temp_dir("probe");
    let out = train(&probe, 3, false, None);
    assert!(out.status.success(), "{}", text(&out));
    let fits = largest_file(&probe.join("tiny/checkpoint"));
    let limit_kib = fits.div_ceil(1024);

    let full = temp_dir("full");
    let out = train(&full, 9, false, Some(limit_kib));
    let said = text(&out);
    assert!(
        !out.status.success(),
        "the write past the limit must fail: {said}"
    );
    assert!(
        said.contains("the checkpoint after episode 6 could not be written")
            && said.contains("the previous checkpoint (after episode 3) is intact"),
        "{said}"
    );
    assert!(!said.contains("panicked"), "{said}");
    let run = full.join("tiny");
    assert_eq!(
        episodes_of(&run.join("checkpoint")),
        3,
        "the previous checkpoint is kept"
    );
    assert!(
        !run.join("checkpoint.new").exists(),
        "the failed checkpoint's files are removed"
    );
    let policy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("policy.json")).unwrap())
            .expect("policy.json is whole (written through a rename)");
    assert_eq!(policy["meta"]["episodes"], "3");

    // Space again: the run resumes from episode 3 and ends where the straight run ended.
    let out = train(&full, 9, true, None);
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(
        numbers(&run.join("policy.json")),
        numbers(&straight.join("tiny/policy.json")),
        "resumed after the failed checkpoint, the run makes the same policy bit for bit"
    );
    for d in [straight, probe, full] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_truncated_checkpoint_is_refused_on_resume_naming_the_file() {
    let base = temp_dir("base");
    let out = train(&base, 3, false, None);
    assert!(out.status.success(), "{}", text(&out));
    for file in ["actor.json", "replay.bin", "model.bpk", "optim.bpk"] {
        let dir = temp_dir(&format!("cut-{file}"));
        let copy = Command::new("cp")
            .args([
                "-r",
                base.join("tiny").to_str().unwrap(),
                dir.to_str().unwrap(),
            ])
            .status()
            .unwrap();
        assert!(copy.success());
        let path = dir.join("tiny/checkpoint").join(file);
        let len = std::fs::metadata(&path).unwrap().len();
        let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.set_len(len / 2).unwrap();
        drop(f);
        let out = train(&dir, 6, true, None);
        let said = text(&out);
        assert!(!out.status.success(), "{file}: {said}");
        assert!(
            said.contains(&format!("{} is truncated or corrupt", path.display())),
            "{file}: {said}"
        );
        assert!(!said.contains("panicked"), "{file}: {said}");
        let _ = std::fs::remove_dir_all(dir);
    }
    let _ = std::fs::remove_dir_all(base);
}
