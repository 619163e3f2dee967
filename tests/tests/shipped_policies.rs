//! The policies the app and the tables use. The app's lineup (`static/policies/index.json`) is
//! curated: at most eight learned policies in the groups, short labels, a sentence
//! each. Every policy that the app or the tables fly (the lineup in `static/policies/`, the rest
//! kept beside their runs in `docs/training/NAME/policy.json`) loads, flies in the environment
//! it was trained in, and the seven policies of the paper's tables (and the lists the tables
//! fly beyond them: Table VI's four algorithms at the paper's length and at the shipped recipe,
//! the S3 policies beyond the paper, the ablation at the shipped recipe) are all there. Each
//! also clears a floor far below its measured rates (docs/RESULTS.md), so a broken export or a
//! policy swapped for an untrained one fails here.
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};

use uav_core::config::{GeneratorConfig, ObservationLayout, Range, Setting};
use uav_core::metrics::Tally;
use uav_core::qnet::{Algo, PolicyFile, QPolicy};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::shield::{ShieldConfig, Shielded};
use uav_core::trajectory::{evaluate, evaluate_team};

// The lists the tables fly: Table VI's three blocks (the paper's seven's algorithms, their recipe
// for the paper's 10 000 episodes, the shipped recipe), the S3 policies beyond the paper
// (Tables IV and V) and the ablation at the shipped recipe.
use trainer_cli::report::tables::{
    NOCA_RECIPE, PAPER_ALGORITHMS, PAPER_LENGTH_ALGORITHMS, Policies, RECIPE_ALGORITHMS,
    S3_BEYOND_PAPER,
};

/// The paper's seven beyond Table VI's first block: settings S2 and S3 and the ablation.
const PAPER_OTHERS: [&str; 3] = ["d3qn-s2", "d3qn-s3", "d3qn-noca-s1"];

/// The tables' other policies beyond the paper (the shield table, the baselines, the best S1
/// policies of Table IV).
const TABLES_BEYOND: [&str; 6] = [
    "d3qn-s1-flagged-long",
    "d3qn-s1-guarded-long",
    "d3qn-s1-guarded-dqfd-decay-long-seed2",
    "d3qn-s1-guarded-dqfd-ensemble",
    "d3qn-s1-masked",
    "d3qn-noca-s1-distilled",
];

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// Where the tables look for policies, in their order (`trainer-cli tables --policies`).
fn policies() -> Policies {
    Policies::new(&[root().join("static/policies"), root().join("docs/training")])
}

fn manifest() -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(root().join("static/policies/index.json")).unwrap();
    let manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    manifest["policies"]
        .as_array()
        .expect("a policies array")
        .clone()
}

fn read(path: &Path) -> PolicyFile {
    let text = std::fs::read_to_string(path).unwrap();
    PolicyFile::from_json(&text).unwrap_or_else(|err| panic!("{}: {err}", path.display()))
}

#[test]
fn the_lineup_is_curated() {
    let entries = manifest();
    assert!(entries.len() <= 8, "{} learned policies", entries.len());
    let field = |e: &serde_json::Value, k: &str| e[k].as_str().unwrap_or_default().to_string();
    let mut groups: Vec<(String, Vec<PolicyFile>)> = Vec::new();
    for e in &entries {
        let (id, label, description) = (field(e, "id"), field(e, "label"), field(e, "description"));
        assert!(
            !label.is_empty() && label.chars().count() <= 40,
            "{id}: label `{label}`"
        );
        assert!(
            description.ends_with('.') && description.matches(". ").count() == 0,
            "{id}: one sentence, got `{description}`"
        );
        assert_eq!(field(e, "file"), format!("{id}.json"));
        let file = read(&root().join("static/policies").join(field(e, "file")));
        let group = field(e, "group");
        match groups.iter_mut().find(|(g, _)| *g == group) {
            Some((_, files)) => files.push(file),
            None => groups.push((group, vec![file])),
        }
    }
    let names: Vec<&str> = groups.iter().map(|(g, _)| g.as_str()).collect();
    assert_eq!(
        names,
        ["Recommended", "Teams", "The paper's algorithms", "Ablation"],
        "the groups, in menu order"
    );
    // Recommended: the best S1 policy (the app's default, first) and the best S3 policy.
    let settings: Vec<Setting> = groups[0].1.iter().map(|f| f.setting).collect();
    assert_eq!(settings, [Setting::S1, Setting::S3]);
    // Teams: one policy, which observes its own share of a team's nodes.
    assert_eq!(groups[1].1.len(), 1);
    assert_eq!(groups[1].1[0].env.sensing.layout, ObservationLayout::Team);
    // The paper's four algorithms, one each, at the paper's recipe (S1, sighted, no
    // demonstrations, no distillation).
    let algos: Vec<Algo> = groups[2].1.iter().map(|f| f.algo).collect();
    assert_eq!(algos, [Algo::D3qn, Algo::Dueling, Algo::Ddqn, Algo::Dqn]);
    for f in &groups[2].1 {
        assert!(f.setting == Setting::S1 && f.env.sensing.sense_others);
        assert!(!f.meta.contains_key("demonstrations") && !f.meta.contains_key("distilled_from"));
    }
    // The ablation: blind to the other UAVs.
    assert_eq!(groups[3].1.len(), 1);
    assert!(!groups[3].1[0].env.sensing.sense_others);
}

