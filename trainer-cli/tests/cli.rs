//! The command line, end to end: generate, check, simulate, evaluate, and bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trainer-cli"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = cli(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `trainer-cli eval ARGS --json`, parsed.
fn eval_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    all.push("--json");
    serde_json::from_str(&ok(&all)).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyharvest-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn generate_check_simulate_and_evaluate() {
    let dir = temp_dir("flow");
    let scenario = dir.join("s.json");
    let text = ok(&["scenario", "--random", "--seed", "7"]);
    std::fs::write(&scenario, &text).unwrap();
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(s["version"], 1);
    // The same seed gives the same scenario.
    assert_eq!(ok(&["scenario", "--random", "--seed", "7"]), text);

    let checked = ok(&["scenario", "--check", scenario.to_str().unwrap()]);
    assert!(checked.contains("ok (1 scenario)"), "{checked}");

    let traj_path = dir.join("traj.json");
    ok(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--policy",
        "waypoints",
        "--out",
        traj_path.to_str().unwrap(),
    ]);
    let traj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&traj_path).unwrap()).unwrap();
    assert_eq!(traj["policy"], "waypoints");
    assert_eq!(traj["scenario"], s);
    let steps = traj["steps"].as_array().unwrap();
    assert!(steps.len() > 5);
    assert!(steps[0]["action"].is_null());
    assert!(traj["outcome"]["total"].as_f64().unwrap() > 0.0);

    // A batch: one trajectory (or outcome) per line, in order.
    let batch = dir.join("b.jsonl");
    std::fs::write(
        &batch,
        ok(&["scenario", "--random", "--seed", "3", "--count", "4"]),
    )
    .unwrap();
    let lines = ok(&[
        "simulate",
        "--batch",
        batch.to_str().unwrap(),
        "--policy",
        "straight",
    ]);
    assert_eq!(lines.lines().count(), 4);
    let outcomes = ok(&[
        "simulate",
        "--batch",
        batch.to_str().unwrap(),
        "--policy",
        "straight",
        "--outcomes",
    ]);
    let first: serde_json::Value = serde_json::from_str(outcomes.lines().next().unwrap()).unwrap();
    assert!(first["arrived"].is_boolean());
    let batch_eval = eval_json(&["--policy", "straight", "--batch", batch.to_str().unwrap()]);
    assert_eq!(batch_eval["episodes"], 4);

    let report = eval_json(&["--policy", "straight", "--random", "200", "--seed", "1"]);
    assert_eq!(report["episodes"], 200);
    let sr = report["sr"].as_f64().unwrap();
    let cr = report["cr"].as_f64().unwrap();
    // In the calibrated world the other UAVs avoid a straight line (0.4 % of missions collide
    // at J in [2, 10]); in the worst-case preset they graze it (about 35 %).
    assert!(cr < 0.03, "CR {cr}");
    assert!(sr > 0.95, "SR {sr}");
    let worst = eval_json(&[
        "--policy",
        "straight",
        "--random",
        "200",
        "--seed",
        "1",
        "--others-preset",
        "non-cooperative",
    ]);
    let cr_worst = worst["cr"].as_f64().unwrap();
    assert!(
        cr_worst > 0.2 && cr_worst < 0.5,
        "non-cooperative CR {cr_worst}"
    );
    // The planner (beyond the paper) flies every mission of the paper's randomisation.
    let planner = eval_json(&["--policy", "planner", "--random", "100", "--seed", "1"]);
    assert!(
        planner["sr"].as_f64().unwrap() > 0.95 && planner["dr"].as_f64().unwrap() > 0.98,
        "{planner}"
    );
    assert_eq!(planner["policy"], "planner");
    // Thread count does not change the result.
    let one = eval_json(&[
        "--policy",
        "straight",
        "--random",
        "200",
        "--seed",
        "1",
        "--threads",
        "1",
    ]);
    assert_eq!(one["sr"], report["sr"]);
    assert_eq!(one["mission_time_s"], report["mission_time_s"]);
}

