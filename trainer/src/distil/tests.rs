use super::collect::fly;
use super::export::unscaled;
use super::fit::{centred_spread, pass_order, scale_of, standardizer_of};
use super::*;
use uav_core::observation::{Observer, SensingNoise};
use uav_core::qnet::{Scratch, argmax};
use uav_core::rng::stream;
use uav_core::scenario::generate;
use uav_core::world::World;

/// The shipped d3qn-s1, the teacher of these tests.
fn d3qn_s1() -> PolicyFile {
    PolicyFile::from_json(include_str!("../../../docs/training/d3qn-s1/policy.json")).unwrap()
}

/// A run of one round of two missions and one pass, a tiny student: what a student's file
/// records, not how well it learns.
fn one_short_round(name: &str, generator: GeneratorConfig) -> DistilConfig {
    let mut cfg = DistilConfig::new(name, generator);
    cfg.rounds = 1;
    cfg.missions = 2;
    cfg.epochs = 1;
    cfg.batch = 16;
    cfg.hidden = vec![8, 8];
    cfg.validate = 1;
    cfg
}

#[test]
fn the_standardiser_of_the_data_maps_it_to_zero_mean_unit_spread() {
    let obs = [1.0f32, 5.0, 3.0, 5.0, 2.0, 5.0];
    let s = standardizer_of(&obs, 2);
    assert!((s.mean[0] - 2.0).abs() < 1e-6);
    assert!((s.std[0] - (2.0f32 / 3.0).sqrt()).abs() < 1e-6);
    // A constant feature keeps σ = 1 (maps to 0).
    assert_eq!((s.mean[1], s.std[1]), (5.0, 1.0));
}

#[test]
fn the_output_scale_is_folded_into_the_last_layer() {
    use uav_core::qnet::Dense;
    let net = QNet::new(vec![Dense {
        inputs: 2,
        outputs: 2,
        weights: vec![1.0, 2.0, 3.0, 4.0],
        bias: vec![0.5, -0.5],
    }]);
    let back = unscaled(net.clone(), 10.0, 3.0);
    let (mut s1, mut y, mut q) = (Scratch::default(), [0.0f32; 2], [0.0f32; 2]);
    net.forward(&[1.0, -2.0], &mut s1, &mut y);
    back.forward(&[1.0, -2.0], &mut s1, &mut q);
    for k in 0..2 {
        assert!((q[k] - (3.0 * y[k] + 10.0)).abs() < 1e-5, "{q:?} vs {y:?}");
    }
    let (m, s) = scale_of(&[1.0, 3.0, 1.0, 3.0]);
    assert_eq!((m, s), (2.0, 1.0));
    // Rows (1, 3) and (5, 5): centred (−1, 1) and (0, 0), RMS √(2/4).
    assert!((centred_spread(&[1.0, 3.0, 5.0, 5.0], 2) - 0.5f32.sqrt()).abs() < 1e-6);
}

#[test]
fn a_short_run_learns_the_teachers_decisions_and_is_deterministic() {
    let teacher = d3qn_s1();
    let mut cfg = DistilConfig::new("student", GeneratorConfig::default());
    cfg.rounds = 2;
    cfg.missions = 64;
    cfg.epochs = 20;
    cfg.batch = 64;
    cfg.lr = 1e-3;
    cfg.hidden = vec![64, 64];
    cfg.validate = 4;
    let mut meta = BTreeMap::new();
    meta.insert("command".to_string(), "test".to_string());
    let run = || distil(&cfg, &teacher, None, meta.clone(), &mut |_| {}).unwrap();
    let a = run();
    assert_eq!(a.rounds.len(), 2);
    assert_eq!(a.rounds[0].driver, "teacher");
    assert!(a.rounds[0].agreement.is_nan());
    // Round 1 is flown by the student fitted to round 0 (4 000 observations): its
    // decisions lose less of the teacher's value than random ones would in the same states
    // (an untrained student's ratio is about 1; this one's 0.69).
    let (regret, random) = (a.rounds[1].regret, a.rounds[1].random_regret);
    assert!(
        regret < 0.8 * random,
        "regret {regret} against random {random}"
    );
    assert!(a.rounds[1].total > a.rounds[0].total);
    // The student's file: the teacher's world and action set, the student's own shape.
    let p = PolicyFile::from_json(&a.policy.to_json()).expect("the student's file loads");
    assert_eq!(p.env, teacher.env);
    assert_eq!(p.actions, teacher.actions);
    assert_eq!(p.name, "student");
    assert_eq!(p.layers[0].outputs, 64);
    assert!(p.meta["distilled_from"].starts_with("d3qn-s1 (2 rounds of 64 missions"));
    // Same settings, same student.
    assert_eq!(run().policy, a.policy);
}

