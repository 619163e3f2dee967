//! Errors in the page's words: a scenario field path becomes the object as the page names it
//! ("other UAV 3's destination", "node 2", "no-fly zone 1"), coordinates are rounded to one
//! decimal, and the message says what to do. The raw `path: reason` form (what the CLI prints)
//! is kept for anything not recognised.

use uav_core::scenario::ScenarioError;

/// The page's name for a field path, e.g. `others[2].destination` → "other UAV 3's
/// destination"; `None` for paths the page has no name for.
pub fn object_name(path: &str) -> Option<String> {
    let (head, field) = path.split_once('.').unwrap_or((path, ""));
    let (list, index) = match head.split_once('[') {
        Some((list, rest)) => (list, rest.strip_suffix(']')?.parse::<usize>().ok()? + 1),
        None => (head, 0),
    };
    let name = match (list, field) {
        ("uav", "start") => "the UAV's start".to_string(),
        ("uav", "destination") => "the UAV's destination".to_string(),
        ("nodes", "" | "position") => format!("node {index}"),
        ("nodes", "data") => format!("node {index}'s data"),
        ("others", "start") => format!("other UAV {index}"),
        ("others", "destination") => format!("other UAV {index}'s destination"),
        ("others", "radius") => format!("other UAV {index}'s radius"),
        ("others", "preferred_speed") => format!("other UAV {index}'s speed"),
        ("no_fly_zones", _) if index > 0 => format!("no-fly zone {index}"),
        _ => return None,
    };
    Some(name)
}

/// Rewrites the reason: `[56.04927976798757, 38.71244471352353]` → `(56.0, 38.7)`,
/// `no_fly_zones[2]` → `no-fly zone 3`.
fn plain_reason(reason: &str) -> String {
    let mut out = String::new();
    let mut rest = reason;
    while let Some(start) = rest.find(['[', 'n']) {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        if let Some(after) = tail.strip_prefix("no_fly_zones[")
            && let Some((i, after)) = after.split_once(']')
            && let Ok(i) = i.parse::<usize>()
        {
            out.push_str(&format!("no-fly zone {}", i + 1));
            rest = after;
            continue;
        }
        if let Some(after) = tail.strip_prefix('[')
            && let Some((inner, after)) = after.split_once(']')
            && let Some((x, y)) = inner.split_once(',')
            && let (Ok(x), Ok(y)) = (x.trim().parse::<f64>(), y.trim().parse::<f64>())
        {
            out.push_str(&format!("({x:.1}, {y:.1})"));
            rest = after;
            continue;
        }
        out.push_str(&tail[..1]);
        rest = &tail[1..];
    }
    out.push_str(rest);
    out
}

/// What to do about a reason.
fn advice(reason: &str) -> &'static str {
    if reason.contains("inside no_fly_zones") {
        " Move it out of the zone first, or put the zone elsewhere."
    } else if reason.contains("outside the area") {
        " Keep it inside the map."
    } else if reason.contains("must be > 0") {
        " Enter a positive number."
    } else {
        ""
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// A refused edit or a bad file in the page's words. `context` says where it came from
/// ("share link", a file name), or is empty for an edit on the map (whose points are not
/// there yet: "would lie").
pub fn plain_error(context: &str, e: &ScenarioError) -> String {
    let text = match e {
        ScenarioError::Field { path, message } => match object_name(path) {
            Some(name) => {
                let sentence = match message.strip_prefix('[').and_then(|m| m.split_once("] ")) {
                    // "[x, y] lies inside no_fly_zones[2]"
                    Some((point, predicate)) => {
                        let predicate = if context.is_empty() {
                            predicate.replacen("lies ", "would lie ", 1)
                        } else {
                            predicate.to_string()
                        };
                        format!(
                            "{name} at {} {}.",
                            plain_reason(&format!("[{point}]")),
                            plain_reason(&predicate)
                        )
                    }
                    None => format!("{name}: {}.", plain_reason(message)),
                };
                capitalised(&sentence) + advice(message)
            }
            None => format!("{path}: {message}"),
        },
        other => other.to_string(),
    };
    // Rounding a hostile number to one decimal writes all its digits: clip again.
    let text = uav_core::clip::clip(&text);
    if context.is_empty() {
        text
    } else {
        format!("{context}: {text}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::scenario::Scenario;

    fn field(path: &str, message: &str) -> ScenarioError {
        ScenarioError::Field {
            path: path.into(),
            message: message.into(),
        }
    }

    #[test]
    fn names_follow_the_page() {
        assert_eq!(
            object_name("others[0].destination").as_deref(),
            Some("other UAV 1's destination")
        );
        assert_eq!(object_name("nodes[1]").as_deref(), Some("node 2"));
        assert_eq!(
            object_name("nodes[3].data").as_deref(),
            Some("node 4's data")
        );
        assert_eq!(object_name("uav.start").as_deref(), Some("the UAV's start"));
        assert_eq!(
            object_name("no_fly_zones[2]").as_deref(),
            Some("no-fly zone 3")
        );
        assert_eq!(object_name("deadline_s"), None);
        assert_eq!(object_name("nodes[x]"), None);
    }

    #[test]
    fn a_refused_edit_reads_plainly() {
        let e = field(
            "others[0].destination",
            "[56.04927976798757, 38.71244471352353] lies inside no_fly_zones[2]",
        );
        assert_eq!(
            plain_error("", &e),
            "Other UAV 1's destination at (56.0, 38.7) would lie inside no-fly zone 3. \
             Move it out of the zone first, or put the zone elsewhere."
        );
    }

    #[test]
    fn files_and_links_keep_their_context() {
        let e = field("nodes[0].data", "must be > 0, got -3");
        assert_eq!(
            plain_error("share link", &e),
            "share link: Node 1's data: must be > 0, got -3. Enter a positive number."
        );
        let outside = field("uav.start", "[-1.26, 5] lies outside the area");
        assert_eq!(
            plain_error("s.json", &outside),
            "s.json: The UAV's start at (-1.3, 5.0) lies outside the area. Keep it inside the map."
        );
        let unknown = field("deadline_s", "must be > 0, got -1");
        assert_eq!(plain_error("", &unknown), "deadline_s: must be > 0, got -1");
        // A real validation error goes through the same path.
        let real = Scenario::from_json(
            r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [{"position": [1, 1], "data": -3}]}"#,
        )
        .unwrap_err();
        assert!(plain_error("share link", &real).starts_with("share link: Node 1's data"));
    }
}
