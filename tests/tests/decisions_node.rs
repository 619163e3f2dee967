//! The decision benchmark in wasm32 under Node: times 1000 decisions of the shipped
//! d3qn-s1 at J = 20 (after a warm-up pass; observation and forward pass also apart) and
//! prints µs per decision; the actions must be the ones recorded natively. Run in release:
//! `cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test
//! decisions_node`.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen::prelude::wasm_bindgen;
use wasm_bindgen_test::{console_log, wasm_bindgen_test};

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

#[wasm_bindgen_test]
fn decisions_are_timed_and_match_native() {
    let r = skyharvest_tests::decision_benchmark(&performance_now, 1000, 5);
    console_log!("node: {r}");
    assert_eq!(
        format!("{}\n", r.checksum),
        skyharvest_tests::DECISIONS_FILE,
        "the actions differ from native"
    );
    assert!(r.decide_us > 0.0);
}
