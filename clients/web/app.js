// photonmap viewer: upload a scene to photonmapd, follow the photon-map build,
// orbit the camera and switch layers. Talks only to the v1 API of docs/api.md,
// through URLs relative to this page, so it works wherever photonmapd serves it.
"use strict";

// The layer table is the server's (every scene resource carries it as
// `layers`); until a scene arrives only `combined` is known.
let LAYERS = [{ name: "combined", description: "the image", in_combined: false, source: "always" }];
const POLL_MS = 300;
const ORBIT_RAD_PER_PX = 0.01;
const ZOOM_PER_WHEEL_UNIT = 0.0015;
const WORLD_UP = [0, 1, 0];
const DEFAULT_YFOV = 0.8; // the server's default

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------------------
// API
class ApiError extends Error {
  constructor(status, code, message, retryAfter) {
    super(`${code}: ${message}`);
    this.status = status;
    this.code = code;
    this.serverMessage = message;
    this.retryAfter = retryAfter;
  }
}

async function api(path, options = {}) {
  let response;
  try {
    response = await fetch(path, options);
  } catch (e) {
    throw new ApiError(0, "unreachable", `cannot reach the server (${e.message})`, null);
  }
  if (response.ok) return response;
  let code = `http_${response.status}`;
  let message = response.statusText || "request failed";
  try {
    const body = await response.json();
    if (body && body.error) {
      code = body.error.code || code;
      message = body.error.message || message;
    }
  } catch (_) { /* not JSON: keep the status */ }
  const ra = parseFloat(response.headers.get("Retry-After"));
  throw new ApiError(response.status, code, message, Number.isFinite(ra) ? ra : null);
}

const sceneUrl = (id) => `v1/scenes/${encodeURIComponent(id)}`;

// ---------------------------------------------------------------------------
// Small vector helpers
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const length = (a) => Math.sqrt(dot(a, a));
const normalize = (a) => scale(a, 1 / (length(a) || 1));
const fmt = (v) => v.map((c) => +c.toFixed(4)).join(",");

// ---------------------------------------------------------------------------
// The initial orbit pose {eye, target, yfov} of a scene resource: its camera 0
// (camera_poses) and its bounds ({min, max}), both from the server, so the
// viewer never reads glTF itself. With a camera, the orbit pivots about the
// point of the view ray nearest the scene's centre; without one, it looks at
// the centre from one diagonal away.
function initialView(scene) {
  const b = scene && scene.bounds;
  const ok = b && Array.isArray(b.min) && Array.isArray(b.max) && b.min.every(Number.isFinite) &&
    b.max.every(Number.isFinite);
  const center = ok ? scale(add(b.min, b.max), 0.5) : [0, 0, 0];
  const diagonal = ok ? length(sub(b.max, b.min)) || 2 : 2;
  const pose = scene && Array.isArray(scene.camera_poses) ? scene.camera_poses[0] : null;
  if (pose) {
    const forward = normalize(sub(pose.target, pose.eye));
    const t = dot(sub(center, pose.eye), forward);
    const dist = t > 1e-3 ? t : diagonal / 2;
    return { eye: pose.eye, target: add(pose.eye, scale(forward, dist)), yfov: pose.yfov || DEFAULT_YFOV };
  }
  if (!ok) return null;
  return { eye: add(center, [0, 0, diagonal]), target: center, yfov: DEFAULT_YFOV };
}

