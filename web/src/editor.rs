//! Editing a scenario with the mouse: what is under the pointer, dragging it, adding and
//! deleting things. Every edit goes through [`Scenario::validate`]: an edit that would make the
//! scenario invalid (a start inside a no-fly zone, say) is refused with the reason, and the
//! scenario stays as it was.

use uav_core::geometry::{Rect, Vec2, Zone};
use uav_core::scenario::{NodeSpec, OtherSpec, Scenario};

/// Something on the map that can be selected and dragged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entity {
    /// The typical UAV's start.
    Start,
    /// The typical UAV's destination.
    Destination,
    /// A harvesting team mate's start (`mates[i]`: member i + 2 in the panel).
    Mate(usize),
    /// A team mate's destination.
    MateDestination(usize),
    /// An IoT node.
    Node(usize),
    /// Another UAV's start.
    Other(usize),
    /// Another UAV's first destination.
    OtherDestination(usize),
    /// A no-fly zone.
    Zone(usize),
}

impl Entity {
    /// A name for the panel.
    pub fn describe(&self) -> String {
        match self {
            Entity::Start => "the UAV's start".into(),
            Entity::Destination => "the UAV's destination".into(),
            Entity::Mate(i) => format!("harvester {}'s start", i + 2),
            Entity::MateDestination(i) => format!("harvester {}'s destination", i + 2),
            Entity::Node(i) => format!("node {}", i + 1),
            Entity::Other(i) => format!("other UAV {}", i + 1),
            Entity::OtherDestination(i) => format!("other UAV {}'s destination", i + 1),
            Entity::Zone(i) => format!("no-fly zone {}", i + 1),
        }
    }
}

/// The entity under `p` (world units), within `tolerance`; points before zones, the nearest
/// point first.
pub fn hit_test(s: &Scenario, p: Vec2, tolerance: f64) -> Option<Entity> {
    let mut best: Option<(f64, Entity)> = None;
    let mut consider = |q: Vec2, e: Entity| {
        let d = (q - p).length();
        if d <= tolerance && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, e));
        }
    };
    consider(s.uav.start, Entity::Start);
    consider(s.uav.destination, Entity::Destination);
    for (i, m) in s.mates.iter().enumerate() {
        consider(m.start, Entity::Mate(i));
        consider(m.destination, Entity::MateDestination(i));
    }
    for (i, n) in s.nodes.iter().enumerate() {
        consider(n.position, Entity::Node(i));
    }
    for (i, o) in s.others.iter().enumerate() {
        consider(o.start, Entity::Other(i));
        consider(o.destination, Entity::OtherDestination(i));
    }
    if let Some((_, e)) = best {
        return Some(e);
    }
    s.no_fly_zones
        .iter()
        .rposition(|z| z.contains(p))
        .map(Entity::Zone)
}

/// The anchor point of an entity (a zone's lower-left bound).
pub fn anchor(s: &Scenario, e: Entity) -> Option<Vec2> {
    Some(match e {
        Entity::Start => s.uav.start,
        Entity::Destination => s.uav.destination,
        Entity::Mate(i) => s.mates.get(i)?.start,
        Entity::MateDestination(i) => s.mates.get(i)?.destination,
        Entity::Node(i) => s.nodes.get(i)?.position,
        Entity::Other(i) => s.others.get(i)?.start,
        Entity::OtherDestination(i) => s.others.get(i)?.destination,
        Entity::Zone(i) => s.no_fly_zones.get(i)?.bounds().min,
    })
}

/// Clamps a point into the area.
fn clamp(area: &Rect, p: Vec2) -> Vec2 {
    p.clamp(area.min, area.max)
}

/// Applies `edit` to a copy of `s`; returns the copy if it validates, else the reason.
pub fn try_edit(s: &Scenario, edit: impl FnOnce(&mut Scenario)) -> Result<Scenario, String> {
    let mut next = s.clone();
    edit(&mut next);
    next.validate()
        .map_err(|e| crate::plain::plain_error("", &e))?;
    Ok(next)
}