#[test]
fn a_blind_student_sees_no_other_uav_and_says_so() {
    let teacher = d3qn_s1();
    let mut cfg = DistilConfig::new("blind", GeneratorConfig::default());
    cfg.rounds = 1;
    cfg.missions = 4;
    cfg.epochs = 1;
    cfg.batch = 32;
    cfg.hidden = vec![16, 16];
    cfg.validate = 2;
    cfg.blind = true;
    let out = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {}).unwrap();
    let p = out.policy;
    assert!(teacher.env.sensing.sense_others);
    assert!(!p.env.sensing.sense_others);
    assert_eq!(p.env.reward.alpha2, 0.0);
    assert_eq!(p.env.others, teacher.env.others);
    assert!(p.meta["distilled_from"].contains("blind to the other UAVs"));
    // With another UAV 4 away, its observation is that of an empty sky; the teacher's is
    // not.
    let env = p.env.for_evaluation();
    let mut s = generate(&GeneratorConfig::default(), &mut stream(3, 0)).unwrap();
    s.others[0].start = s.uav.start + uav_core::geometry::Vec2::new(4.0, 4.0);
    let mut alone = s.clone();
    alone.others.clear();
    let look = |scenario: &uav_core::scenario::Scenario, sensing: &SensingConfig| {
        let w = World::new(&env, scenario).unwrap();
        let mut out = Vec::new();
        Observer::new().observe_as(&w, sensing, SensingNoise::default(), None, &mut out);
        out
    };
    assert_eq!(look(&s, &p.env.sensing), look(&alone, &p.env.sensing));
    assert_ne!(
        look(&s, &teacher.env.sensing),
        look(&alone, &teacher.env.sensing)
    );
}

#[test]
fn a_student_of_another_setting_records_it_and_keeps_the_teachers_rewards() {
    let teacher = d3qn_s1();
    let mut cfg = one_short_round("s3-student", GeneratorConfig::for_setting(Setting::S3));
    cfg.setting = Some(Setting::S3);
    cfg.shield = Some(ShieldConfig { margin: 4.0 });
    cfg.refused_weight = 3;
    let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
        .unwrap()
        .policy;
    assert_eq!(teacher.setting, Setting::S1);
    assert_eq!(p.setting, Setting::S3);
    assert_eq!(p.env.reward, teacher.env.reward);
    let from = &p.meta["distilled_from"];
    assert!(
        from.starts_with(
            "d3qn-s1 behind the shield (margin 4), the states where it refused an action \
             counted 3 times, on setting s3's missions (T_t 200 s)"
        ),
        "{from}"
    );
    // The teacher's own setting and the default margin add nothing to the record.
    cfg.setting = Some(Setting::S1);
    cfg.generator = GeneratorConfig::default();
    cfg.shield = Some(ShieldConfig::default());
    cfg.refused_weight = 1;
    let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
        .unwrap()
        .policy;
    assert_eq!(p.setting, Setting::S1);
    assert!(
        p.meta["distilled_from"].starts_with("d3qn-s1 behind the shield (1 rounds"),
        "{}",
        p.meta["distilled_from"]
    );
}

#[test]
fn a_student_of_another_layout_observes_with_it_and_says_so() {
    let teacher = d3qn_s1();
    let mut cfg = one_short_round("all", GeneratorConfig::default());
    cfg.layout = Some(ObservationLayout::GuardedAll);
    let p = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
        .unwrap()
        .policy;
    assert_ne!(teacher.env.sensing.layout, ObservationLayout::GuardedAll);
    assert_eq!(p.env.sensing.layout, ObservationLayout::GuardedAll);
    let inputs = observation_len(&p.env);
    assert_eq!(inputs, 139);
    assert_eq!(p.layers[0].inputs, inputs);
    assert_eq!(p.standardizer.mean.len(), inputs);
    assert!(
        p.meta["distilled_from"]
            .starts_with("d3qn-s1, the student observing with layout \"guarded-all\" (1 rounds"),
        "{}",
        p.meta["distilled_from"]
    );
    PolicyFile::from_json(&p.to_json()).expect("the student's file loads");
}

