//! Share links fuzzed in wasm32 under Node: 100 000 mutations of links to the shipped scenarios
//! (the natively fuzzed mutations, `fuzz::mutate::share_link`) decoded by the code the app runs
//! (`uav_core::scenario::share::decode`, compiled to wasm). Each must be answered without a
//! panic (a panic aborts the test) and a refusal must be a short message; prints the inputs,
//! how many were accepted and the time per input. Run in release:
//! `cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test
//! share_fuzz_node`.
#![cfg(target_arch = "wasm32")]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use skyharvest_tests::fuzz::{MAX_MESSAGE, mutate};
use uav_core::scenario::Scenario;
use uav_core::scenario::share::{decode, encode};
use wasm_bindgen::prelude::wasm_bindgen;
use wasm_bindgen_test::{console_log, wasm_bindgen_test};

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Inputs tried.
const INPUTS: u32 = 100_000;

/// The shipped scenarios (a wasm test reads no files).
const SCENARIOS: [&str; 4] = [
    include_str!("../../static/scenarios/fig6-n10.json"),
    include_str!("../../static/scenarios/fig7-d2.json"),
    include_str!("../../static/scenarios/fig8-j20.json"),
    include_str!("../../static/scenarios/fig10-t4.json"),
];

#[wasm_bindgen_test]
fn a_hundred_thousand_hostile_share_links_get_an_answer_in_wasm() {
    let seeds: Vec<(String, String, Option<Value>)> = SCENARIOS
        .iter()
        .map(|t| {
            let s = Scenario::from_json(t).expect("a shipped scenario");
            let link = format!("#{}", encode(&s));
            let json = s.to_json_line();
            let tree = serde_json::from_str(&json).ok();
            (link, json, tree)
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut accepted, mut longest) = (0u32, 0usize);
    let started = performance_now();
    for i in 0..INPUTS {
        let (link, json, tree) = &seeds[i as usize % seeds.len()];
        let input = mutate::share_link(&mut rng, "#", json, tree.as_ref(), link.as_bytes());
        // A URL's fragment is text: the bytes that are not UTF-8 arrive replaced.
        let text = String::from_utf8_lossy(&input);
        match decode(&text) {
            Ok(_) => accepted += 1,
            Err(e) => {
                let m = e.to_string();
                assert!(
                    !m.is_empty() && m.len() <= MAX_MESSAGE,
                    "input {i}: a refusal of {} characters: {}",
                    m.len(),
                    &m[..m.len().min(200)]
                );
                longest = longest.max(m.len());
            }
        }
    }
    let ms = performance_now() - started;
    assert!(
        accepted > 0 && accepted < INPUTS,
        "{accepted} of {INPUTS} accepted: the mutations must reach both answers"
    );
    console_log!(
        "share links in wasm under Node: {INPUTS} inputs, {accepted} accepted, 0 panics, longest refusal {longest} characters, {:.1} µs per input ({:.1} s)",
        1e3 * ms / f64::from(INPUTS),
        ms / 1e3
    );
}