/// The team policy on 100 team missions of the test seed (K = 3, N in [15, 30], J in
/// [2, 10]; the teams table's cell, 1 000 missions: see docs/RESULTS.md), plain and against
/// three copies of the S1 policy: it lands more often and sooner, and its members keep apart.
#[test]
fn the_team_policy_beats_copies_of_the_single_uav_policy_on_team_missions() {
    let found = policies();
    let team = read(&found.find("d3qn-team").expect("d3qn-team is shipped"));
    let single = read(&found.find("d3qn-s1-distilled").expect("d3qn-s1-distilled"));
    let generator = GeneratorConfig {
        team: Range::new(3, 3),
        nodes: Range::new(15, 30),
        others: Range::new(2, 10),
        ..GeneratorConfig::default()
    };
    let fly = |file: &PolicyFile| {
        let env = file.env.for_evaluation();
        let (mut tally, mut mates) = (Tally::default(), 0);
        for i in 0..100 {
            let s = generate(&generator, &mut stream(2, i)).unwrap();
            let mut copies: Vec<QPolicy> =
                (0..3).map(|_| QPolicy::from_file(file).unwrap()).collect();
            let (outcome, _) = evaluate_team(&env, &s, &mut copies).unwrap();
            mates += usize::from(outcome.collided_mate);
            tally.add(&outcome);
        }
        (tally.summary(), mates)
    };
    let ((t, t_mates), (c, _)) = (fly(&team), fly(&single));
    assert!(
        t.sr >= 0.95 && t.dr >= 0.99 && t_mates <= 2,
        "d3qn-team: SR {:.2}, DR {:.3}, {t_mates} team-mate collisions",
        t.sr,
        t.dr
    );
    assert!(
        t.sr > c.sr && t.mission_time_s < c.mission_time_s - 5.0,
        "d3qn-team SR {:.2} in {:.1} s, copies {:.2} in {:.1} s",
        t.sr,
        t.mission_time_s,
        c.sr,
        c.mission_time_s
    );
}

