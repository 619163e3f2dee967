//! Share links (`uav_core::scenario::share`: the scenario file, base64url-encoded in the URL's
//! fragment, `#s=...`), with a scenario's refusal in the page's words (`crate::plain`).

use uav_core::scenario::Scenario;
use uav_core::scenario::share::ShareError;
pub use uav_core::scenario::share::{KEY, MAX_LEN, encode};

/// Decodes a fragment (with or without the leading `#`), a scenario's refusal in the page's
/// words. `Ok(None)` when it holds no scenario at all.
pub fn decode(fragment: &str) -> Result<Option<Scenario>, String> {
    uav_core::scenario::share::decode(fragment).map_err(|e| match e {
        ShareError::Scenario(e) => crate::plain::plain_error("share link", &e),
        other => other.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine as _;
    use base64::engine::general_purpose::URL_SAFE_NO_PAD;
    use uav_core::config::GeneratorConfig;
    use uav_core::rng::stream;
    use uav_core::scenario::generate;

    #[test]
    fn links_round_trip() {
        let s = generate(&GeneratorConfig::default(), &mut stream(8, 0)).unwrap();
        let f = encode(&s);
        assert!(f.starts_with("s="));
        assert!(!f.contains(['+', '/', '#', '&']));
        assert_eq!(decode(&f).unwrap(), Some(s.clone()));
        assert_eq!(decode(&format!("#{f}")).unwrap(), Some(s.clone()));
        assert_eq!(decode(&format!("#view=2&{f}")).unwrap(), Some(s));
        assert_eq!(decode("").unwrap(), None);
        assert_eq!(decode("#other=1").unwrap(), None);
        // A team's mission travels whole: every member (`uavs`).
        let g = GeneratorConfig {
            team: uav_core::config::Range::new(4, 4),
            ..GeneratorConfig::default()
        };
        let team = generate(&g, &mut stream(8, 1)).unwrap();
        let back = decode(&encode(&team)).unwrap().unwrap();
        assert_eq!(back.team_size(), 4);
        assert_eq!(back, team);
    }

    #[test]
    fn hostile_links_name_the_problem() {
        assert!(
            decode("#s=%%%")
                .unwrap_err()
                .starts_with("share link: not a valid encoding")
        );
        let not_utf8 = URL_SAFE_NO_PAD.encode([0xff, 0xfe, 0x00]);
        assert_eq!(
            decode(&format!("#s={not_utf8}")).unwrap_err(),
            "share link: the scenario is not UTF-8 text"
        );
        let bad = URL_SAFE_NO_PAD.encode(r#"{"version": 1, "uav": {"start": [5, 5], "destination": [95, 95]}, "nodes": [{"position": [1, 1], "data": -3}]}"#);
        assert_eq!(
            decode(&format!("#s={bad}")).unwrap_err(),
            "share link: Node 1's data: must be > 0, got -3. Enter a positive number."
        );
        let huge = "A".repeat(MAX_LEN + 1);
        assert!(
            decode(&format!("#s={huge}"))
                .unwrap_err()
                .contains("more than")
        );
        let json = URL_SAFE_NO_PAD.encode("{\"version\": 1");
        assert!(
            decode(&format!("#s={json}"))
                .unwrap_err()
                .starts_with("share link: scenario is not valid JSON")
        );
    }
}
