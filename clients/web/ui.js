// UI helpers: the error box, build status, scene info, layer buttons, camera readout.
import { ApiError } from "./api.js";
import { state, $ } from "./state.js";
import { fmt } from "./vec.js";
import { requestFrame } from "./frames.js";

// The layer table is the server's (every scene resource carries it as
// `layers`); until a scene arrives only `combined` is known.
export let LAYERS = [{ name: "combined", description: "the image", in_combined: false, source: "always" }];

export function showError(err) {
  const box = $("error");
  if (!err) {
    box.hidden = true;
    box.textContent = "";
    return;
  }
  box.hidden = false;
  box.textContent = err instanceof ApiError ? `${err.code}: ${err.serverMessage}` : String(err.message || err);
  box.dataset.code = err.code || "";
}

export function setBuildStatus(scene) {
  const status = scene ? scene.status : "none";
  const progress = scene ? (status === "ready" ? 1 : Number(scene.progress) || 0) : 0;
  $("build-progress").value = progress;
  const el = $("build-status");
  el.dataset.status = status;
  if (!scene) el.textContent = "no scene";
  else if (status === "building") el.textContent = `building ${(progress * 100).toFixed(0)}%${scene.phase ? ` — ${scene.phase}` : ""}`;
  else if (status === "failed") el.textContent = `failed: ${scene.error ? `${scene.error.code}: ${scene.error.message}` : "?"}`;
  else el.textContent = status;
}

export function setSceneInfo(scene) {
  const dl = $("scene-info");
  dl.textContent = "";
  if (!scene) return;
  const rows = [["id", scene.id]];
  if (scene.name) rows.unshift(["name", scene.name]);
  if (scene.triangles !== undefined) rows.push(["triangles", scene.triangles]);
  const lighting = scene.lighting || {};
  const light = [];
  if (Array.isArray(lighting.environment)) light.push(`environment ${fmt(lighting.environment)}`);
  if (lighting.default_light === false) light.push("no default light");
  if (scene.default_light) light.push("the default light (the scene has none)");
  if (light.length) rows.push(["light", light.join(", ")]);
  if (scene.lights) rows.push(["lights", scene.lights.map((l) => `${l.name || "?"} (${l.type})`).join(", ")]);
  if (scene.photons) {
    const p = scene.photons;
    rows.push(["photons", `global ${p.global_stored ?? 0}, caustic ${p.caustic_stored ?? 0}`]);
  }
  if (scene.effects) {
    rows.push(["effects", Object.entries(scene.effects).filter(([, d]) => d && d.enabled).map(([k]) => k).join(", ") || "none"]);
  }
  if (scene.timings) {
    const total = Object.values(scene.timings).reduce((a, b) => a + Number(b), 0);
    rows.push(["build", `${total.toFixed(2)} s`]);
  }
  for (const w of scene.warnings || []) rows.push(["warning", w]);
  for (const [k, v] of rows) {
    const dt = document.createElement("dt");
    dt.textContent = k;
    const dd = document.createElement("dd");
    dd.textContent = v;
    dl.append(dt, dd);
  }
}

// Which layers the scene's frames have: the server's plan (`planned_layers`,
// listed once the maps are built), so the viewer never re-derives it. null
// (only `combined` offered) until the server lists them.
export function availableLayers(scene) {
  if (!scene || !Array.isArray(scene.planned_layers)) return null;
  const available = {};
  for (const layer of scene.layers || LAYERS) available[layer.name] = scene.planned_layers.includes(layer.name);
  available.combined = true;
  return available;
}

// One button per layer of the server's table (rebuilt when the table changes).
export function learnLayers(scene) {
  const table = scene && scene.layers;
  if (!Array.isArray(table) || !table.length || JSON.stringify(table) === JSON.stringify(LAYERS)) return;
  LAYERS = table;
  const box = $("layers");
  box.textContent = "";
  for (const layer of LAYERS) {
    const button = document.createElement("button");
    button.type = "button";
    button.dataset.layer = layer.name;
    button.textContent = layer.name;
    button.setAttribute("aria-pressed", String(layer.name === state.layer));
    button.addEventListener("click", () => { if (!button.disabled) selectLayer(button.dataset.layer); });
    box.append(button);
  }
}

export function setLayers(available) {
  for (const button of document.querySelectorAll("#layers button")) {
    const layer = button.dataset.layer;
    const info = LAYERS.find((l) => l.name === layer);
    button.disabled = available ? !available[layer] : layer !== "combined";
    button.title = button.disabled ? "this scene does not call for this layer"
                                   : `show the ${layer} layer${info && info.description ? `: ${info.description}` : ""}`;
  }
  if (available && !available[state.layer]) selectLayer("combined", false);
}

export function selectLayer(layer, render = true) {
  state.layer = layer;
  for (const button of document.querySelectorAll("#layers button"))
    button.setAttribute("aria-pressed", String(button.dataset.layer === layer));
  if (render) requestFrame();
}

export function showCamera() {
  const el = $("camera-readout");
  if (state.orbit && !state.useSceneCamera) {
    el.textContent = `eye ${fmt(state.orbit.eye())}  target ${fmt(state.orbit.target)}`;
  } else {
    el.textContent = "scene camera 0";
  }
  el.dataset.eye = state.orbit && !state.useSceneCamera ? fmt(state.orbit.eye()) : "";
}

export function intInput(id, fallback) {
  const v = parseInt($(id).value, 10);
  return Number.isFinite(v) && v > 0 ? v : fallback;
}