#[test]
fn a_noisy_student_sees_noise_where_the_teacher_labels_the_truth() {
    let file = d3qn_s1();
    let teacher = Teacher {
        net: file.network().unwrap(),
        standardizer: file.standardizer.clone(),
    };
    let env = file.env.for_evaluation();
    let mut cfg = DistilConfig::new("noisy", GeneratorConfig::default());
    cfg.epsilon = 0.0;
    let clean = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
    cfg.noise = 5.0;
    let noisy = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
    let inputs = teacher.standardizer.mean.len();
    // The teacher flies both (no student yet) and sees the truth: the same states, labelled
    // alike. The student's view of them differs where other UAVs are sensed, never in the
    // own block.
    assert_eq!(clean.data.q, noisy.data.q);
    assert_ne!(clean.data.obs, noisy.data.obs);
    for (a, b) in clean
        .data
        .obs
        .chunks_exact(inputs)
        .zip(noisy.data.obs.chunks_exact(inputs))
    {
        assert_eq!(a[..4], b[..4], "the own block is not noisy");
    }
    // Deterministic: the same mission, the same noise.
    let again = fly(&env, &env.sensing, &cfg, &teacher, None, 0).unwrap();
    assert_eq!(again.data.obs, noisy.data.obs);
    cfg.noise = f64::NAN;
    assert!(cfg.validate().unwrap_err().to_string().starts_with("noise"));
}

#[test]
fn refused_rows_count_as_often_as_their_weight_says() {
    let refused = [false, true, false, true];
    assert_eq!(pass_order(&refused, 1), vec![0, 1, 2, 3]);
    assert_eq!(pass_order(&refused, 3), vec![0, 1, 2, 3, 1, 3, 1, 3]);
    let mut c = DistilConfig::new("x", GeneratorConfig::default());
    c.refused_weight = 0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .starts_with("refused_weight")
    );
}

#[test]
fn refused_actions_are_labelled_below_the_allowed_ones() {
    // Actions 0 and 2 allowed: 1 (the teacher's favourite) and 3 go below min(4, 2) − 5.
    let mut q = [4.0f32, 9.0, 2.0, -10.0];
    below_refused(&mut q, 0b0101, 5.0);
    assert_eq!(q, [4.0, -3.0, 2.0, -10.0]);
    assert_eq!(argmax(&q), 0);
    assert_eq!(
        argmax(&q),
        uav_core::shield::argmax_masked(&[4.0, 9.0, 2.0, -10.0], 0b0101)
    );
}

#[test]
fn bad_settings_name_the_field() {
    let g = GeneratorConfig::default();
    let mut c = DistilConfig::new("x", g.clone());
    c.epsilon = 1.5;
    assert!(c.validate().unwrap_err().to_string().starts_with("epsilon"));
    let mut c = DistilConfig::new("x", g.clone());
    c.rounds = 0;
    assert!(c.validate().unwrap_err().to_string().starts_with("rounds"));
    let mut c = DistilConfig::new("x", g.clone());
    c.hidden = vec![];
    assert!(c.validate().unwrap_err().to_string().starts_with("hidden"));
    for margin in [-1.0, f64::NAN, f64::INFINITY] {
        let mut c = DistilConfig::new("x", g.clone());
        c.shield = Some(ShieldConfig { margin });
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with("shield.margin"), "{e}");
    }
    let mut c = DistilConfig::new("x", g);
    c.shield = Some(ShieldConfig { margin: 0.0 });
    assert!(c.validate().is_ok());
}

#[test]
fn a_teams_mission_gives_a_row_per_airborne_member_and_step() {
    let teacher = d3qn_s1();
    let t = Teacher {
        net: teacher.network().unwrap(),
        standardizer: teacher.standardizer.clone(),
    };
    let env = teacher.env.for_evaluation();
    let mut cfg = DistilConfig::new(
        "team",
        GeneratorConfig {
            team: uav_core::config::Range::new(3, 3),
            ..GeneratorConfig::default()
        },
    );
    cfg.epsilon = 0.0;
    let inputs = t.standardizer.mean.len();
    let n_actions = t.net.outputs();
    let f = fly(&env, &env.sensing, &cfg, &t, None, 0).unwrap();
    let rows = f.data.q.len() / n_actions;
    assert_eq!(f.data.obs.len(), rows * inputs);
    // The same mission flown by three copies of the teacher, counting the airborne members'
    // decisions step by step.
    let s = generate(&cfg.generator, &mut uav_core::rng::stream(cfg.seed, 0)).unwrap();
    assert_eq!(s.team_size(), 3);
    let mut w = World::new_team(&env, &s).unwrap();
    let mut copies: Vec<_> = (0..3)
        .map(|_| uav_core::qnet::QPolicy::from_file(&teacher).unwrap())
        .collect();
    let mut decisions = 0;
    let outcome = uav_core::trajectory::run_team_with(&mut w, &mut copies, |w| {
        decisions += w
            .last_team_step()
            .iter()
            .filter(|o| o.action.is_some())
            .count();
    });
    assert_eq!(rows, decisions, "one row per airborne member and step");
    assert!(
        rows > w.steps() as usize,
        "more than one member decided most steps"
    );
    assert_eq!(f.outcome, outcome, "the team's outcome");
}

