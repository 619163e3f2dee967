use super::*;
use crate::config::{GeneratorConfig, default_no_fly_zones};
use crate::rng::{SeedableRng, WorldRng};

const SPEC_EXAMPLE: &str = r#"{
  "version": 1,
  "seed": 7,
  "area": {"min": [0, 0], "max": [100, 100]},
  "altitude": 50,
  "deadline_s": 100,
  "snr_threshold_db": -5,
  "no_fly_zones": [{"min": [30, 55], "max": [45, 75]}, {"polygon": [[60, 20], [75, 20], [75, 40]]}],
  "uav": {"start": [5, 5], "heading": 0.0, "destination": [95, 95], "radius": 1.0},
  "nodes": [{"position": [20, 30], "data": 2.0}],
  "others": [{"start": [50, 90], "destination": [10, 40], "radius": 1.0, "preferred_speed": 3.0}]
}"#;

fn minimal(extra: &str) -> String {
    format!(
        r#"{{"version": 1, "uav": {{"start": [5, 5], "destination": [95, 95]}}, "nodes": [{{"position": [20, 30], "data": 2}}]{extra}}}"#
    )
}

/// Parses `text` and returns the error's message.
fn error(text: &str) -> String {
    Scenario::from_json(text)
        .expect_err("the scenario should be rejected")
        .to_string()
}

#[test]
fn the_spec_example_parses() {
    let s = Scenario::from_json(SPEC_EXAMPLE).unwrap();
    assert_eq!(s.seed, 7);
    assert_eq!(s.no_fly_zones.len(), 2);
    assert_eq!(s.uav.heading, Some(0.0));
    assert_eq!(s.others[0].preferred_speed, 3.0);
    // Round trip through the file form.
    assert_eq!(Scenario::from_json(&s.to_json_pretty()).unwrap(), s);
    assert_eq!(Scenario::from_json(&s.to_json_line()).unwrap(), s);
}

#[test]
fn omitted_fields_take_the_spec_defaults() {
    let s = Scenario::from_json(&minimal("")).unwrap();
    assert_eq!(s.seed, 0);
    assert_eq!(s.area, Rect::new(Vec2::ZERO, Vec2::splat(100.0)));
    assert_eq!(
        (s.altitude, s.deadline_s, s.snr_threshold_db),
        (50.0, 100.0, -5.0)
    );
    assert_eq!(s.no_fly_zones, default_no_fly_zones());
    assert_eq!(s.uav.radius, 1.0);
    assert_eq!(s.uav.heading, None);
    assert!(s.others.is_empty());
}

#[test]
fn malformed_json_reports_line_and_column() {
    let msg = error("{\"version\": 1,\n \"uav\": {\"start\": [5, 5}");
    assert!(
        msg.starts_with("scenario is not valid JSON (line 2, column "),
        "{msg}"
    );
    let msg = error("");
    assert!(msg.contains("not valid JSON"), "{msg}");
}

#[test]
fn unknown_fields_are_named_with_their_place() {
    let msg = error(&minimal(r#", "wind": 3"#));
    assert!(msg.starts_with("scenario: unknown field `wind`"), "{msg}");
    let msg = error(
        r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95], "colour": "red"}, "nodes": []}"#,
    );
    assert!(msg.starts_with("uav: unknown field `colour`"), "{msg}");
}

#[test]
fn negative_data_names_the_node() {
    let text = r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]},
        "nodes": [{"position": [1, 1], "data": 1}, {"position": [2, 2], "data": 1},
                  {"position": [3, 3], "data": 1}, {"position": [4, 4], "data": -2}]}"#;
    assert_eq!(error(text), "nodes[3].data: must be > 0, got -2");
}