// ---------------------------------------------------------------------------
// Orbit camera: spherical coordinates about the target, world Y up.
class Orbit {
  constructor(view) {
    this.reset(view);
  }
  reset({ eye, target, yfov }) {
    this.initial = { eye, target, yfov };
    const offset = sub(eye, target);
    this.target = target.slice();
    this.radius = length(offset) || 1;
    this.minRadius = this.radius * 0.05;
    this.maxRadius = this.radius * 20;
    this.azimuth = Math.atan2(offset[0], offset[2]);
    this.elevation = Math.asin(Math.max(-1, Math.min(1, offset[1] / this.radius)));
    this.yfov = yfov || DEFAULT_YFOV;
  }
  rotate(dx, dy) {
    const limit = Math.PI / 2 - 0.01; // never straight up or down: up would be parallel to the view
    this.azimuth -= dx * ORBIT_RAD_PER_PX;
    this.elevation = Math.max(-limit, Math.min(limit, this.elevation + dy * ORBIT_RAD_PER_PX));
  }
  zoom(units) {
    this.radius = Math.max(this.minRadius, Math.min(this.maxRadius, this.radius * Math.exp(units * ZOOM_PER_WHEEL_UNIT)));
  }
  eye() {
    const c = Math.cos(this.elevation);
    return add(this.target, scale([c * Math.sin(this.azimuth), Math.sin(this.elevation), c * Math.cos(this.azimuth)],
      this.radius));
  }
}

// ---------------------------------------------------------------------------
// State
const state = {
  sceneId: null,
  scene: null,          // the last scene resource
  orbit: null,          // null until a pose is known; then frames use eye/target
  useSceneCamera: true, // until the first drag with no known pose: camera=0
  layer: "combined",
  pollTimer: null,
  pollToken: 0,
  inFlight: false,
  pending: null,        // {stage} of the newest wanted frame: "preview" | "quick" | "full"
  lastUrl: null,
  seq: 0,
  objectUrl: null,
  fullFrameTimer: null,
};

const viewKey = (id) => `photonmap.view.${id}`;

function rememberView(id, view) {
  try { localStorage.setItem(viewKey(id), JSON.stringify(view)); } catch (_) { /* private mode */ }
}

function recallView(id) {
  try { return JSON.parse(localStorage.getItem(viewKey(id)) || "null"); } catch (_) { return null; }
}