/// Moves `e` so that its anchor is at `to` (clamped into the area).
pub fn move_to(s: &Scenario, e: Entity, to: Vec2) -> Result<Scenario, String> {
    let to = clamp(&s.area, to);
    try_edit(s, |n| match e {
        Entity::Start => n.uav.start = to,
        Entity::Destination => n.uav.destination = to,
        Entity::Mate(i) => {
            if let Some(x) = n.mates.get_mut(i) {
                x.start = to;
            }
        }
        Entity::MateDestination(i) => {
            if let Some(x) = n.mates.get_mut(i) {
                x.destination = to;
            }
        }
        Entity::Node(i) => {
            if let Some(x) = n.nodes.get_mut(i) {
                x.position = to;
            }
        }
        Entity::Other(i) => {
            if let Some(x) = n.others.get_mut(i) {
                x.start = to;
            }
        }
        Entity::OtherDestination(i) => {
            if let Some(x) = n.others.get_mut(i) {
                x.destination = to;
            }
        }
        Entity::Zone(i) => {
            if let Some(z) = n.no_fly_zones.get_mut(i) {
                let offset = to - z.bounds().min;
                *z = z.translated(offset);
            }
        }
    })
}

/// Adds a node with `data` units at `p`.
pub fn add_node(s: &Scenario, p: Vec2, data: f64) -> Result<Scenario, String> {
    let p = clamp(&s.area, p);
    try_edit(s, |n| n.nodes.push(NodeSpec { position: p, data }))
}

/// Adds a harvesting team mate starting at `p` (a team has at most
/// [`uav_core::radio::MAX_TEAM`] members): its destination is the first free point, 4 units
/// apart, on rings around the typical UAV's, at least 4 from every member's, so that members
/// land apart; its radius is the typical UAV's.
pub fn add_harvester(s: &Scenario, p: Vec2) -> Result<Scenario, String> {
    if s.team_size() >= uav_core::radio::MAX_TEAM {
        return Err(format!(
            "a team has at most {} harvesting UAVs",
            uav_core::radio::MAX_TEAM
        ));
    }
    let p = clamp(&s.area, p);
    let taken: Vec<Vec2> = s.members().map(|u| u.destination).collect();
    let free = |q: Vec2| {
        s.area.contains(q)
            && !s.no_fly_zones.iter().any(|z| z.contains(q))
            && taken.iter().all(|t| (*t - q).length() >= 4.0 - 1e-9)
    };
    let centre = s.uav.destination;
    let destination = (1..=12)
        .flat_map(|ring| {
            let r = 4.0 * ring as f64;
            let k = 6 * ring;
            (0..k).map(move |j| {
                centre + r * uav_core::geometry::unit(j as f64 * std::f64::consts::TAU / k as f64)
            })
        })
        .find(|q| free(*q))
        .ok_or("no free destination for another harvester near the landing point")?;
    let mut mate = s.uav.clone();
    mate.start = p;
    mate.destination = destination;
    mate.heading = None;
    try_edit(s, |n| n.mates.push(mate))
}

/// Adds another UAV at `p` heading to the mirror point of `p` across the area's centre.
pub fn add_other(s: &Scenario, p: Vec2) -> Result<Scenario, String> {
    let p = clamp(&s.area, p);
    let centre = (s.area.min + s.area.max) / 2.0;
    let mut dest = clamp(&s.area, 2.0 * centre - p);
    if s.no_fly_zones.iter().any(|z| z.contains(dest)) {
        dest = s.uav.start;
    }
    try_edit(s, |n| {
        n.others.push(OtherSpec {
            start: p,
            destination: dest,
            radius: 1.0,
            preferred_speed: 3.0,
        })
    })
}

/// Adds a rectangular no-fly zone spanning the corners `a` and `b`.
pub fn add_zone(s: &Scenario, a: Vec2, b: Vec2) -> Result<Scenario, String> {
    let (a, b) = (clamp(&s.area, a), clamp(&s.area, b));
    let (min, max) = (a.min(b), a.max(b));
    if max.x - min.x < 1.0 || max.y - min.y < 1.0 {
        return Err("a no-fly zone needs to be at least 1 × 1".into());
    }
    try_edit(s, |n| n.no_fly_zones.push(Zone::Rect(Rect::new(min, max))))
}