#[test]
fn nan_and_infinities_are_rejected() {
    // JSON has no NaN literal: the parser says so with its position.
    let msg = error(
        r#"{"version": 1, "uav": {"start": [NaN, 5], "destination": [95, 95]}, "nodes": []}"#,
    );
    assert!(msg.contains("not valid JSON"), "{msg}");
    // A number too large for f64 is refused by the parser too.
    let msg = error(
        r#"{"version": 1, "uav": {"start": [1e999, 5], "destination": [95, 95]}, "nodes": []}"#,
    );
    assert!(
        msg.contains("uav.start") || msg.contains("not valid JSON"),
        "{msg}"
    );
    // A NaN that reaches validation in code (e.g. from the browser) is named.
    let mut s = Scenario::from_json(&minimal("")).unwrap();
    s.nodes[0].data = f64::NAN;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "nodes[0].data: must be a number, got NaN"
    );
    s.nodes[0].data = 1.0;
    s.uav.start.x = f64::NAN;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "uav.start: must be finite, got [NaN, 5]"
    );
    // Each field path of a list entry names its entry and field.
    let mut s = Scenario::from_json(&minimal(
        r#", "others": [{"start": [50, 90], "destination": [10, 40]}]"#,
    ))
    .unwrap();
    s.others[0].preferred_speed = -1.0;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "others[0].preferred_speed: must be in [0, 1000], got -1"
    );
    s.others[0].preferred_speed = 3.0;
    s.nodes[0].position.y = 500.0;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "nodes[0].position: [20.0, 500.0] lies outside the area"
    );
    s.nodes[0].position.y = f64::INFINITY;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "nodes[0].position: must be finite, got [20, inf]"
    );
}

#[test]
fn a_start_inside_a_no_fly_zone_is_named() {
    let text =
        r#"{"version": 1, "uav": {"start": [35, 60], "destination": [95, 95]}, "nodes": []}"#;
    assert_eq!(
        error(text),
        "uav.start: [35.0, 60.0] lies inside no_fly_zones[0]"
    );
    let text = minimal(r#", "others": [{"start": [50, 50], "destination": [70, 30]}]"#);
    assert_eq!(
        error(&text),
        "others[0].destination: [70.0, 30.0] lies inside no_fly_zones[1]"
    );
}

#[test]
fn every_bad_value_has_its_own_message() {
    let cases = [
        (
            r#"{"version": 2, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "version: unsupported version 2, expected 1",
        ),
        (
            r#"{"uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "scenario: missing field `version`",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5]}, "nodes": []}"#,
            "uav: missing field `destination`",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "uav.start: ",
        ),
        (
            r#"{"version": 1, "uav": {"start": "home", "destination": [95, 95]}, "nodes": []}"#,
            "uav.start: invalid type",
        ),
        (
            r#"{"version": 1, "uav": {"start": [-5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "uav.start: [-5.0, 5.0] lies outside the area",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95], "radius": 0}, "nodes": []}"#,
            "uav.radius: must be > 0, got 0",
        ),
        (
            r#"{"version": 1, "deadline_s": -1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "deadline_s: must be > 0, got -1",
        ),
        (
            r#"{"version": 1, "deadline_s": 1e9, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "deadline_s: must be at most 10000, got 1000000000",
        ),
        (
            r#"{"version": 1, "altitude": 0, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "altitude: must be > 0, got 0",
        ),
        (
            r#"{"version": 1, "area": {"min": [0, 0], "max": [0, 10]}, "uav": {"start": [0, 5], "destination": [0, 5]}, "nodes": []}"#,
            "area: min [0.0, 0.0] must be below and left of max [0.0, 10.0]",
        ),
        (
            r#"{"version": 1, "no_fly_zones": [{"polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}], "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "no_fly_zones[0]: polygon: edges 0 and 2 cross",
        ),
        (
            r#"{"version": 1, "no_fly_zones": [{"min": [10, 10]}], "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": []}"#,
            "no_fly_zones[0]: a rectangle needs both `min` and `max`",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [{"position": [120, 5], "data": 1}]}"#,
            "nodes[0].position: [120.0, 5.0] lies outside the area",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [{"position": [20, 5]}]}"#,
            "nodes[0]: missing field `data`",
        ),
        (
            r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [], "others": [{"start": [50, 50], "destination": [10, 10], "preferred_speed": -1}]}"#,
            "others[0].preferred_speed: must be in [0, 1000], got -1",
        ),
    ];
    for (text, expected) in cases {
        let msg = error(text);
        assert!(
            msg.starts_with(expected),
            "for {text}\n  got:      {msg}\n  expected: {expected}"
        );
    }
}