#[test]
fn every_policy_of_the_app_and_the_tables_loads_and_flies() {
    let found = policies();
    let mut names: Vec<String> = manifest()
        .iter()
        .map(|e| e["id"].as_str().unwrap().to_string())
        .collect();
    for want in PAPER_ALGORITHMS
        .into_iter()
        .chain(PAPER_OTHERS)
        .chain(PAPER_LENGTH_ALGORITHMS)
        .chain(RECIPE_ALGORITHMS)
        .chain(S3_BEYOND_PAPER.map(|(name, _)| name))
        .chain([NOCA_RECIPE])
        .chain(TABLES_BEYOND)
    {
        if !names.iter().any(|n| n == want) {
            names.push(want.to_string());
        }
    }
    for id in &names {
        let path: PathBuf = found
            .find(id)
            .unwrap_or_else(|| panic!("{id}: in neither static/policies nor docs/training"));
        let file = read(&path);
        let id = id.as_str();
        assert!(
            file.meta.contains_key("command") && file.meta.contains_key("commit"),
            "{id}: provenance missing"
        );
        let env = file.env.for_evaluation();
        let generator = GeneratorConfig {
            deadline_s: file.setting.deadline_s(),
            others: Range::new(2, 10),
            ..GeneratorConfig::default()
        };
        let (mut plain, mut shielded) = (Tally::default(), Tally::default());
        for i in 0..100 {
            let s = generate(&generator, &mut stream(2, i)).unwrap();
            plain.add(&evaluate(&env, &s, &mut QPolicy::from_file(&file).unwrap()).unwrap());
            let mut behind =
                Shielded::new(QPolicy::from_file(&file).unwrap(), ShieldConfig::default());
            shielded.add(&evaluate(&env, &s, &mut behind).unwrap());
        }
        let (p, s) = (plain.summary(), shielded.summary());
        // The training facts the trainer writes into the file's meta (`demonstrations`,
        // `shield_mask`), not the policy's name or its command (a resumed run's has no flags).
        let learned_from_planner = file.meta.contains_key("demonstrations");
        if file.meta.get("shield_mask").map(String::as_str) == Some("true") {
            // Trained behind the shield, meant to fly behind it (docs/training/README.md:
            // SR 99.0 %, DR 99.7 % on the test seed): it must collect, not only arrive.
            assert!(
                s.sr >= 0.9 && s.dr >= 0.95 && s.cr <= 0.03,
                "{id} behind the shield: SR {:.2}, DR {:.2}, CR {:.2}",
                s.sr,
                s.dr,
                s.cr
            );
            continue;
        }
        // Floors about 0.14 below the lowest of the plain policies retrained in the calibrated
        // world (2026-12-17) on these 100 missions (plain SR 0.49-0.73, arrivals 0.75-0.97;
        // behind the shield SR 0.79-0.98, CR 0.00, DR 0.69-0.84): an untrained network
        // arrives almost never.
        assert!(
            p.arrival_rate >= 0.6,
            "{id}: arrival rate {:.2}",
            p.arrival_rate
        );
        assert!(p.sr >= 0.35, "{id}: SR {:.2}", p.sr);
        let sees_zone_test = file.env.sensing.layout.has_zone_flags();
        let sighted = file.env.sensing.sense_others;
        let distilled = file.meta.contains_key("distilled_from");
        if sees_zone_test && (file.setting == Setting::S1 || !sighted) {
            // They see the shield's zone test (docs/training/README.md; test seed, 5000
            // missions: SR 91.5-97.1 %, zone entries 1.2-2.8 %; blind, zone entries 0.0-1.3 %):
            // plain, they must keep out of zones, which the other plain policies do not (zone
            // entries 8-22 %); the sighted ones must also arrive unharmed.
            assert!(
                p.zone_rate <= 0.06 && (!sighted || p.sr >= 0.8),
                "{id} plain: SR {:.2}, zone entries {:.2}",
                p.sr,
                p.zone_rate
            );
        }
        if sees_zone_test && sighted && file.setting == Setting::S3 {
            // S3 at the shipped recipe (test seed, 5 000 missions: SR 70.4 %, zone entries
            // 14.0 %, CR 4.6 %; the 2 000-episode d3qn-s3 48.2 % and 10.5 %): S3's buffer
            // penalty (α2 50 a step within 10 of a UAV) trades zone steps for distance. With a
            // zone weight above the buffer's (α3 100: SR 84.8 %, zone entries 6.4 %, CR 4.6 %)
            // the trade stops.
            let own_zone_weight = file.env.reward.alpha3 > file.env.reward.alpha2;
            let (sr, zone) = if own_zone_weight {
                (0.7, 0.15)
            } else {
                (0.55, 0.25)
            };
            assert!(
                p.sr >= sr && p.zone_rate <= zone && p.cr <= 0.12,
                "{id} plain: SR {:.2}, zone entries {:.2}, CR {:.2}",
                p.sr,
                p.zone_rate,
                p.cr
            );
        }
        if distilled && sighted {
            // One network distilled from a teacher flying behind the shield, flown plain (test
            // seed, 5 000 missions: in S1 SR 99.4 %, CR 0.2 %, 100 % / 0 % on these 100; in
            // S3 SR 96.3 %, CR 0.5 %, its teacher 84.8 % and 4.6 %): in S1 it must beat the
            // paper's D3QN row (SR 94.1 %, CR 3.5 %) on these 100 missions too, by two points;
            // in S3 it must beat its teacher. An S3 student of an S1 teacher (its file keeps
            // the teacher's buffer d_b, not S3's; `distil --setting s3`) flies S3's missions
            // better than the S1 student flies S1's (test seed, 5 000 missions: SR 99.9 %, CR
            // 0.1 %, DR 99.6 %; 100 % / 0 % / 99.9 % on these 100) and collects as the S1
            // ensemble does.
            let taught_across_settings =
                file.env.reward.distance_buffer != file.setting.distance_buffer();
            let (sr, cr) = if taught_across_settings {
                (0.98, 0.01)
            } else if file.setting == Setting::S1 {
                (0.96, 0.02)
            } else {
                (0.9, 0.03)
            };
            let dr = if taught_across_settings { 0.97 } else { 0.0 };
            assert!(
                p.sr >= sr && p.cr <= cr && p.dr >= dr,
                "{id} plain: SR {:.2}, CR {:.2}, DR {:.2}",
                p.sr,
                p.cr,
                p.dr
            );
        }
        if !sighted && (distilled || learned_from_planner) {
            // Blind to the other UAVs at the level of the distilled network or the DQfD recipe
            // (the no-collision-avoidance baseline; test seed, 5 000 missions: arrivals 96.8 %
            // and more, CR 8.6-12.1 % at J in [2, 10]): it lands and collects like its sighted
            // twins, and collides far more often.
            assert!(
                p.arrival_rate >= 0.9 && p.cr >= 0.02,
                "{id} plain: arrivals {:.2}, CR {:.2}",
                p.arrival_rate,
                p.cr
            );
        }
        if learned_from_planner {
            // Learned from the planner's demonstrations, flown plain (test seed: DR 99.5 % in
            // S1, 86.2 % in S3): it must collect, which the others do not (DR 80-85 % in S1,
            // the 2 000-episode d3qn-s3 75.1 %).
            let floor = if file.setting == Setting::S1 {
                0.95
            } else {
                0.75
            };
            assert!(p.dr >= floor, "{id} plain: DR {:.2}", p.dr);
        }
        assert!(
            s.sr >= 0.65 && s.cr <= 0.03 && s.dr >= 0.55,
            "{id} behind the shield: SR {:.2}, CR {:.2}, DR {:.2}",
            s.sr,
            s.cr,
            s.dr
        );
    }
}

