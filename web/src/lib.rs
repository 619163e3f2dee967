//! skyharvest in the browser: a Leptos client-side app in which a person builds a
//! data-collection mission and watches a policy fly it. All simulation and inference is
//! `uav-core` compiled to wasm; this crate only draws, edits and schedules.

pub mod batch;
pub mod editor;
pub mod mission;
pub mod plain;
pub mod policies;
pub mod presets;
pub mod share;
pub mod training;
pub mod view;

#[cfg(target_arch = "wasm32")]
mod app;
#[cfg(target_arch = "wasm32")]
mod render;

/// Mounts the app (called by the page's module script after `init()`).
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
    leptos::mount::mount_to_body(app::App);
}
