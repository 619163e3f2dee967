//! Share links: the scenario file, base64url-encoded in a URL's fragment (`#s=...`), so a link
//! carries the whole mission and nothing is sent to a server. Decoding checks the size, the
//! encoding, the text and then the scenario itself, and each failure says which it was (the app
//! words a scenario's refusal for the page, `skyharvest_web::share`).

use base64::Engine as _;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;

use super::{Scenario, ScenarioError};

/// The fragment key.
pub const KEY: &str = "s=";
/// Longest encoded scenario accepted, in characters (a scenario with every limit maxed out is
/// far smaller); a longer one is refused before it is decoded.
pub const MAX_LEN: usize = 200_000;

/// Why a share link holds no usable scenario.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShareError {
    /// Longer than [`MAX_LEN`].
    #[error("share link: the scenario is {len} characters long, more than the {MAX_LEN} accepted")]
    TooLong {
        /// Its length.
        len: usize,
    },
    /// Not base64url.
    #[error("share link: not a valid encoding ({0})")]
    Encoding(String),
    /// The bytes are not UTF-8.
    #[error("share link: the scenario is not UTF-8 text")]
    NotUtf8,
    /// The text is not a valid scenario.
    #[error("share link: {0}")]
    Scenario(ScenarioError),
}

/// The fragment (without `#`) that encodes `s`.
pub fn encode(s: &Scenario) -> String {
    format!("{KEY}{}", URL_SAFE_NO_PAD.encode(s.to_json_line()))
}

/// Decodes a fragment (with or without the leading `#`; other `&`-separated parts are
/// ignored). `Ok(None)` when it holds no scenario at all.
pub fn decode(fragment: &str) -> Result<Option<Scenario>, ShareError> {
    let f = fragment.strip_prefix('#').unwrap_or(fragment);
    let Some(data) = f.split('&').find_map(|part| part.strip_prefix(KEY)) else {
        return Ok(None);
    };
    if data.len() > MAX_LEN {
        return Err(ShareError::TooLong { len: data.len() });
    }
    let bytes = URL_SAFE_NO_PAD
        .decode(data.trim_end_matches('='))
        .map_err(|e| ShareError::Encoding(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| ShareError::NotUtf8)?;
    Scenario::from_json(&text)
        .map(Some)
        .map_err(ShareError::Scenario)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GeneratorConfig;
    use crate::rng::stream;
    use crate::scenario::generate;

    #[test]
    fn links_round_trip_and_each_failure_is_named() {
        let s = generate(&GeneratorConfig::default(), &mut stream(8, 0)).unwrap();
        let f = encode(&s);
        assert!(f.starts_with("s=") && !f.contains(['+', '/', '#', '&']));
        assert_eq!(decode(&format!("#view=2&{f}")).unwrap(), Some(s));
        assert_eq!(decode("#other=1").unwrap(), None);
        assert_eq!(
            decode(&format!("#s={}", "A".repeat(MAX_LEN + 1))).unwrap_err(),
            ShareError::TooLong { len: MAX_LEN + 1 }
        );
        assert!(matches!(decode("#s=%%%"), Err(ShareError::Encoding(_))));
        let not_utf8 = URL_SAFE_NO_PAD.encode([0xff, 0xfe, 0x00]);
        assert_eq!(
            decode(&format!("#s={not_utf8}")).unwrap_err(),
            ShareError::NotUtf8
        );
        let json = URL_SAFE_NO_PAD.encode("{\"version\": 1");
        assert!(matches!(
            decode(&format!("#s={json}")),
            Err(ShareError::Scenario(_))
        ));
    }
}
