use super::*;

const TINY: &str = r#"
name = "tiny"
about = "two algorithms, two seeds"

[[vary]]
name = "algo"
values = ["d3qn", "dqn"]

[[vary]]
name = "seed"
values = [1, 2]

[task]
name = "{algo}-seed{seed}"
stages = ["trainer-cli train --name {task} --algo {algo} --seed {seed} --episodes 6 --hidden 8 8"]
network = "{runs}/{task}/policy.json"

[slurm]
cpus = 1
time = "00:10:00"

[gather]
eval = "--random 10 --seed 2"
group = "algo"
pair = "seed"
compare = [["d3qn", "dqn"]]
paper = { d3qn = 94.1, dqn = 90.0 }
"#;

#[test]
fn a_sweep_expands_to_every_combination_the_first_list_slowest() {
    let s = Sweep::parse(TINY).unwrap();
    let tasks = s.tasks().unwrap();
    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        names,
        ["d3qn-seed1", "d3qn-seed2", "dqn-seed1", "dqn-seed2"]
    );
    assert_eq!(tasks[2].index, 2);
    assert_eq!(tasks[2].vars["algo"], "dqn");
    assert_eq!(tasks[2].vars["seed"], "1");
    assert_eq!(
        tasks[3].stages[0],
        "trainer-cli train --name dqn-seed2 --algo dqn --seed 2 --episodes 6 --hidden 8 8"
    );
    // {runs} stays for the runs folder, the task's recipe ships the network.
    assert_eq!(tasks[3].network, "{runs}/dqn-seed2/policy.json");
    let r = tasks[3].recipe();
    assert_eq!(r.policy, "dqn-seed2");
    assert_eq!(
        r.ship_path(Path::new("/x/runs")),
        Path::new("/x/runs/dqn-seed2/policy.json")
    );
    assert_eq!(s.slurm.cpus, 1);
    assert_eq!(s.slurm.mem, "8G", "the default");
}

#[test]
fn a_bad_sweep_is_refused_naming_the_field() {
    let refused = |from: &str, to: &str| {
        let text = TINY.replacen(from, to, 1);
        assert_ne!(text, TINY, "the edit {from:?} applies");
        format!("{:#}", Sweep::parse(&text).unwrap_err())
    };
    let e = refused("{algo}-seed{seed}", "{algo}-{sed}");
    assert!(
        e.contains("task.name") && e.contains("{sed}") && e.contains("algo, seed"),
        "{e}"
    );
    let e = refused("{algo}-seed{seed}", "{algo}");
    assert!(e.contains("names two tasks"), "{e}");
    let e = refused("{algo}-seed{seed}", "{algo}/{seed}");
    assert!(e.contains("plain folder name"), "{e}");
    let e = refused("--episodes 6", "--episodes six");
    assert!(
        e.contains("task 0 (d3qn-seed1)") && e.contains("six"),
        "{e}"
    );
    let e = refused(
        "trainer-cli train --name {task} --algo {algo} --seed {seed} --episodes 6 --hidden 8 8",
        "trainer-cli tables --episodes 5",
    );
    assert!(e.contains("`train`, `ensemble` or `distil`"), "{e}");
    let e = refused("group = \"algo\"", "group = \"lr\"");
    assert!(e.contains("gather.group") && e.contains("lr"), "{e}");
    let e = refused("[[\"d3qn\", \"dqn\"]]", "[[\"d3qn\", \"ddqn\"]]");
    assert!(e.contains("gather.compare[0]") && e.contains("ddqn"), "{e}");
    let e = refused("values = [1, 2]", "values = [1.5]");
    assert!(
        e.contains("vary[1].values[0]") && e.contains("a string or an integer"),
        "{e}"
    );
    let e = refused("name = \"seed\"", "name = \"task\"");
    assert!(
        e.contains("vary[1]") && e.contains("`task` is taken"),
        "{e}"
    );
    let e = refused("name = \"seed\"", "name = \"algo\"");
    assert!(e.contains("varied twice"), "{e}");
    let e = refused("cpus = 1", "cpu = 1");
    assert!(e.contains("cpu"), "{e}");
    let big = format!("{TINY}\n#{}", "x".repeat(MAX_TEXT));
    assert!(format!("{:#}", Sweep::parse(&big).unwrap_err()).contains("bytes long"));
}