/// A fix for a refused zone: the other UAVs' destinations and nodes that the new zone would
/// cover, moved to the nearest free point just outside it. `None` when that does not make the
/// mission valid (the typical UAV's start or destination, or another UAV's start, is covered:
/// those are not moved for the user).
pub fn zone_fix(s: &Scenario, a: Vec2, b: Vec2) -> Option<(String, Scenario)> {
    let (a, b) = (clamp(&s.area, a), clamp(&s.area, b));
    let zone = Rect::new(a.min(b), a.max(b));
    let mut next = s.clone();
    next.no_fly_zones.push(Zone::Rect(zone));
    let mut moved = Vec::new();
    let free =
        |n: &Scenario, p: Vec2| n.area.contains(p) && !n.no_fly_zones.iter().any(|z| z.contains(p));
    let outside = |n: &Scenario, p: Vec2| -> Option<Vec2> {
        // The nearest of the four points just past each side, that is free.
        let margin = 1.0;
        let candidates = [
            Vec2::new(zone.min.x - margin, p.y),
            Vec2::new(zone.max.x + margin, p.y),
            Vec2::new(p.x, zone.min.y - margin),
            Vec2::new(p.x, zone.max.y + margin),
        ];
        candidates
            .into_iter()
            .filter(|&q| free(n, q))
            .min_by(|q, r| (*q - p).length().total_cmp(&(*r - p).length()))
    };
    for i in 0..next.others.len() {
        let d = next.others[i].destination;
        if zone.contains(d) {
            next.others[i].destination = outside(&next, d)?;
            moved.push(Entity::OtherDestination(i).describe());
        }
    }
    for i in 0..next.nodes.len() {
        let p = next.nodes[i].position;
        if zone.contains(p) {
            next.nodes[i].position = outside(&next, p)?;
            moved.push(Entity::Node(i).describe());
        }
    }
    if moved.is_empty() || next.validate().is_err() {
        return None;
    }
    Some((format!("Move {} out of the zone", moved.join(", ")), next))
}

