//! The shipped policies: `static/policies/index.json` lists them; a policy file is fetched
//! when first chosen and checked like any other input.

use serde::Deserialize;
use uav_core::qnet::PolicyFile;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;

/// One entry of a menu read from a JSON index: the policy manifest, the paper's figures
/// (`crate::presets`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Entry {
    /// Id, e.g. `d3qn-s1`.
    pub id: String,
    /// Label for the menu (at most 40 characters).
    pub label: String,
    /// The menu group it is listed under ("Recommended", "The paper's algorithms", ...).
    #[serde(default)]
    pub group: String,
    /// One sentence shown beside the menu when it is chosen.
    #[serde(default)]
    pub description: String,
    /// File name beside the index (under `policies/` or `scenarios/`).
    pub file: String,
}

/// `policies/index.json`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Manifest {
    /// The policies, in menu order.
    pub policies: Vec<Entry>,
}

/// The longest index (`policies/index.json`, `scenarios/index.json`) in bytes; the shipped ones
/// are a few KB.
pub const MAX_INDEX_BYTES: usize = 1 << 20;

/// Parses an index served beside the app (`name`, e.g. `policies/index.json`, heads its
/// refusals): refused unread over [`MAX_INDEX_BYTES`], serde's refusal clipped.
pub fn parse_index_file<T: serde::de::DeserializeOwned>(
    text: &str,
    name: &str,
) -> Result<T, String> {
    if text.len() > MAX_INDEX_BYTES {
        return Err(format!(
            "{name}: is {} bytes long, more than the {MAX_INDEX_BYTES} an index may have",
            text.len()
        ));
    }
    serde_json::from_str(text).map_err(|e| uav_core::clip::clip(&format!("{name}: {e}")))
}

/// Parses the manifest.
pub fn parse_manifest(text: &str) -> Result<Manifest, String> {
    parse_index_file(text, "policies/index.json")
}

/// Fetches `url` as text.
pub async fn fetch_text(url: &str) -> Result<String, String> {
    let window = web_sys::window().ok_or("no window")?;
    let resp = JsFuture::from(window.fetch_with_str(url))
        .await
        .map_err(|_| format!("{url}: the request failed"))?;
    let resp: web_sys::Response = resp
        .dyn_into()
        .map_err(|_| format!("{url}: not a response"))?;
    if !resp.ok() {
        return Err(format!("{url}: HTTP {}", resp.status()));
    }
    let text = JsFuture::from(resp.text().map_err(|_| format!("{url}: no body"))?)
        .await
        .map_err(|_| format!("{url}: reading failed"))?;
    text.as_string().ok_or_else(|| format!("{url}: not text"))
}

/// Fetches and validates a policy file.
pub async fn fetch_policy(entry: &Entry) -> Result<PolicyFile, String> {
    let url = format!("policies/{}", entry.file);
    let text = fetch_text(&url).await?;
    PolicyFile::from_json(&text).map_err(|e| format!("{url}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_manifest_parses() {
        let m = parse_manifest(include_str!("../../static/policies/index.json")).unwrap();
        assert!(m.policies.len() <= 8);
        for e in &m.policies {
            assert!(!e.id.is_empty() && e.file.ends_with(".json"));
            assert!(!e.group.is_empty() && !e.description.is_empty(), "{}", e.id);
            assert!(e.label.chars().count() <= 40, "{}", e.label);
        }
        assert!(parse_manifest("{}").is_err());
        let long = format!("{{{}}}", " ".repeat(MAX_INDEX_BYTES));
        assert_eq!(
            parse_manifest(&long).unwrap_err(),
            "policies/index.json: is 1048578 bytes long, more than the 1048576 an index may have"
        );
    }
}