#[test]
fn hostile_sizes_are_refused() {
    let nodes: Vec<String> = (0..=limits::NODES)
        .map(|_| r#"{"position": [1, 1], "data": 1}"#.to_string())
        .collect();
    let text = format!(
        r#"{{"version": 1, "uav": {{"start": [5, 5], "destination": [95, 95]}}, "nodes": [{}]}}"#,
        nodes.join(",")
    );
    assert_eq!(
        error(&text),
        format!(
            "nodes: at most {} nodes, got {}",
            limits::NODES,
            limits::NODES + 1
        )
    );
}

#[test]
fn generated_scenarios_follow_the_papers_randomisation() {
    let cfg = GeneratorConfig::default();
    let mut rng = WorldRng::seed_from_u64(5);
    for _ in 0..300 {
        let s = generate(&cfg, &mut rng).unwrap();
        s.validate().unwrap();
        assert!(cfg.departure.contains(s.uav.start));
        assert!(cfg.landing.contains(s.uav.destination));
        assert!((5..=10).contains(&s.nodes.len()));
        assert!((2..=10).contains(&s.others.len()));
        for n in &s.nodes {
            assert!((1.0..=3.0).contains(&n.data));
        }
        for (i, o) in s.others.iter().enumerate() {
            assert!((o.start - s.uav.start).length() >= 10.0);
            assert!((0.5..=1.5).contains(&o.radius));
            assert!((1.0..=5.0).contains(&o.preferred_speed));
            for p in &s.others[..i] {
                assert!((o.start - p.start).length() >= o.radius + p.radius + 1.0);
            }
        }
    }
}

#[test]
fn generation_is_seeded() {
    let cfg = GeneratorConfig::default();
    let a = generate(&cfg, &mut WorldRng::seed_from_u64(9)).unwrap();
    let b = generate(&cfg, &mut WorldRng::seed_from_u64(9)).unwrap();
    let c = generate(&cfg, &mut WorldRng::seed_from_u64(10)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn impossible_generation_is_an_error() {
    let mut cfg = GeneratorConfig {
        others: crate::config::Range::new(400, 400),
        ..GeneratorConfig::default()
    };
    cfg.separation_margin = 10.0;
    let err = generate(&cfg, &mut WorldRng::seed_from_u64(1)).unwrap_err();
    assert!(matches!(err, GenerateError::Crowded { .. }), "{err}");
    // The error names the UAV that did not fit (formatted only for the error).
    let text = err.to_string();
    assert!(
        text.starts_with("could not place other UAV ")
            && text.ends_with(" attempts (the map is too crowded)"),
        "{text}"
    );
    let cfg = GeneratorConfig {
        data: crate::config::Range::new(3.0, 1.0),
        ..GeneratorConfig::default()
    };
    assert_eq!(
        generate(&cfg, &mut WorldRng::seed_from_u64(1))
            .unwrap_err()
            .to_string(),
        "generator.data: min 3 is above max 1"
    );
}

#[test]
fn random_maps_draw_separate_rectangles_clear_of_departure_and_landing() {
    let rz = crate::config::RandomZonesConfig::default();
    let cfg = GeneratorConfig {
        random_zones: Some(rz.clone()),
        ..GeneratorConfig::default()
    };
    let mut counts = [0usize; 5];
    let mut maps = Vec::new();
    for seed in 0..200 {
        let s = generate(&cfg, &mut WorldRng::seed_from_u64(seed)).unwrap();
        let rects: Vec<Rect> = s
            .no_fly_zones
            .iter()
            .map(|z| match z {
                Zone::Rect(r) => *r,
                other => panic!("a random zone is a rectangle, got {other:?}"),
            })
            .collect();
        counts[rects.len()] += 1;
        let apart = |a: &Rect, b: &Rect, gap: f64| {
            a.min.x >= b.max.x + gap
                || b.min.x >= a.max.x + gap
                || a.min.y >= b.max.y + gap
                || b.min.y >= a.max.y + gap
        };
        for (i, r) in rects.iter().enumerate() {
            let side = r.size();
            assert!((8.0..=25.0).contains(&side.x) && (8.0..=25.0).contains(&side.y));
            assert!(cfg.area.contains(r.min) && cfg.area.contains(r.max));
            assert!(apart(r, &cfg.departure, rz.gap) && apart(r, &cfg.landing, rz.gap));
            for q in &rects[i + 1..] {
                assert!(
                    apart(r, q, rz.gap),
                    "zones {r:?} and {q:?} closer than the gap"
                );
            }
        }
        // Nothing is placed inside a zone that must not be.
        let inside = |p: Vec2| s.no_fly_zones.iter().any(|z| z.contains(p));
        assert!(!inside(s.uav.start) && !inside(s.uav.destination));
        assert!(
            s.others
                .iter()
                .all(|o| !inside(o.start) && !inside(o.destination))
        );
        maps.push(s.no_fly_zones);
    }
    assert_eq!(counts[0], 0);
    assert!(
        counts[1..].iter().all(|&c| c > 20),
        "1 to 4 zones: {counts:?}"
    );
    maps.dedup();
    assert_eq!(maps.len(), 200, "every scenario has its own map");
    // Same seed, same map; without random_zones the fixed map.
    let a = generate(&cfg, &mut WorldRng::seed_from_u64(3)).unwrap();
    assert_eq!(a, generate(&cfg, &mut WorldRng::seed_from_u64(3)).unwrap());
    let fixed = generate(&GeneratorConfig::default(), &mut WorldRng::seed_from_u64(3)).unwrap();
    assert_eq!(fixed.no_fly_zones, crate::config::default_no_fly_zones());
}

#[test]
fn random_maps_with_impossible_sizes_are_errors() {
    let mut rz = crate::config::RandomZonesConfig {
        side: crate::config::Range::new(10.0, 150.0),
        ..Default::default()
    };
    let cfg = |rz: &crate::config::RandomZonesConfig| GeneratorConfig {
        random_zones: Some(rz.clone()),
        ..GeneratorConfig::default()
    };
    let err = generate(&cfg(&rz), &mut WorldRng::seed_from_u64(1)).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("generator.random_zones.side: sides must lie in (0, 100)"),
        "{err}"
    );
    rz.side = crate::config::Range::new(20.0, 10.0);
    let err = generate(&cfg(&rz), &mut WorldRng::seed_from_u64(1)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "generator.random_zones.side: min 20 is above max 10"
    );
    rz = crate::config::RandomZonesConfig {
        count: crate::config::Range::new(60, 60),
        side: crate::config::Range::new(20.0, 25.0),
        ..Default::default()
    };
    let err = generate(&cfg(&rz), &mut WorldRng::seed_from_u64(1)).unwrap_err();
    assert!(matches!(err, GenerateError::Crowded { .. }), "{err}");
}

#[test]
fn a_scenario_at_every_limit_fits_the_text_limit_and_a_longer_text_is_refused_unparsed() {
    // 64 polygon zones of 256 vertices, 200 nodes and 500 other UAVs, pretty-printed, with
    // long decimals: the largest scenario the limits allow is well under TEXT_BYTES.
    let vertex = "[12.345678901234567, 98.76543210987654]";
    let polygon = format!(
        r#"{{"polygon": [{}]}}"#,
        vec![vertex; limits::POLYGON_VERTICES].join(", ")
    );
    let zones = vec![polygon.as_str(); limits::ZONES].join(",\n    ");
    let node = r#"{"position": [12.345678901234567, 98.76543210987654], "data": 2.5}"#;
    let other = r#"{"start": [12.345678901234567, 98.76543210987654], "destination": [98.76543210987654, 12.345678901234567], "radius": 1.0, "preferred_speed": 3.0}"#;
    let text = format!(
        r#"{{"version": 1, "no_fly_zones": [{zones}], "uav": {{"start": [5, 5], "destination": [95, 95]}}, "nodes": [{}], "others": [{}]}}"#,
        vec![node; limits::NODES].join(",\n    "),
        vec![other; limits::OTHERS].join(",\n    ")
    );
    assert!(text.len() < limits::TEXT_BYTES / 2, "{} bytes", text.len());
    // A longer text is refused by its length alone (here it is not even JSON).
    let long = " ".repeat(limits::TEXT_BYTES + 1);
    assert_eq!(
        error(&long),
        format!(
            "scenario: is {} bytes long, more than the {} a scenario may have",
            limits::TEXT_BYTES + 1,
            limits::TEXT_BYTES
        )
    );
}

#[test]
fn a_team_is_read_from_uavs_and_written_back_as_it_came() {
    let text = r#"{"version": 1, "no_fly_zones": [],
        "uavs": [{"start": [5, 5], "destination": [95, 95]},
                 {"start": [10, 5], "destination": [90, 95], "radius": 1.5},
                 {"start": [15, 5], "heading": 1.0, "destination": [85, 95]}],
        "nodes": [{"position": [50, 50], "data": 2}]}"#;
    let s = Scenario::from_json(text).unwrap();
    assert_eq!(s.team_size(), 3);
    assert_eq!(s.uav.start, Vec2::new(5.0, 5.0));
    assert_eq!(s.mates[0].radius, 1.5);
    assert_eq!(s.member(2).heading, Some(1.0));
    assert_eq!(s.members().count(), 3);
    let json = s.to_json_line();
    assert!(
        json.contains("\"uavs\":[") && !json.contains("\"uav\":"),
        "{json}"
    );
    assert_eq!(Scenario::from_json(&json).unwrap(), s);
    // One UAV is written as `uav`, whichever way it came: the paper's files are unchanged.
    let one =
        r#"{"version": 1, "uavs": [{"start": [5, 5], "destination": [95, 95]}], "nodes": []}"#;
    let s = Scenario::from_json(one).unwrap();
    assert_eq!(s.team_size(), 1);
    let json = s.to_json_line();
    assert!(
        json.contains("\"uav\":{") && !json.contains("\"uavs\""),
        "{json}"
    );
}

#[test]
fn a_bad_team_is_refused_naming_the_field() {
    let member = |x: f64| format!(r#"{{"start": [{x}, 5], "destination": [95, 95]}}"#);
    let team = |members: &[String]| {
        format!(
            r#"{{"version": 1, "no_fly_zones": [{{"min": [30, 55], "max": [45, 75]}}], "uavs": [{}], "nodes": []}}"#,
            members.join(", ")
        )
    };
    let refused = |text: &str| Scenario::from_json(text).unwrap_err().to_string();
    let e = refused(&team(&[]));
    assert!(e.contains("uavs: a team needs at least one UAV"), "{e}");
    let nine: Vec<String> = (0..9).map(|i| member(5.0 + 10.0 * i as f64)).collect();
    let e = refused(&team(&nine));
    assert_eq!(e, "uavs: at most 8 UAVs in a team, got 9");
    let e = refused(&team(&[member(5.0), member(6.5)]));
    assert!(
        e.starts_with("uavs[1].start: [6.5, 5.0] is 1.50 from uavs[0]'s start"),
        "{e}"
    );
    let e = refused(&team(&[
        member(5.0),
        r#"{"start": [40, 60], "destination": [95, 95]}"#.into(),
    ]));
    assert_eq!(e, "uavs[1].start: [40.0, 60.0] lies inside no_fly_zones[0]");
    let e = refused(&team(&[
        member(5.0),
        r#"{"start": [20, 5], "destination": [95, 95], "radius": -1}"#.into(),
    ]));
    assert_eq!(e, "uavs[1].radius: must be > 0, got -1");
    let both = r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "uavs": [], "nodes": []}"#;
    assert!(refused(both).contains("not both"), "{}", refused(both));
    let neither = r#"{"version": 1, "nodes": []}"#;
    assert!(
        refused(neither).contains("missing field `uav` (or `uavs`"),
        "{}",
        refused(neither)
    );
    let typo = r#"{"version": 1, "uavs": [{"start": [5, 5], "destination": [95, 95], "radios": 1}], "nodes": []}"#;
    let e = refused(typo);
    assert!(e.starts_with("uavs[0]: unknown field `radios`"), "{e}");
}

#[test]
fn a_random_team_starts_and_lands_apart_and_the_others_keep_clear_of_every_start() {
    let cfg = GeneratorConfig {
        team: crate::config::Range::new(2, 4),
        ..GeneratorConfig::default()
    };
    let mut sizes = std::collections::BTreeSet::new();
    for m in 0..40 {
        let s = generate(&cfg, &mut crate::rng::stream(11, m)).unwrap();
        s.validate().unwrap();
        let k = s.team_size();
        assert!((2..=4).contains(&k), "{k}");
        sizes.insert(k);
        let members: Vec<_> = s.members().collect();
        for (i, a) in members.iter().enumerate() {
            assert!(cfg.departure.contains(a.start) && cfg.landing.contains(a.destination));
            for b in &members[..i] {
                assert!((a.start - b.start).length() >= 3.0 * cfg.uav_radius);
                assert!((a.destination - b.destination).length() >= 3.0 * cfg.uav_radius);
            }
            for o in &s.others {
                assert!((o.start - a.start).length() >= cfg.clear_start_radius);
            }
        }
    }
    assert_eq!(sizes.len(), 3, "every size of 2..=4 drawn: {sizes:?}");
    // A team of one draws nothing more: the paper's missions are unchanged.
    let one = generate(&GeneratorConfig::default(), &mut crate::rng::stream(11, 0)).unwrap();
    assert_eq!(one.team_size(), 1);
    let bad = GeneratorConfig {
        team: crate::config::Range::new(0, 3),
        ..GeneratorConfig::default()
    };
    let e = generate(&bad, &mut crate::rng::stream(11, 0)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "generator.team: a team has 1 to 8 UAVs, got 0..=3"
    );
}
