#[test]
fn unit_gives_the_bits_of_cos_and_sin() {
    use rand::{RngExt, SeedableRng};
    let mut rng = crate::rng::WorldRng::seed_from_u64(3);
    let check = |t: f64| {
        let u = super::unit(t);
        assert_eq!(
            (u.x.to_bits(), u.y.to_bits()),
            (libm::cos(t).to_bits(), libm::sin(t).to_bits()),
            "θ = {t:e}"
        );
    };
    for t in [
        0.0,
        -0.0,
        1e-300,
        1e-9,
        1.05e-8,
        1.4e-8,
        1.5e-8,
        std::f64::consts::FRAC_PI_4,
    ] {
        check(t);
        check(-t);
    }
    let edge = super::SINCOS_AGREES_FROM;
    for k in -1000..1000 {
        check(edge * (1.0 + k as f64 * 1e-6));
    }
    for _ in 0..200_000 {
        let scale = 10f64.powi(rng.random_range(-9..4));
        check(rng.random_range(-1.0..1.0) * scale);
    }
    check(1e300);
    for t in [f64::INFINITY, f64::NAN] {
        let u = super::unit(t);
        assert!(u.x.is_nan() && u.y.is_nan() && libm::cos(t).is_nan());
    }
}

use super::*;

#[test]
fn wrap_angle_stays_in_half_open_interval() {
    for k in -20..=20 {
        let a = k as f64 * 0.7;
        let w = wrap_angle(a);
        assert!(w > -PI && w <= PI, "{a} -> {w}");
        assert!((libm::cos(w) - libm::cos(a)).abs() < 1e-9);
    }
    assert_eq!(wrap_angle(PI), PI);
    assert_eq!(wrap_angle(-PI), PI);
    assert_eq!(wrap_angle(0.0), 0.0);
}

#[test]
fn closest_approach_of_head_on_discs() {
    // Two points 10 apart closing at 4 per s meet after 2.5 s.
    let (d, t) = closest_approach(Vec2::new(10.0, 0.0), Vec2::new(-4.0, 0.0), 5.0);
    assert!(d.abs() < 1e-12);
    assert!((t - 2.5).abs() < 1e-12);
    // Clamped to the interval: after 1 s they are still 6 apart.
    let (d, t) = closest_approach(Vec2::new(10.0, 0.0), Vec2::new(-4.0, 0.0), 1.0);
    assert!((d - 6.0).abs() < 1e-12 && t == 1.0);
    // Passing with an offset of 3: the minimum is 3.
    let (d, _) = closest_approach(Vec2::new(10.0, 3.0), Vec2::new(-4.0, 0.0), 5.0);
    assert!((d - 3.0).abs() < 1e-12);
    // Moving apart: the minimum is at t = 0.
    let (d, t) = closest_approach(Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), 5.0);
    assert!((d - 2f64.sqrt()).abs() < 1e-12 && t == 0.0);
}

#[test]
fn first_time_within_solves_the_entry_time() {
    let t = first_time_within(
        Vec2::ZERO,
        Vec2::new(5.0, 0.0),
        Vec2::new(4.0, 0.0),
        1.0,
        1.0,
    );
    assert!((t.unwrap() - 0.6).abs() < 1e-12);
    assert_eq!(
        first_time_within(
            Vec2::ZERO,
            Vec2::new(5.0, 0.0),
            Vec2::new(4.0, 2.0),
            1.0,
            1.0
        ),
        None
    );
    assert_eq!(
        first_time_within(
            Vec2::ZERO,
            Vec2::new(1.0, 0.0),
            Vec2::new(4.0, 0.0),
            1.0,
            1.0
        ),
        None
    );
    assert_eq!(
        first_time_within(Vec2::ZERO, Vec2::ZERO, Vec2::new(0.5, 0.0), 1.0, 1.0),
        Some(0.0)
    );
}

#[test]
fn polygon_orientation_is_normalised_and_tested() {
    let cw = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, 2.0),
        Vec2::new(2.0, 2.0),
        Vec2::new(2.0, 0.0),
    ];
    let p = Polygon::new(cw).unwrap();
    assert!(signed_area(p.vertices()) > 0.0);
    assert!(p.contains(Vec2::new(1.0, 1.0)));
    assert!(!p.contains(Vec2::new(3.0, 1.0)));
    let bow = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0, 2.0),
        Vec2::new(2.0, 0.0),
        Vec2::new(0.0, 2.0),
    ];
    assert_eq!(Polygon::new(bow), Err(PolygonError::SelfIntersecting(0, 2)));
    let line = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(2.0, 2.0),
    ];
    assert_eq!(Polygon::new(line), Err(PolygonError::Degenerate));
    assert_eq!(
        Polygon::new(vec![Vec2::ZERO]),
        Err(PolygonError::TooFewVertices(1))
    );
}