#[test]
fn bad_input_gets_a_clear_error_naming_the_field() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [{"position": [1, 1], "data": -2}]}"#).unwrap();
    let out = cli(&[
        "simulate",
        "--scenario",
        bad.to_str().unwrap(),
        "--policy",
        "straight",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nodes[0].data: must be > 0, got -2"), "{err}");
    // The message alone, even where developers set RUST_BACKTRACE.
    let traced = std::process::Command::new(env!("CARGO_BIN_EXE_trainer-cli"))
        .args([
            "simulate",
            "--scenario",
            bad.to_str().unwrap(),
            "--policy",
            "straight",
        ])
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&traced.stderr);
    assert!(
        !traced.status.success() && err.contains("nodes[0].data"),
        "{err}"
    );
    assert!(
        !err.contains("backtrace") && err.lines().count() <= 3,
        "{err}"
    );

    let batch = dir.join("bad.jsonl");
    std::fs::write(&batch, "{\"version\": 1, \"uav\": {\"start\": [5, 5], \"destination\": [95, 95]}, \"nodes\": []}\n{\"version\": 1, \"nodes\": []}\n").unwrap();
    let out = cli(&[
        "eval",
        "--policy",
        "straight",
        "--batch",
        batch.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("line 2") && err.contains("missing field `uav`"),
        "{err}"
    );

    let out = cli(&[
        "eval", "--policy", "straight", "--random", "10", "--nodes", "9", "3",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--nodes: MIN 9 is above MAX 3"));

    let out = cli(&["scenario", "--check", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("nodes[0].data"));

    let out = cli(&[
        "eval",
        "--policy",
        "straight",
        "--random",
        "10",
        "--others-preset",
        "polite",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--others-preset") && err.contains("calibrated or non-cooperative"),
        "{err}"
    );

    let out = cli(&[
        "eval",
        "--policy",
        "waypoints",
        "--shield",
        "--random",
        "10",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot fly behind the shield"));
}

#[test]
fn an_env_config_overrides_defaults() {
    let dir = temp_dir("config");
    let cfg = dir.join("env.json");
    // Blind other UAVs and no perturbation: only those two fields change.
    std::fs::write(&cfg, r#"{"others": {"sense_typical": false}}"#).unwrap();
    let out = eval_json(&[
        "--policy",
        "straight",
        "--random",
        "100",
        "--config",
        cfg.to_str().unwrap(),
    ]);
    assert_eq!(out["episodes"], 100);
    std::fs::write(&cfg, r#"{"others": {"sense_typicl": false}}"#).unwrap();
    let bad = cli(&[
        "eval",
        "--policy",
        "straight",
        "--random",
        "10",
        "--config",
        cfg.to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sense_typicl"));
}

#[test]
fn the_shipped_paper_figure_scenarios_are_what_the_command_writes() {
    let dir = temp_dir("paper-figures");
    ok(&["scenario", "--paper-figures", dir.to_str().unwrap()]);
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../static/scenarios");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names.len(),
        14,
        "11 missions of the paper's figures, 2 team missions and the index: {names:?}"
    );
    for name in &names {
        let fresh = std::fs::read_to_string(dir.join(name)).unwrap();
        let committed = std::fs::read_to_string(shipped.join(name))
            .unwrap_or_else(|e| panic!("static/scenarios/{name}: {e}"));
        assert_eq!(
            fresh, committed,
            "static/scenarios/{name} is stale: run `trainer-cli scenario --paper-figures static/scenarios`"
        );
    }
    // The CLI flies them like any scenario file.
    let fig8 = shipped.join("fig8-j20.json");
    let out = ok(&[
        "simulate",
        "--scenario",
        fig8.to_str().unwrap(),
        "--policy",
        "planner",
    ]);
    let t: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(t["scenario"]["others"].as_array().unwrap().len(), 20);
}

#[test]
fn an_ensemble_of_policy_files_flies_and_a_mismatch_is_refused_by_field() {
    let dir = temp_dir("ensemble");
    let policies = concat!(env!("CARGO_MANIFEST_DIR"), "/../static/policies");
    let kept = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/training");
    let (a, b) = (
        format!("{kept}/d3qn-s1/policy.json"),
        format!("{policies}/d3qn-s1-long.json"),
    );
    let out = dir.join("pair.json");
    let said = ok(&[
        "ensemble",
        "--name",
        "pair",
        "--out",
        out.to_str().unwrap(),
        &a,
        &b,
    ]);
    assert!(said.contains("2 members"), "{said}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(file["name"], "pair");
    assert!(
        file["meta"]["command"]
            .as_str()
            .unwrap()
            .contains("ensemble")
    );
    assert!(
        file["meta"]["member.1"]
            .as_str()
            .unwrap()
            .starts_with("d3qn-s1-long")
    );
    let report = eval_json(&[
        "--policy",
        "d3qn",
        "--weights",
        out.to_str().unwrap(),
        "--random",
        "20",
        "--seed",
        "2",
    ]);
    assert_eq!(report["episodes"], 20);

    // d3qn-s1-guarded-long sees the guarded observation (139 floats), d3qn-s1 the paper's.
    let guarded = format!("{kept}/d3qn-s1-guarded-long/policy.json");
    let refused = cli(&[
        "ensemble",
        "--name",
        "mixed",
        "--out",
        dir.join("mixed.json").to_str().unwrap(),
        &a,
        &guarded,
    ]);
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("members[1].env"), "{err}");
    assert!(!dir.join("mixed.json").exists(), "nothing written on error");
}

#[test]
fn a_distilled_student_is_written_flies_and_bad_settings_are_refused_by_field() {
    let dir = temp_dir("distil");
    let teacher = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/training/d3qn-s1/policy.json"
    );
    let out = dir.join("student.json");
    let runs = dir.join("runs");
    let small = [
        "--rounds",
        "2",
        "--missions",
        "8",
        "--epochs",
        "1",
        "--batch",
        "32",
        "--hidden",
        "16",
        "16",
        "--validate",
        "4",
    ];
    let mut args = vec![
        "distil",
        teacher,
        "--name",
        "tiny",
        "--out",
        out.to_str().unwrap(),
        "--runs",
        runs.to_str().unwrap(),
    ];
    args.extend_from_slice(&small);
    let said = ok(&args);
    assert!(said.contains("round 1 (student)"), "{said}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(file["name"], "tiny");
    assert!(file["meta"]["command"].as_str().unwrap().contains("distil"));
    assert!(runs.join("tiny/round-0.json").exists() && runs.join("tiny/round-1.json").exists());
    let csv = std::fs::read_to_string(runs.join("tiny/distil.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.lines().next().unwrap().starts_with("round,driver,"));
    let report = eval_json(&[
        "--policy",
        "d3qn",
        "--weights",
        out.to_str().unwrap(),
        "--random",
        "10",
        "--seed",
        "2",
    ]);
    assert_eq!(report["episodes"], 10);

    // A share of random actions above 1: refused, naming the setting, nothing written.
    let bad = dir.join("bad.json");
    let mut args = vec![
        "distil",
        teacher,
        "--name",
        "bad",
        "--out",
        bad.to_str().unwrap(),
        "--runs",
        runs.to_str().unwrap(),
        "--epsilon",
        "1.5",
    ];
    args.extend_from_slice(&small);
    let refused = cli(&args);
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("epsilon"), "{err}");
    assert!(!bad.exists(), "nothing written on error");
    // A teacher that is not a policy file.
    let refused = cli(&[
        "distil",
        "Cargo.toml",
        "--name",
        "x",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not a valid policy file"));
}
