//! uav-core in a real browser (headless Chromium through ChromeDriver): the golden episodes
//! must give the digests recorded natively, and a learned-policy forward pass must match.
//! Run with `CHROMEDRIVER=/usr/bin/chromedriver cargo test -p skyharvest-tests --target
//! wasm32-unknown-unknown --test browser`.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const GOLDEN: &str = include_str!("../data/golden.txt");

#[wasm_bindgen_test]
fn golden_digests_match_in_the_browser() {
    let expected: Vec<&str> = GOLDEN.lines().filter(|l| !l.trim().is_empty()).collect();
    let got = skyharvest_tests::golden_lines();
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(g, e);
    }
}

#[wasm_bindgen_test]
fn scenario_errors_are_the_same_in_the_browser() {
    let err = uav_core::Scenario::from_json(
        r#"{"version": 1, "uav": {"start": [35, 60], "destination": [95, 95]}, "nodes": []}"#,
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "uav.start: [35.0, 60.0] lies inside no_fly_zones[0]"
    );
}