#[test]
fn too_many_tasks_are_refused_before_they_are_built() {
    let text = TINY.replacen(
        "values = [1, 2]",
        &format!(
            "values = [{}]",
            (0..600)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        1,
    );
    let e = format!("{:#}", Sweep::parse(&text).unwrap_err());
    assert!(e.contains("more than 1000 combinations"), "{e}");
}

#[test]
fn the_array_script_asks_for_what_the_file_says_and_requeues_on_a_checkpoint() {
    let s = Sweep::parse(TINY).unwrap();
    let mut cfg = s.slurm.clone();
    cfg.partition = Some("short".into());
    cfg.account = Some("lab".into());
    cfg.max_running = Some(2);
    cfg.extra = vec!["--qos=normal".into()];
    let text = slurm::script(
        "tiny",
        4,
        &cfg,
        Path::new("/s/dir"),
        Path::new("/project"),
        Path::new("/bin/trainer-cli"),
    );
    for line in [
        "#SBATCH --job-name=tiny",
        "#SBATCH --array=0-3%2",
        "#SBATCH --cpus-per-task=1",
        "#SBATCH --time=00:10:00",
        "#SBATCH --mem=8G",
        "#SBATCH --partition=short",
        "#SBATCH --account=lab",
        "#SBATCH --requeue",
        "#SBATCH --signal=B:TERM@120",
        "#SBATCH --output=/s/dir/logs/task-%a.log",
        "#SBATCH --qos=normal",
        "cd /project || exit 1",
        "/bin/trainer-cli sweep run /s/dir --task \"$SLURM_ARRAY_TASK_ID\" &",
        "if [ \"$status\" -eq 75 ]; then",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing {line:?} in\n{text}"
        );
    }
}

/// TINY with seed values that are tables (each binding a suffix), an exclusion and kept
/// networks.
const BOUND: &str = r#"
name = "bound"
exclude = [{ algo = "dqn", seed = 3 }]

[[vary]]
name = "algo"
values = ["d3qn", "dqn"]

[[vary]]
name = "seed"
values = [{ seed = 1, suffix = "" }, { seed = 2, suffix = "-seed2" }, { seed = 3, suffix = "-seed3" }]

[task]
name = "{algo}-s1{suffix}"
stages = ["trainer-cli train --name {task} --algo {algo} --seed {seed} --episodes 6"]
network = "{runs}/{task}/policy.json"
kept = ["static/policies/{task}.json", "docs/training/{task}/policy.json"]

[gather]
eval = "--random 10"
group = "algo"
pair = "seed"
compare = [["d3qn", "dqn"]]
"#;

