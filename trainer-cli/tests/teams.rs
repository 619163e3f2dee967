//! Teams of harvesting UAVs from the command line (SPEC.md, "Teams"): generate, simulate and
//! evaluate a team's missions, and `train`, which flies one UAV, refuses `--team` by name.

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

fn refused(args: &[&str], says: &str) {
    let out = cli(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} was accepted");
    assert!(err.contains(says), "{args:?}: {err}");
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

#[test]
fn a_team_is_generated_simulated_and_evaluated_and_a_batch_agrees_with_its_random_draw() {
    let dir = std::env::temp_dir().join(format!("skyharvest-teams-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // One team mission: `uavs`, three members.
    let one = dir.join("team.json");
    std::fs::write(
        &one,
        ok(&["scenario", "--random", "--team", "3", "--seed", "4"]),
    )
    .unwrap();
    let s = json(&std::fs::read_to_string(&one).unwrap());
    assert_eq!(s["uavs"].as_array().unwrap().len(), 3);
    assert!(s.get("uav").is_none());
    let t = json(&ok(&[
        "simulate",
        "--scenario",
        one.to_str().unwrap(),
        "--policy",
        "planner",
    ]));
    assert_eq!(t["members"].as_array().unwrap().len(), 3);
    let steps = t["steps"].as_array().unwrap();
    assert!(
        steps
            .iter()
            .all(|r| r["uavs"].as_array().unwrap().len() == 3)
    );
    let shares: f64 = t["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["collected"].as_f64().unwrap())
        .sum();
    assert!((shares - t["outcome"]["collected"].as_f64().unwrap()).abs() < 1e-9);

    // 40 random team missions of 2-3 members, and the same missions as a batch.
    let batch = dir.join("teams.jsonl");
    let lines = ok(&[
        "scenario", "--random", "--team", "2", "3", "--seed", "9", "--count", "40",
    ]);
    std::fs::write(&batch, lines).unwrap();
    let policy = ["--policy", "straight", "--shield"];
    let mut random = vec![
        "eval", "--random", "40", "--team", "2", "3", "--seed", "9", "--json",
    ];
    random.extend(policy);
    let r = json(&ok(&random));
    let mut batched = vec!["eval", "--batch", batch.to_str().unwrap(), "--json"];
    batched.extend(policy);
    let b = json(&ok(&batched));
    for field in [
        "sr",
        "dr",
        "cr",
        "cr_mate",
        "cr_other",
        "mission_time_s",
        "mean_team_size",
    ] {
        assert_eq!(
            r[field], b[field],
            "{field}: a batch of the same missions differs"
        );
    }
    let k = r["mean_team_size"].as_f64().unwrap();
    assert!(k > 2.0 && k < 3.0, "{k}");
    let share: f64 = r["member_share"]
        .as_array()
        .unwrap()
        .iter()
        .take(2)
        .map(|s| s.as_f64().unwrap())
        .sum();
    assert!(share > 0.5 && share <= 1.0 + 1e-9, "{share}");
    // CR is any collision: at least each kind's.
    let cr = r["cr"].as_f64().unwrap();
    assert!(cr >= r["cr_mate"].as_f64().unwrap() && cr >= r["cr_other"].as_f64().unwrap());

    // One UAV's report has the paper's fields alone.
    let single = json(&ok(&[
        "eval", "--random", "20", "--policy", "straight", "--json",
    ]));
    assert!(single.get("cr_mate").is_none() && single.get("team").is_none());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_teams_and_commands_that_fly_one_uav_refuse_team_by_name() {
    refused(
        &["scenario", "--random", "--team", "9"],
        "--team: need 1 <= K <= MAX <= 8",
    );
    refused(
        &[
            "eval", "--random", "5", "--team", "3", "2", "--policy", "straight",
        ],
        "--team: need 1 <= K <= MAX",
    );
    refused(
        &["train", "--name", "x", "--episodes", "1", "--team", "2"],
        "--team: `train` flies one harvesting UAV",
    );
}