/// Deletes `e` (the start and destination cannot be deleted).
pub fn delete(s: &Scenario, e: Entity) -> Result<Scenario, String> {
    match e {
        Entity::Start | Entity::Destination => {
            Err("the UAV needs a start and a destination".into())
        }
        Entity::Mate(i) | Entity::MateDestination(i) => try_edit(s, |n| {
            if i < n.mates.len() {
                n.mates.remove(i);
            }
        }),
        Entity::Node(i) => try_edit(s, |n| {
            if i < n.nodes.len() {
                n.nodes.remove(i);
            }
        }),
        Entity::Other(i) | Entity::OtherDestination(i) => try_edit(s, |n| {
            if i < n.others.len() {
                n.others.remove(i);
            }
        }),
        Entity::Zone(i) => try_edit(s, |n| {
            if i < n.no_fly_zones.len() {
                n.no_fly_zones.remove(i);
            }
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::config::GeneratorConfig;
    use uav_core::rng::stream;
    use uav_core::scenario::generate;

    fn scenario() -> Scenario {
        generate(&GeneratorConfig::default(), &mut stream(3, 0)).unwrap()
    }

    #[test]
    fn hit_test_prefers_the_nearest_point_then_zones() {
        let s = scenario();
        assert_eq!(
            hit_test(&s, s.uav.start + Vec2::new(0.5, 0.0), 2.0),
            Some(Entity::Start)
        );
        assert_eq!(
            hit_test(&s, s.nodes[2].position, 2.0),
            Some(Entity::Node(2))
        );
        assert_eq!(
            hit_test(&s, Vec2::new(37.0, 65.0), 0.1),
            Some(Entity::Zone(0))
        );
        assert_eq!(hit_test(&s, Vec2::new(50.0, -20.0), 2.0), None);
    }

    #[test]
    fn moves_are_validated_and_clamped() {
        let s = scenario();
        let moved = move_to(&s, Entity::Node(0), Vec2::new(150.0, 50.0)).unwrap();
        assert_eq!(moved.nodes[0].position, Vec2::new(100.0, 50.0));
        // Into a zone: refused with the reason, the scenario untouched.
        let err = move_to(&s, Entity::Start, Vec2::new(40.0, 60.0)).unwrap_err();
        assert!(
            err.starts_with("The UAV's start at (40.0, 60.0) would lie inside no-fly zone 1."),
            "{err}"
        );
        // A zone moved onto the start is refused too.
        let zone_err = move_to(&s, Entity::Zone(0), s.uav.start - Vec2::splat(1.0)).unwrap_err();
        assert!(
            zone_err.contains("would lie inside no-fly zone 1"),
            "{zone_err}"
        );
        let mut open = s.clone();
        open.others.clear();
        let z = move_to(&open, Entity::Zone(1), Vec2::new(50.0, 10.0)).unwrap();
        assert_eq!(z.no_fly_zones[1].bounds().min, Vec2::new(50.0, 10.0));
    }

    #[test]
    fn a_zone_over_a_destination_is_refused_with_a_fix() {
        let mut s = scenario();
        s.others.truncate(1);
        s.others[0].destination = Vec2::new(50.0, 50.0);
        s.nodes
            .retain(|n| (n.position - Vec2::new(50.0, 50.0)).length() > 8.0);
        let (a, b) = (Vec2::new(45.0, 45.0), Vec2::new(56.0, 53.0));
        let err = add_zone(&s, a, b).unwrap_err();
        assert!(
            err.starts_with(
                "Other UAV 1's destination at (50.0, 50.0) would lie inside no-fly zone 3."
            ),
            "{err}"
        );
        let (label, fixed) = zone_fix(&s, a, b).unwrap();
        assert_eq!(label, "Move other UAV 1's destination out of the zone");
        assert_eq!(fixed.no_fly_zones.len(), s.no_fly_zones.len() + 1);
        // The nearest side: x = 45 is 5 away, y = 53 is 3 away, so it goes to y = 54.
        assert_eq!(fixed.others[0].destination, Vec2::new(50.0, 54.0));
        fixed.validate().unwrap();
        // Over the UAV's start: no fix is offered.
        let start = s.uav.start;
        assert!(zone_fix(&s, start - Vec2::splat(2.0), start + Vec2::splat(2.0)).is_none());
    }

    #[test]
    fn adding_and_deleting() {
        let s = scenario();
        let n = s.nodes.len();
        let s2 = add_node(&s, Vec2::new(50.0, 50.0), 2.0).unwrap();
        assert_eq!(s2.nodes.len(), n + 1);
        let s3 = delete(&s2, Entity::Node(n)).unwrap();
        assert_eq!(s3, s);
        assert!(add_node(&s, Vec2::new(50.0, 50.0), -1.0).is_err());
        let s4 = add_other(&s, Vec2::new(20.0, 80.0)).unwrap();
        assert_eq!(s4.others.len(), s.others.len() + 1);
        assert!(add_zone(&s, Vec2::new(80.0, 50.0), Vec2::new(80.5, 60.0)).is_err());
        let s5 = add_zone(&s, Vec2::new(90.0, 40.0), Vec2::new(80.0, 50.0)).unwrap();
        assert_eq!(s5.no_fly_zones.len(), 3);
        assert!(delete(&s, Entity::Start).is_err());
    }

    #[test]
    fn harvesters_are_added_landing_apart_dragged_and_deleted_up_to_eight() {
        let mut s = scenario();
        let start = s.uav.start;
        for k in 1..8 {
            let p = start + Vec2::new(3.0 * k as f64, 0.0);
            s = add_harvester(&s, p).unwrap_or_else(|e| panic!("harvester {}: {e}", k + 1));
            assert_eq!(s.team_size(), k + 1);
        }
        let dests: Vec<Vec2> = s.members().map(|u| u.destination).collect();
        for (i, a) in dests.iter().enumerate() {
            for b in &dests[..i] {
                assert!((*a - *b).length() >= 4.0 - 1e-9, "{a} {b}");
            }
        }
        let e = add_harvester(&s, start + Vec2::new(0.0, 30.0)).unwrap_err();
        assert!(e.contains("at most 8"), "{e}");
        // On top of the typical UAV: the starts would touch.
        let mut one = scenario();
        assert!(add_harvester(&one, one.uav.start).is_err());
        one = add_harvester(&one, start + Vec2::new(0.0, 5.0)).unwrap();
        assert_eq!(
            hit_test(&one, start + Vec2::new(0.0, 5.0), 1.0),
            Some(Entity::Mate(0))
        );
        let dest = one.mates[0].destination;
        assert_eq!(hit_test(&one, dest, 0.5), Some(Entity::MateDestination(0)));
        let moved = move_to(&one, Entity::MateDestination(0), dest - Vec2::new(5.0, 0.0)).unwrap();
        assert_eq!(moved.mates[0].destination, dest - Vec2::new(5.0, 0.0));
        let back = delete(&moved, Entity::Mate(0)).unwrap();
        assert_eq!(back.team_size(), 1);
    }
}