#[test]
fn a_learned_policy_explains_its_next_move_without_changing_it() {
    use uav_core::policy::Policy;
    use uav_core::world::World;
    let file = read(&root().join("docs/training/d3qn-s1/policy.json"));
    let env = file.env.for_evaluation();
    let s = generate(&GeneratorConfig::default(), &mut stream(5, 0)).unwrap();
    let plain = QPolicy::from_file(&file).unwrap();
    for mut policy in [
        Box::new(plain.clone()) as Box<dyn Policy>,
        Box::new(Shielded::new(plain.clone(), ShieldConfig::default())),
    ] {
        let mut w = World::new(&env, &s).unwrap();
        policy.reset(&w);
        let mut quiet = World::new(&env, &s).unwrap();
        let mut twin: Box<dyn Policy> = if policy.name().ends_with("+shield") {
            Box::new(Shielded::new(plain.clone(), ShieldConfig::default()))
        } else {
            Box::new(plain.clone())
        };
        twin.reset(&quiet);
        while !w.is_done() {
            let e = policy
                .explain(&w)
                .expect("a learned policy explains itself");
            assert_eq!(e.scores.len(), 35);
            let a = policy.act(&w);
            assert_eq!(e.chosen, a);
            assert_eq!(twin.act(&quiet), a, "explaining changed the decision");
            w.step(a);
            quiet.step(a);
        }
    }
}