// ---------------------------------------------------------------------------
// UI helpers
function showError(err) {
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

function setBuildStatus(scene) {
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

function setSceneInfo(scene) {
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
function availableLayers(scene) {
  if (!scene || !Array.isArray(scene.planned_layers)) return null;
  const available = {};
  for (const layer of scene.layers || LAYERS) available[layer.name] = scene.planned_layers.includes(layer.name);
  available.combined = true;
  return available;
}

// One button per layer of the server's table (rebuilt when the table changes).
function learnLayers(scene) {
  const table = scene && scene.layers;
  if (!Array.isArray(table) || !table.length || JSON.stringify(table) === JSON.stringify(LAYERS)) return;
  LAYERS = table;
  window.photonmapViewer.LAYERS = LAYERS;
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

function setLayers(available) {
  for (const button of document.querySelectorAll("#layers button")) {
    const layer = button.dataset.layer;
    const info = LAYERS.find((l) => l.name === layer);
    button.disabled = available ? !available[layer] : layer !== "combined";
    button.title = button.disabled ? "this scene does not call for this layer"
                                   : `show the ${layer} layer${info && info.description ? `: ${info.description}` : ""}`;
  }
  if (available && !available[state.layer]) selectLayer("combined", false);
}

function selectLayer(layer, render = true) {
  state.layer = layer;
  for (const button of document.querySelectorAll("#layers button"))
    button.setAttribute("aria-pressed", String(button.dataset.layer === layer));
  if (render) requestFrame();
}

function showCamera() {
  const el = $("camera-readout");
  if (state.orbit && !state.useSceneCamera) {
    el.textContent = `eye ${fmt(state.orbit.eye())}  target ${fmt(state.orbit.target)}`;
  } else {
    el.textContent = "scene camera 0";
  }
  el.dataset.eye = state.orbit && !state.useSceneCamera ? fmt(state.orbit.eye()) : "";
}

function intInput(id, fallback) {
  const v = parseInt($(id).value, 10);
  return Number.isFinite(v) && v > 0 ? v : fallback;
}

// ---------------------------------------------------------------------------
// Frames: at most one request in flight; the newest wish wins, so a fast drag
// never queues a backlog of stale frames on the server.
// stage "preview": half size, 1 spp (while dragging); "quick": full size, 1 spp
// (progressive refinement shows it first); "full": what the inputs ask for.
function frameUrl(stage, format = "png") {
  const preview = stage === "preview";
  const width = intInput("width", 256);
  const height = intInput("height", 256);
  const params = new URLSearchParams();
  if (state.orbit && !state.useSceneCamera) {
    params.set("eye", fmt(state.orbit.eye()));
    params.set("target", fmt(state.orbit.target));
    params.set("up", fmt(WORLD_UP));
    params.set("yfov", String(+state.orbit.yfov.toFixed(6)));
  } else {
    params.set("camera", "0");
  }
  params.set("width", String(preview ? Math.max(8, Math.round(width / 2)) : width));
  params.set("height", String(preview ? Math.max(8, Math.round(height / 2)) : height));
  // With a preset the full frame takes its samples from it; quick and preview frames stay 1 spp.
  const quality = $("quality").value;
  if (stage !== "full") params.set("spp", "1");
  else if (quality) params.set("quality", quality);
  else params.set("spp", String(intInput("spp", 4)));
  params.set("layer", state.layer);
  if (format === "exr") {
    params.set("format", "exr"); // every layer, linear: no exposure or tone curve
  } else {
    const ev = Number($("exposure").value) || 0;
    if (ev !== 0) params.set("exposure", String(+(2 ** ev).toFixed(6)));
    if ($("filmic").checked) params.set("tonemap", "aces");
  }
  params.set("wait", "10");
  // URLSearchParams writes "," as %2C; the server decodes both, bare is easier to read in logs.
  return `${sceneUrl(state.sceneId)}/frame?${params.toString().replace(/%2C/g, ",")}`;
}

function requestFrame({ preview = false } = {}) {
  if (!state.sceneId || !state.scene || state.scene.status !== "ready") return;
  const progressive = $("progressive").checked && ($("quality").value !== "" || intInput("spp", 4) > 1);
  state.pending = { stage: preview && $("preview").checked ? "preview" : progressive ? "quick" : "full" };
  showCamera();
  pump();
}

async function pump() {
  if (state.inFlight || !state.pending) return;
  const wish = state.pending;
  state.pending = null;
  const url = frameUrl(wish.stage);
  if (url === state.lastUrl) {
    if (wish.stage === "quick") { state.pending = state.pending || { stage: "full" }; pump(); }
    return;
  }
  state.inFlight = true;
  $("busy").hidden = false;
  const t0 = performance.now();
  const layer = state.layer;
  try {
    const response = await api(url);
    const blob = await response.blob();
    const roundTrip = performance.now() - t0;
    await showFrame(blob, layer, response.headers, roundTrip, wish.stage, url);
    state.lastUrl = url;
    showError(null);
    // Progressive refinement: the full frame follows unless a newer wish came meanwhile.
    if (wish.stage === "quick") state.pending = state.pending || { stage: "full" };
    if (wish.stage === "full") setDownloads();
  } catch (err) {
    if (err instanceof ApiError && (err.status === 429 || err.status === 503)) {
      // Busy or still building: try again after the server's hint.
      state.pending = state.pending || wish;
      await new Promise((r) => setTimeout(r, Math.min(5, err.retryAfter ?? 1) * 1000));
    } else {
      if (err instanceof ApiError && err.status === 409) {
        // A layer the scene does not have: disable it and fall back.
        const button = document.querySelector(`#layers button[data-layer="${layer}"]`);
        if (button) button.disabled = true;
        if (state.layer === layer) selectLayer("combined", false);
        state.pending = state.pending || { stage: "full" };
      }
      showError(err);
    }
  } finally {
    state.inFlight = false;
    $("busy").hidden = true;
  }
  pump();
}

function showFrame(blob, layer, headers, roundTrip, stage, frameUrl) {
  return new Promise((resolve, reject) => {
    const img = $("frame");
    const url = URL.createObjectURL(blob);
    img.onload = () => {
      if (state.objectUrl) URL.revokeObjectURL(state.objectUrl);
      state.objectUrl = url;
      state.seq += 1;
      img.dataset.seq = String(state.seq);
      img.dataset.layer = layer;
      img.dataset.stage = stage;
      img.dataset.url = frameUrl; // the request this image answers
      $("placeholder").hidden = true;
      resolve();
    };
    img.onerror = () => {
      URL.revokeObjectURL(url);
      reject(new Error("the frame is not a displayable image"));
    };
    img.src = url;
    const cache = headers.get("X-Photonmap-Cache") || "–";
    const badge = $("cache");
    badge.textContent = cache;
    badge.dataset.cache = cache;
    badge.className = `badge ${cache === "hit" ? "ok" : cache === "miss" ? "warn" : ""}`;
    $("timing").textContent = formatServerTiming(headers.get("Server-Timing"));
    $("roundtrip").textContent = `${roundTrip.toFixed(0)} ms`;
  });
}

// The download links fetch the frame on screen again as PNG and as EXR.
function setDownloads() {
  const name = `${(state.scene && state.scene.name || state.sceneId || "frame").replace(/\.(gltf|glb)$/i, "")}-${state.layer}`;
  for (const [id, format] of [["download-png", "png"], ["download-exr", "exr"]]) {
    const a = $(id);
    a.href = frameUrl("full", format);
    a.download = `${name}.${format}`;
    a.classList.remove("disabled");
  }
}

// Nothing of the previous scene stays on screen (after a failed upload, say).
function clearView() {
  const img = $("frame");
  img.removeAttribute("src");
  img.dataset.layer = "";
  img.dataset.stage = "";
  if (state.objectUrl) URL.revokeObjectURL(state.objectUrl);
  state.objectUrl = null;
  $("placeholder").hidden = false;
  for (const id of ["timing", "roundtrip", "cache"]) $(id).textContent = "–";
  $("cache").className = "badge";
  for (const id of ["download-png", "download-exr"]) {
    $(id).removeAttribute("href");
    $(id).classList.add("disabled");
  }
  $("scene-select").value = "";
  openScene(null);
}

function formatServerTiming(value) {
  if (!value) return "–";
  return value.split(",").map((entry) => {
    const [name, ...params] = entry.trim().split(";");
    const dur = params.map((p) => p.trim()).find((p) => p.startsWith("dur="));
    return dur ? `${name} ${(+dur.slice(4)).toFixed(1)} ms` : name;
  }).join(" · ");
}

// ---------------------------------------------------------------------------
// Scenes: upload, list, select, poll the build.
function contentType(file) {
  const name = file.name.toLowerCase();
  if (name.endsWith(".glb")) return "model/gltf-binary";
  if (name.endsWith(".gltf")) return "model/gltf+json";
  return file.type || "application/octet-stream";
}

// A radiance: one number (grey) or R,G,B, each finite and >= 0; null otherwise.
function parseRadiance(text) {
  const parts = text.split(",").map((p) => p.trim());
  const rgb = (parts.length === 1 ? [parts[0], parts[0], parts[0]] : parts).map((p) => (p === "" ? NaN : Number(p)));
  return rgb.length === 3 && rgb.every((c) => Number.isFinite(c) && c >= 0) ? rgb : null;
}

// POST /v1/scenes parameters: a quality preset or the photon counts, and the light switches.
function uploadParams() {
  const params = new URLSearchParams();
  const quality = $("quality").value;
  if (quality) params.set("quality", quality);
  else {
    for (const [id, key] of [["global-photons", "global_photons"], ["caustic-photons", "caustic_photons"]]) {
      const v = $(id).value.trim();
      if (v !== "") params.set(key, v);
    }
  }
  if ($("environment-on").checked) {
    const rgb = parseRadiance($("environment").value);
    if (!rgb) throw new Error("environment radiance: give one number or R,G,B, each >= 0");
    params.set("environment", rgb.join(","));
  }
  if (!$("default-light").checked) params.set("default_light", "false");
  return params;
}

// The inputs a preset decides are greyed out while it is chosen.
function showQuality() {
  const preset = $("quality").value !== "";
  for (const id of ["global-photons", "caustic-photons", "spp"]) $(id).disabled = preset;
  $("environment").disabled = !$("environment-on").checked;
}

async function upload() {
  const file = $("scene-file").files[0];
  if (!file) return;
  showError(null);
  $("upload").disabled = true;
  try {
    const bytes = await file.arrayBuffer();
    const params = uploadParams();
    params.set("name", file.name);
    setBuildStatus({ status: "uploading", progress: 0 });
    const response = await api(`v1/scenes?${params.toString().replace(/%2C/g, ",")}`, {
      method: "POST", body: bytes, headers: { "Content-Type": contentType(file) },
    });
    const scene = await response.json();
    const view = initialView(scene);
    if (view) rememberView(scene.id, view);
    await refreshScenes(scene.id);
    openScene(scene.id, scene);
  } catch (err) {
    clearView();
    showError(err);
    setBuildStatus(null);
  } finally {
    $("upload").disabled = !$("scene-file").files.length;
  }
}

async function refreshScenes(selectId) {
  const select = $("scene-select");
  try {
    const { scenes } = await (await api("v1/scenes")).json();
    if (scenes.length) { learnLayers(scenes[0]); if (!state.scene) setLayers(null); }
    const keep = selectId ?? state.sceneId ?? "";
    select.textContent = "";
    select.append(new Option(scenes.length ? "—" : "(none uploaded)", ""));
    for (const s of scenes) {
      const label = `${s.name || s.id} · ${s.status}${s.triangles !== undefined ? ` · ${s.triangles} tris` : ""}`;
      const option = new Option(label, s.id);
      option.title = s.id;
      select.append(option);
    }
    select.value = scenes.some((s) => s.id === keep) ? keep : "";
  } catch (err) {
    showError(err);
  }
}

function openScene(id, scene = null) {
  clearTimeout(state.pollTimer);
  state.pollToken += 1;
  state.sceneId = id;
  state.scene = null;
  state.lastUrl = null;
  state.pending = null;
  const view = recallView(id);
  state.orbit = view ? new Orbit(view) : null;
  state.useSceneCamera = !view;
  learnLayers(scene);
  setLayers(null);
  setSceneInfo(scene);
  showCamera();
  if (!id) {
    setBuildStatus(null);
    return;
  }
  if (scene) setBuildStatus(scene);
  poll(state.pollToken);
}

async function poll(token) {
  if (token !== state.pollToken) return; // another scene was opened meanwhile
  try {
    const scene = await (await api(sceneUrl(state.sceneId))).json();
    if (token !== state.pollToken) return;
    learnLayers(scene);
    setBuildStatus(scene);
    setSceneInfo(scene);
    if (!state.orbit && initialView(scene)) {
      // Not uploaded from this browser: start from the server's camera 0 and bounds.
      state.orbit = new Orbit(initialView(scene));
      state.useSceneCamera = false;
      rememberView(scene.id, state.orbit.initial);
    }
    if (scene.status === "ready") {
      const first = !state.scene || state.scene.status !== "ready";
      state.scene = scene;
      setLayers(availableLayers(scene));
      if (first) requestFrame();
      refreshScenes();
      return;
    }
    state.scene = scene;
    if (scene.status === "failed") {
      refreshScenes();
      return;
    }
  } catch (err) {
    showError(err);
    if (err instanceof ApiError && err.status === 404) return;
  }
  state.pollTimer = setTimeout(() => poll(token), POLL_MS);
}

// ---------------------------------------------------------------------------
// Orbit with the pointer, zoom with the wheel.
function ensureOrbit() {
  if (!state.orbit) {
    // No pose known for this scene (the server lists neither camera_poses
    // nor bounds): orbit a default view of the origin.
    state.orbit = new Orbit({ eye: [0, 0, 4], target: [0, 0, 0], yfov: DEFAULT_YFOV });
  }
  state.useSceneCamera = false;
}

function installViewportControls() {
  const viewport = $("viewport");
  let drag = null;
  viewport.addEventListener("pointerdown", (e) => {
    if (!state.scene || state.scene.status !== "ready" || e.button !== 0) return;
    drag = { x: e.clientX, y: e.clientY, moved: false };
    viewport.setPointerCapture(e.pointerId);
    e.preventDefault();
  });
  viewport.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    if (dx === 0 && dy === 0) return;
    drag.x = e.clientX;
    drag.y = e.clientY;
    drag.moved = true;
    ensureOrbit();
    state.orbit.rotate(dx, dy);
    requestFrame({ preview: true });
  });
  const end = (e) => {
    if (!drag) return;
    const moved = drag.moved;
    drag = null;
    if (viewport.hasPointerCapture(e.pointerId)) viewport.releasePointerCapture(e.pointerId);
    if (moved) requestFrame({ preview: false });
  };
  viewport.addEventListener("pointerup", end);
  viewport.addEventListener("pointercancel", end);
  viewport.addEventListener("wheel", (e) => {
    if (!state.scene || state.scene.status !== "ready") return;
    e.preventDefault();
    ensureOrbit();
    const units = e.deltaMode === 1 ? e.deltaY * 33 : e.deltaMode === 2 ? e.deltaY * 500 : e.deltaY;
    state.orbit.zoom(units);
    requestFrame({ preview: true });
    clearTimeout(state.fullFrameTimer);
    state.fullFrameTimer = setTimeout(() => requestFrame({ preview: false }), 250);
  }, { passive: false });
  viewport.addEventListener("keydown", (e) => {
    const step = { ArrowLeft: [-20, 0], ArrowRight: [20, 0], ArrowUp: [0, -20], ArrowDown: [0, 20] }[e.key];
    if (!step || !state.scene || state.scene.status !== "ready") return;
    e.preventDefault();
    ensureOrbit();
    state.orbit.rotate(step[0], step[1]);
    requestFrame();
  });
}

// ---------------------------------------------------------------------------
async function checkHealth() {
  const badge = $("server-health");
  try {
    const h = await (await api("healthz")).json();
    badge.textContent = `server ${h.status}`;
    badge.className = "badge ok";
  } catch (err) {
    badge.textContent = "server unreachable";
    badge.className = "badge err";
  }
}

function init() {
  $("scene-file").addEventListener("change", () => { $("upload").disabled = !$("scene-file").files.length; });
  $("upload").addEventListener("click", upload);
  $("refresh-scenes").addEventListener("click", () => refreshScenes());
  $("scene-select").addEventListener("change", (e) => openScene(e.target.value || null));
  for (const button of document.querySelectorAll("#layers button"))
    button.addEventListener("click", () => { if (!button.disabled) selectLayer(button.dataset.layer); });
  for (const id of ["width", "height", "spp", "filmic", "progressive"]) $(id).addEventListener("change", () => requestFrame());
  $("quality").addEventListener("change", () => { showQuality(); requestFrame(); });
  $("environment-on").addEventListener("change", showQuality);
  showQuality();
  const showExposure = () => { $("exposure-value").textContent = `${$("exposure").value} EV`; };
  $("exposure").addEventListener("input", showExposure);
  $("exposure").addEventListener("change", () => { showExposure(); requestFrame(); });
  $("reset-camera").addEventListener("click", () => {
    const view = state.sceneId && recallView(state.sceneId);
    if (view) state.orbit = new Orbit(view);
    else { state.orbit = null; state.useSceneCamera = true; }
    requestFrame();
  });
  installViewportControls();
  setLayers(null);
  showCamera();
  checkHealth();
  refreshScenes();
}

document.addEventListener("DOMContentLoaded", init);

// For tests and the console.
window.photonmapViewer = { state, Orbit, initialView, availableLayers, formatServerTiming, parseRadiance, uploadParams, LAYERS };