#[test]
fn a_teacher_seen_through_another_layout_must_take_as_many_inputs() {
    let teacher = d3qn_s1();
    let mut cfg = one_short_round("relaid", GeneratorConfig::default());
    cfg.teacher_layout = Some(ObservationLayout::Team);
    let e = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {})
        .err()
        .expect("the team layout gives the mapped teacher too many inputs")
        .to_string();
    assert!(
        e.starts_with(
            "teacher_layout: the teacher's network takes 69 inputs, layout Team gives 139"
        ),
        "{e}"
    );
}

/// A `guarded-all` teacher flying each member of a team of three on its own share (`team`),
/// into a `team` student: rows from every member, a student file of the team layout.
#[test]
fn a_team_student_learns_from_a_teacher_flying_each_members_share() {
    let teacher = PolicyFile::from_json(include_str!(
        "../../../static/policies/d3qn-s1-distilled.json"
    ))
    .unwrap();
    let g = GeneratorConfig {
        team: uav_core::config::Range::new(3, 3),
        nodes: uav_core::config::Range::new(15, 15),
        ..GeneratorConfig::default()
    };
    let mut cfg = one_short_round("team", g);
    cfg.teacher_layout = Some(ObservationLayout::Team);
    cfg.layout = Some(ObservationLayout::Team);
    let out = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {}).unwrap();
    assert_eq!(out.policy.env.sensing.layout, ObservationLayout::Team);
    assert_eq!(out.policy.layers[0].inputs, 139);
    let round = &out.rounds[0];
    assert!(
        round.added > 2 * 3 * 10,
        "{} rows from two missions of three",
        round.added
    );
    PolicyFile::from_json(&out.policy.to_json()).expect("the student's file loads");
}

#[test]
fn planner_labels_put_the_planners_choice_on_top_and_clip_the_rest() {
    let scores = [-30.0, 70.0, 65.5, -1.0e5, 69.0];
    let mut q = [0.0f32; 5];
    collect::planner_labels(&scores, &mut q, 20.0);
    assert_eq!(q, [-20.0, 0.0, -4.5, -20.0, -1.0]);
    assert_eq!(argmax(&q), 1);
}

#[test]
fn a_run_advanced_in_pieces_makes_the_same_student_whatever_their_size() {
    let teacher = d3qn_s1();
    let mut cfg = DistilConfig::new("pieces", GeneratorConfig::default());
    cfg.rounds = 2;
    cfg.missions = 12;
    cfg.epochs = 3;
    cfg.batch = 32;
    cfg.hidden = vec![16, 16];
    cfg.validate = 20;
    cfg.planner_teacher = Some(uav_core::policy::PlannerConfig::default());
    // The worker's way: a few units at a time, every phase seen on the way.
    let pieces = |units: u64| {
        let mut run = Distillation::new(&cfg, &teacher, BTreeMap::new()).unwrap();
        let (mut reports, mut phases) = (Vec::new(), Vec::new());
        while !run.is_done() {
            let s = run.standing();
            assert!(s.done <= s.total, "{s:?}");
            if phases.last() != Some(&s.phase) {
                phases.push(s.phase);
            }
            if let Some(done) = run.advance(Some(units)).unwrap() {
                assert_eq!(Some(&done.policy), run.latest());
                reports.push(done.report.csv_row());
            }
        }
        assert_eq!(run.standing().phase, Phase::Done);
        assert_eq!(run.standing().missions, 24);
        (run.latest().unwrap().clone(), reports, phases)
    };
    let (small, small_reports, phases) = pieces(5);
    use Phase::*;
    assert_eq!(phases, [Collect, Fit, Validate, Collect, Fit, Validate]);
    let (large, large_reports, _) = pieces(1 << 30);
    assert_eq!(small_reports, large_reports);
    assert!(small == large, "the same weights");
    // A phase at a time (`trainer-cli distil`): the same data and validation missions, and a
    // student that decides alike, though the pooled fit's BatchNorm statistics differ in the
    // last bits (see Distillation::advance).
    let whole = distil(&cfg, &teacher, None, BTreeMap::new(), &mut |_| {}).unwrap();
    let added = |r: &[String]| {
        r.iter()
            .map(|r| r.split(',').nth(2).unwrap().to_string())
            .collect::<Vec<_>>()
    };
    let whole_rows: Vec<String> = whole.rounds.iter().map(RoundReport::csv_row).collect();
    assert_eq!(
        added(&whole_rows)[0],
        added(&small_reports)[0],
        "round 0 is the planner's"
    );
    assert_eq!(whole.policy.standardizer, small.standardizer);
}
