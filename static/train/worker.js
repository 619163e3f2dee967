// The browser's training worker (a module worker, started by the Train panel). It loads its own
// wasm (skyharvest-train-worker: the project's training library), runs the chosen recipe a
// few units of work at a time, posts the panel's figures (HTML rendered by the wasm) about
// five times a second, and answers pause, resume and stop between pieces.
//
// Page -> worker (JSON text): {type: "start", recipe, seed, setting} | {type: "pause"} |
//                             {type: "resume"} | {type: "stop"}
// Worker -> page (JSON text): {type: "started" | "progress", status, curve} |
//   {type: "round", round, label, policy} | {type: "done"} | {type: "stopped"} |
//   {type: "error", message}
// A recipe that trains in a shipped policy's environment names the file; the worker fetches it
// from the page's policies/ folder.
import init, { Training } from "./skyharvest_train_worker.js";

const ready = init();
let training = null;
let running = false;
// Bumped by every start, pause, resume and stop: a loop of an older generation ends at its
// next piece.
let generation = 0;
// Wall time spent training (running, not paused), in ms, and when the current stretch began.
let trainedMs = 0;
let since = 0;
const SLICE_MS = 200;

const post = (msg) => self.postMessage(JSON.stringify(msg));
const fail = (e) => {
  running = false;
  post({ type: "error", message: String(e && e.message ? e.message : e) });
};
const elapsed = () => (trainedMs + (running ? performance.now() - since : 0)) / 1000;
const figures = (type, state) => post({ type, status: training.status_html(state, elapsed()), curve: training.curve_html() });

self.onmessage = async (event) => {
  const m = typeof event.data === "string" ? JSON.parse(event.data) : event.data;
  try {
    await ready;
    if (m.type === "start") {
      if (training) training.free();
      running = false;
      const gen = ++generation;
      training = null;
      const file = Training.environment_file(m.recipe);
      let environment = "";
      if (file) {
        const url = new URL(`../policies/${file}`, import.meta.url);
        const response = await fetch(url);
        if (!response.ok) throw new Error(`${url.pathname}: HTTP ${response.status}`);
        environment = await response.text();
        // Stopped (or started again) while the file came.
        if (gen !== generation) return;
      }
      training = new Training(m.recipe, m.seed >>> 0, m.setting, environment);
      trainedMs = 0;
      figures("started", "running");
      resume();
    } else if (m.type === "pause") {
      if (running) trainedMs += performance.now() - since;
      running = false;
      generation++;
      if (training) figures("progress", "paused");
    } else if (m.type === "resume") {
      if (training && !running && !training.done()) resume();
    } else if (m.type === "stop") {
      if (running) trainedMs += performance.now() - since;
      running = false;
      generation++;
      if (training) {
        figures("progress", "stopped");
        training.free();
      }
      training = null;
      post({ type: "stopped" });
    }
  } catch (e) {
    fail(e);
  }
};

function resume() {
  running = true;
  since = performance.now();
  loop(++generation);
}

async function loop(gen) {
  while (running && gen === generation) {
    const start = performance.now();
    try {
      while (performance.now() - start < SLICE_MS && !training.done()) {
        const round = training.advance(1, elapsed());
        if (round >= 0) post({ type: "round", round, label: training.policy_label(), policy: training.policy() });
      }
    } catch (e) {
      fail(e);
      return;
    }
    if (training.done()) {
      trainedMs += performance.now() - since;
      running = false;
      figures("progress", "done");
      post({ type: "done" });
      return;
    }
    figures("progress", "running");
    // Let the page's messages in.
    await new Promise((r) => setTimeout(r, 0));
  }
}
