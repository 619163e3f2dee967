//! `trainer-cli recipe`, end to end: a shortened recipe (a training run, an ensemble, a
//! distillation) run once straight through and once interrupted by SIGTERM in its training
//! stage and run again, which resumes; both ship the same policy bit for bit. The recipes of
//! the lineup (`recipes/*.toml`) all parse, and each names a policy of the app's manifest.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_trainer-cli");

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyharvest-recipe-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A recipe of the lineup's shape, shortened to seconds.
const SHORT: &str = r#"
policy = "tiny-distilled"
about = "A shortened recipe."
ship = "{runs}/tiny-student/round-1.json"
selected = "round 1 (the test's choice)"

[[stage]]
about = "A tiny training run, checkpointed every 3 episodes"
run = "trainer-cli train --name tiny-a --seed 3 --episodes 45 --epsilon 1 0.1 45 --hidden 32 32 --batch 32 --replay 5000 --learn-start 64 --target-update 50 --stats-samples 2000 --checkpoint-every 3 --validate 15 4 --others 2 4 --quiet"

[[stage]]
run = "trainer-cli ensemble --name tiny-e --out {runs}/tiny-e.json {runs}/tiny-a/policy.json {runs}/tiny-a/policy-best.json"

[[stage]]
run = "trainer-cli distil {runs}/tiny-e.json --name tiny-student --out {runs}/tiny-student/student.json --seed 11 --rounds 2 --missions 8 --epochs 1 --batch 32 --hidden 16 16 --validate 4"
"#;

fn recipe(dir: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args(["recipe", dir.join("r.toml").to_str().unwrap()])
        .args(["--runs", dir.join("runs").to_str().unwrap()])
        .args(["--out", dir.join("shipped.json").to_str().unwrap()]);
    c
}

/// The numbers of a policy file (its network, μ and σ), without its provenance.
fn numbers(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("meta");
    v
}

#[test]
fn an_interrupted_recipe_resumes_and_ships_the_same_policy_bit_for_bit() {
    let (straight, broken) = (temp_dir("straight"), temp_dir("interrupted"));
    for d in [&straight, &broken] {
        std::fs::write(d.join("r.toml"), SHORT).unwrap();
    }

    let out = recipe(&straight).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("every stage done"), "{said}");

    // SIGTERM once the training run has its first checkpoint.
    let child = recipe(&broken)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let checkpoint = broken.join("runs/tiny-a/checkpoint/actor.json");
    let started = Instant::now();
    while !checkpoint.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no checkpoint"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let first = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert!(!first.status.success(), "an interrupted recipe fails");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(!broken.join("shipped.json").exists(), "nothing shipped");

    let again = recipe(&broken).output().unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let log = String::from_utf8_lossy(&again.stdout).to_string()
        + &String::from_utf8_lossy(&again.stderr);
    assert!(log.contains("tiny-a: resuming after episode"), "{log}");

    assert_eq!(
        numbers(&straight.join("runs/tiny-a/policy.json")),
        numbers(&broken.join("runs/tiny-a/policy.json")),
        "the training run resumed to other weights"
    );
    assert_eq!(
        numbers(&straight.join("shipped.json")),
        numbers(&broken.join("shipped.json")),
        "the shipped policies differ"
    );
    let shipped: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(broken.join("shipped.json")).unwrap())
            .unwrap();
    assert_eq!(shipped["name"], "tiny-distilled");
    assert_eq!(shipped["meta"]["selected"], "round 1 (the test's choice)");
    assert!(
        shipped["meta"]["command"]
            .as_str()
            .unwrap()
            .starts_with("trainer-cli distil ")
    );

    // Run a third time: everything is done; the training run is not touched.
    let before = std::fs::read(broken.join("runs/tiny-a/policy.json")).unwrap();
    let third = recipe(&broken).output().unwrap();
    assert!(third.status.success());
    let log = String::from_utf8_lossy(&third.stdout).to_string()
        + &String::from_utf8_lossy(&third.stderr);
    assert!(log.contains("train tiny-a: done, skipped"), "{log}");
    assert_eq!(
        before,
        std::fs::read(broken.join("runs/tiny-a/policy.json")).unwrap()
    );
}