#[test]
fn rays_hit_zones_and_leave_the_area() {
    let zone = Zone::Rect(Rect::new(Vec2::new(10.0, -1.0), Vec2::new(12.0, 1.0)));
    assert!((zone.ray_distance(Vec2::ZERO, Vec2::X).unwrap() - 10.0).abs() < 1e-12);
    assert_eq!(zone.ray_distance(Vec2::ZERO, Vec2::Y), None);
    assert_eq!(zone.ray_distance(Vec2::new(11.0, 0.0), Vec2::Y), Some(0.0));
    // A polygon's closing edge (last vertex to first) counts like the others: this ray
    // enters through the edge from (0, 4) back to (0, 0), and leaves at t = 5.
    let tri = Zone::Polygon(
        Polygon::new(vec![Vec2::ZERO, Vec2::new(4.0, 0.0), Vec2::new(0.0, 4.0)]).unwrap(),
    );
    assert_eq!(tri.ray_distance(Vec2::new(-2.0, 1.0), Vec2::X), Some(2.0));
    assert_eq!(tri.ray_distance(Vec2::new(-2.0, 5.0), Vec2::X), None);
    let area = Rect::new(Vec2::ZERO, Vec2::splat(100.0));
    assert!((area.exit_distance(Vec2::new(90.0, 50.0), Vec2::X) - 10.0).abs() < 1e-12);
    let diag = Vec2::new(1.0, 1.0).normalize();
    assert!((area.exit_distance(Vec2::new(95.0, 90.0), diag) - 5.0 * 2f64.sqrt()).abs() < 1e-9);
    assert_eq!(area.exit_distance(Vec2::new(-1.0, 50.0), Vec2::X), 0.0);
}

#[test]
fn zone_specs_round_trip_and_reject_nonsense() {
    let rect: Zone = serde_json::from_str(r#"{"min": [30, 55], "max": [45, 75]}"#).unwrap();
    assert!(rect.contains(Vec2::new(40.0, 60.0)));
    let json = serde_json::to_string(&rect).unwrap();
    assert_eq!(json, r#"{"min":[30.0,55.0],"max":[45.0,75.0]}"#);
    let tri: Zone = serde_json::from_str(r#"{"polygon": [[60, 20], [75, 20], [75, 40]]}"#).unwrap();
    assert!(tri.contains(Vec2::new(70.0, 22.0)));
    for bad in [
        r#"{"min": [1, 1]}"#,
        r#"{"min": [5, 5], "max": [1, 9]}"#,
        r#"{}"#,
        r#"{"min": [0, 0], "max": [1, 1], "polygon": [[0, 0], [1, 0], [0, 1]]}"#,
        r#"{"polygon": [[0, 0], [1, 0]]}"#,
        r#"{"center": [0, 0]}"#,
    ] {
        assert!(serde_json::from_str::<Zone>(bad).is_err(), "{bad}");
    }
}

#[test]
fn two_points_that_each_stop_come_as_close_as_their_hovering_allows() {
    // a flies +x at 1 for 0.5 s, b flies −x at 1 for 1 s from 3 units away: 3 → 2 by 0.5 s,
    // then b alone closes to 1.5 by 1 s, then both hover.
    let a = (Vec2::new(1.0, 0.0), 0.5);
    let b = (Vec2::new(-1.0, 0.0), 1.0);
    let d = closest_approach_both_stopping(Vec2::new(3.0, 0.0), a, b, 2.0);
    assert!((d - 1.5).abs() < 1e-12, "{d}");
    // The same seen from b, and a point that never stops is closest_approach_stopping's case.
    let d_ba = closest_approach_both_stopping(Vec2::new(-3.0, 0.0), b, a, 2.0);
    assert!((d_ba - 1.5).abs() < 1e-12, "{d_ba}");
    let never = (Vec2::new(0.0, 1.0), 2.0);
    let one = closest_approach_both_stopping(Vec2::new(2.0, -1.0), a, never, 2.0);
    let twin = closest_approach_stopping(Vec2::new(2.0, -1.0), never.0, a.0, a.1, 2.0);
    assert!((one - twin).abs() < 1e-12, "{one} {twin}");
}
