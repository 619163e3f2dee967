//! `trainer-cli sweep`, end to end on one machine: a four-task sweep of short training runs is
//! planned, one task is stopped by SIGTERM after a checkpoint (status 75) and the rest run with
//! `--local --parallel 2`, which resumes it; its network is the same, bit for bit, as the same
//! task run straight through in another sweep folder. A finished task run again does nothing;
//! `gather` refuses while a task is missing, naming it, and then writes the table. `--only`
//! runs the named tasks; `gather --kept` flies a kept network for a task not run.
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
    let dir = root.join("sweep");
    // Where "the project keeps" each task's network: the first sweep's finished ones.
    let network_line = "network = \"{runs}/{task}/policy.json\"\n";
    assert!(SWEEP.contains(network_line));
    let with_kept = SWEEP.replace(
        network_line,
        &format!(
            "{network_line}kept = [\"{}/done/{{task}}.json\"]\n",
            dir.display()
        ),
    );
    std::fs::write(&file, &with_kept).unwrap();
    plan(&file, &dir);
    let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-3\n"), "{script}");
    // Planning again is harmless; another sweep into the same folder is refused.
    plan(&file, &dir);
    let other = root.join("other.toml");
    std::fs::write(
        &other,
        with_kept.replace("values = [3, 4]", "values = [3, 5]"),
    )
    .unwrap();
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

    // --only runs the named tasks and refuses a name the sweep lacks.
    let o = sweep(&[
        "run",
        straight.to_str().unwrap(),
        "--local",
        "--only",
        "dqn-seed9",
    ]);
    assert!(
        !o.status.success() && said(&o).contains("no task `dqn-seed9`"),
        "{}",
        said(&o)
    );
    let o = sweep(&[
        "run",
        straight.to_str().unwrap(),
        "--local",
        "--only",
        "dqn-seed3",
    ]);
    assert!(o.status.success(), "{}", said(&o));
    assert!(straight.join("done/dqn-seed3.json").exists());
    assert!(!straight.join("done/d3qn-seed3.json").exists());

    // Two of the four tasks are done here; gather refuses, and says that --kept would fly the
    // kept networks; with --kept it flies them, and the table's figures are the first sweep's.
    let o = sweep(&["gather", straight.to_str().unwrap()]);
    let text = said(&o);
    assert!(
        !o.status.success() && text.contains("2 of 4 tasks") && text.contains("--kept would fly"),
        "{text}"
    );
    let o = sweep(&["gather", straight.to_str().unwrap(), "--kept"]);
    assert!(o.status.success(), "{}", said(&o));
    let kept_csv = std::fs::read_to_string(straight.join("results.csv")).unwrap();
    let figures = |csv: &str| -> Vec<String> {
        csv.lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(figures(&kept_csv), figures(&csv));
    let network = |csv: &str, task: &str| -> String {
        let line = csv
            .lines()
            .find(|l| l.starts_with(&format!("{task},")))
            .unwrap();
        line.rsplit_once(',').unwrap().1.to_string()
    };
    assert!(network(&kept_csv, "d3qn-seed3").ends_with("sweep/done/d3qn-seed3.json"));
    assert!(network(&kept_csv, "d3qn-seed4").ends_with("straight/done/d3qn-seed4.json"));
    let _ = std::fs::remove_dir_all(&root);
}

/// The project's own sweeps (`sweeps/*.toml`) list their tasks; the lineup's is the app's
/// manifest; the networks that `gather --kept` flies for the lineup and Table VI are all kept;
/// and a training run named in two places (a recipe's stage and a sweep's task) has one command.
#[test]
fn the_projects_sweeps_expand_and_agree_with_the_lineup_and_the_recipes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("sweeps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut commands: std::collections::BTreeMap<String, (String, String)> = Default::default();
    let mut lineup = Vec::new();
    for file in &files {
        let stem = file.file_stem().unwrap().to_str().unwrap().to_string();
        let o = Command::new(BIN)
            .current_dir(root)
            .args(["sweep", "tasks", file.to_str().unwrap(), "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{stem}: {}", said(&o));
        let tasks: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
        assert!(!tasks.is_empty(), "{stem}");
        for t in &tasks {
            let name = t["name"].as_str().unwrap();
            if ["lineup", "table-vi", "table-vi-dqfd"].contains(&stem.as_str()) {
                let kept: Vec<&str> = t["kept"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|k| k.as_str().unwrap())
                    .collect();
                assert!(
                    kept.iter().any(|k| root.join(k).is_file()),
                    "{stem}: task {name} has no kept network among {kept:?}"
                );
            }
            if stem == "lineup" {
                lineup.push(name.to_string());
            }
            for stage in t["stages"].as_array().unwrap() {
                let words = shlex::split(stage.as_str().unwrap()).unwrap();
                let words: Vec<&str> = words
                    .iter()
                    .map(String::as_str)
                    .filter(|w| *w != "--quiet" && *w != "trainer-cli")
                    .collect();
                if words.first() != Some(&"train") {
                    continue;
                }
                let at = words.iter().position(|w| *w == "--name").unwrap();
                let run = words[at + 1].to_string();
                let command = words.join(" ");
                let here = format!("{stem}: {name}");
                if let Some((there, other)) = commands.get(&run) {
                    assert_eq!(
                        &command, other,
                        "run {run} has two commands: in {here} and in {there}"
                    );
                } else {
                    commands.insert(run, (here, command));
                }
            }
        }
    }
    let index: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("static/policies/index.json")).unwrap(),
    )
    .unwrap();
    let ids: Vec<String> = index["policies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(lineup, ids, "sweeps/lineup.toml is not the app's lineup");
    // Every Table VI run and the teacher's members have their command in one place.
    for run in [
        "d3qn-s1-long",
        "dqn-s1-long-seed9",
        "d3qn-s1-guarded-dqfd-decay-long-seed4",
    ] {
        assert!(commands.contains_key(run), "{run}");
    }
}