#[test]
fn a_table_value_binds_several_placeholders_and_exclude_drops_combinations() {
    let s = Sweep::parse(BOUND).unwrap();
    let tasks = s.tasks().unwrap();
    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "d3qn-s1",
            "d3qn-s1-seed2",
            "d3qn-s1-seed3",
            "dqn-s1",
            "dqn-s1-seed2"
        ]
    );
    // The indices stay contiguous: Slurm's array is 0-4.
    assert_eq!(
        tasks.iter().map(|t| t.index).collect::<Vec<_>>(),
        [0, 1, 2, 3, 4]
    );
    assert_eq!(tasks[4].vars["seed"], "2");
    assert_eq!(tasks[4].vars["suffix"], "-seed2");
    assert_eq!(
        tasks[4].stages[0],
        "trainer-cli train --name dqn-s1-seed2 --algo dqn --seed 2 --episodes 6"
    );
    assert_eq!(
        tasks[4].kept,
        [
            "static/policies/dqn-s1-seed2.json",
            "docs/training/dqn-s1-seed2/policy.json"
        ]
    );
    assert_eq!(s.values_of("seed").unwrap(), ["1", "2", "3"]);
    assert!(!tasks[0].own_runs);
    assert_eq!(
        tasks[0].runs_folder(Path::new("/d/runs")),
        Path::new("/d/runs")
    );

    // The first kept network that exists wins.
    let root = std::env::temp_dir().join(format!("sweep-kept-{}", std::process::id()));
    let second = root.join("docs/training/dqn-s1-seed2");
    std::fs::create_dir_all(&second).unwrap();
    assert_eq!(tasks[4].kept_network(&root), None);
    std::fs::write(second.join("policy.json"), "{}").unwrap();
    assert_eq!(
        tasks[4].kept_network(&root),
        Some(second.join("policy.json"))
    );
    std::fs::create_dir_all(root.join("static/policies")).unwrap();
    std::fs::write(root.join("static/policies/dqn-s1-seed2.json"), "{}").unwrap();
    assert_eq!(
        tasks[4].kept_network(&root),
        Some(root.join("static/policies/dqn-s1-seed2.json"))
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn bad_tables_exclusions_and_kept_paths_are_refused_naming_the_field() {
    let refused = |from: &str, to: &str| {
        let text = BOUND.replacen(from, to, 1);
        assert_ne!(text, BOUND, "the edit {from:?} applies");
        format!("{:#}", Sweep::parse(&text).unwrap_err())
    };
    let e = refused("{ seed = 2, suffix = \"-seed2\" }", "{ seed = 2 }");
    assert!(
        e.contains("vary[1].values[1]") && e.contains("binds seed"),
        "{e}"
    );
    let e = refused(
        "{ seed = 2, suffix = \"-seed2\" }",
        "{ suffix = \"-seed2\" }",
    );
    assert!(
        e.contains("vary[1].values[1]") && e.contains("must give `seed`"),
        "{e}"
    );
    let e = refused("{ seed = 1, suffix = \"\" }", "{ seed = 1, algo = \"\" }");
    assert!(e.contains("`algo` is varied twice"), "{e}");
    let e = refused("seed = 3 }]", "seed = 4 }]");
    assert!(
        e.contains("exclude[0]") && e.contains("matches no combination"),
        "{e}"
    );
    let e = refused("{ algo = \"dqn\", seed = 3 }", "{ algo = \"dqn\", lr = 3 }");
    assert!(e.contains("exclude[0]") && e.contains("`lr`"), "{e}");
    let e = refused("{ algo = \"dqn\", seed = 3 }", "{}");
    assert!(e.contains("exclude[0]") && e.contains("every task"), "{e}");
    let e = refused(
        "\"docs/training/{task}/policy.json\"",
        "\"{runs}/{task}/policy.json\"",
    );
    assert!(e.contains("task.kept[1]"), "{e}");
    let e = refused("network = \"{runs}/{task}/policy.json\"\n", "");
    assert!(e.contains("task.network"), "{e}");
    let e = refused("stages = [", "recipe = \"recipes/x.toml\"\nstages = [");
    assert!(e.contains("either `stages` or `recipe`"), "{e}");
}

#[test]
fn a_recipe_task_runs_the_recipe_in_its_own_runs_folder_and_ships_its_network() {
    // The project's lineup recipes, from trainer-cli/ (cargo test's folder).
    let text = r#"
name = "lineup"
[[vary]]
name = "policy"
values = ["d3qn-s1-long", "d3qn-s1-distilled"]
[task]
name = "{policy}"
recipe = "../recipes/{policy}.toml"
kept = ["static/policies/{policy}.json"]
[gather]
eval = "--random 10"
group = "policy"
"#;
    let s = Sweep::parse(text).unwrap();
    let tasks = s.tasks().unwrap();
    let distilled =
        crate::recipe::Recipe::read(Path::new("../recipes/d3qn-s1-distilled.toml")).unwrap();
    assert_eq!(tasks[1].stages.len(), distilled.stages.len());
    assert_eq!(tasks[1].stages[4], distilled.stages[4].run);
    assert_eq!(tasks[1].network, distilled.ship);
    assert!(tasks[1].own_runs);
    // Two recipes that share a stage's run name (a teacher) do not share its folder.
    assert_eq!(
        tasks[1].runs_folder(Path::new("/d/runs")),
        Path::new("/d/runs/d3qn-s1-distilled")
    );
    assert_eq!(
        tasks[1]
            .recipe()
            .ship_path(&tasks[1].runs_folder(Path::new("/d/runs"))),
        Path::new("/d/runs/d3qn-s1-distilled/d3qn-s1-distilled-all-seed11/round-4.json")
    );
    let e = format!(
        "{:#}",
        Sweep::parse(&text.replace("d3qn-s1-long\"", "no-such-policy\"")).unwrap_err()
    );
    assert!(
        e.contains("task.recipe") && e.contains("no-such-policy"),
        "{e}"
    );
}