#[test]
fn a_run_folder_holding_another_run_is_refused() {
    let dir = temp_dir("other");
    std::fs::write(dir.join("r.toml"), SHORT).unwrap();
    std::fs::write(
        dir.join("other.toml"),
        SHORT.replace("--seed 3 --episodes 45", "--seed 4 --episodes 45"),
    )
    .unwrap();
    let first = Command::new(BIN)
        .args([
            "recipe",
            dir.join("other.toml").to_str().unwrap(),
            "--dry-run",
        ])
        .args(["--runs", dir.join("runs").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(first.status.success());
    assert!(String::from_utf8_lossy(&first.stdout).contains("stage 1: would run"));
    // Train the first stage of one recipe, then ask the other about the same folder.
    let out = recipe(&dir).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let refused = Command::new(BIN)
        .args(["recipe", dir.join("other.toml").to_str().unwrap()])
        .args(["--runs", dir.join("runs").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("tiny-a holds another run"), "{err}");
}

#[test]
fn every_recipe_of_the_lineup_parses_and_ships_a_policy_of_the_manifest() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("static/policies/index.json")).unwrap(),
    )
    .unwrap();
    for entry in manifest["policies"].as_array().unwrap() {
        let id = entry["id"].as_str().unwrap();
        let path = root.join("recipes").join(format!("{id}.toml"));
        let r = trainer_cli::recipe::Recipe::read(&path)
            .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        assert_eq!(r.policy, id);
        // The stages' commands are the ones the shipped file records: the last stage's
        // command is its network's (train or distil).
        let shipped: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("static/policies").join(format!("{id}.json")))
                .unwrap(),
        )
        .unwrap();
        let recorded = shipped["meta"]["command"].as_str().unwrap();
        // The recorded run may have named its runs folder (`--runs DIR`, where the recipe's
        // `{runs}` was then), or `trainer-cli recipe --runs DIR` may have run it (its paths
        // in DIR, no `--runs` recorded); the recipe's command in that folder is the same run.
        let mut recorded: Vec<String> = shlex::split(recorded).unwrap();
        let folders: Vec<String> = match recorded.iter().position(|w| w == "--runs") {
            Some(i) => {
                let dir = recorded.remove(i + 1);
                recorded.remove(i);
                vec![dir]
            }
            None => {
                let mut dirs = vec!["runs".to_string()];
                for w in &recorded {
                    dirs.extend(Path::new(w).ancestors().skip(1).filter_map(|a| {
                        let a = a.to_str()?;
                        (!a.is_empty()).then(|| a.to_string())
                    }));
                }
                dirs
            }
        };
        let recorded = shlex::try_join(recorded.iter().map(String::as_str)).unwrap();
        let words = |s: &str| -> Vec<String> {
            let mut w: Vec<String> = shlex::split(s)
                .unwrap()
                .into_iter()
                .skip(1)
                .filter(|w| w != "--quiet")
                .collect();
            w.sort();
            w
        };
        let last = |runs: &str| r.command(r.stages.len() - 1, Path::new(runs));
        assert!(
            folders
                .iter()
                .any(|runs| words(&last(runs)) == words(&recorded)),
            "{id}: the recipe's last stage\n{}\nis not the recorded\n{recorded}",
            last(&folders[0])
        );
    }
}

/// Each lineup recipe's first stage, run for its `check.episodes`, repeats the record of
/// what it gave when the policy was shipped (bit for bit on the recorded CPU class; on
/// another, the episodes before the first gradient step). Recipes that share their first stage
/// (the distilled policies share their teacher's training) are run once, and their [check]
/// tables must agree. The checks run two at a time (each is a trainer with an actor and a
/// learner thread, about one core).
#[test]
fn every_lineup_recipe_repeats_the_record_of_its_first_stage() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let mut seen: Vec<(String, String)> = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("recipes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut checks: Vec<PathBuf> = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let r = trainer_cli::recipe::Recipe::parse(&text).unwrap();
        let check = r
            .check
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no [check] table", path.display()));
        let key = r.stages[0].run.clone();
        let table = format!("{} {:?}", check.episodes, check.records);
        if let Some((_, t)) = seen.iter().find(|(k, _)| *k == key) {
            assert_eq!(
                *t,
                table,
                "{}: the same first stage, another check",
                path.display()
            );
            continue;
        }
        seen.push((key, table));
        checks.push(path);
    }
    assert!(seen.len() >= 5, "{} distinct first stages", seen.len());
    for pair in checks.chunks(2) {
        let running: Vec<_> = pair
            .iter()
            .map(|path| {
                let child = Command::new(BIN)
                    .current_dir(root)
                    .args(["recipe", path.to_str().unwrap(), "--check"])
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap();
                (path, child)
            })
            .collect();
        for (path, child) in running {
            let out = child.wait_with_output().unwrap();
            let said = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{}: {said}{}",
                path.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(said.contains("repeat"), "{said}");
            eprintln!("{said}");
        }
    }
}
