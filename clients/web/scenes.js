// Scenes: upload, list, select, poll the build.
import { ApiError, api, sceneUrl } from "./api.js";
import { Orbit, initialView } from "./camera.js";
import { state, $, rememberView, recallView } from "./state.js";
import { learnLayers, setLayers, setSceneInfo, setBuildStatus, showCamera, showError, availableLayers } from "./ui.js";
import { clearView, requestFrame } from "./frames.js";

const POLL_MS = 300;

function contentType(file) {
  const name = file.name.toLowerCase();
  if (name.endsWith(".glb")) return "model/gltf-binary";
  if (name.endsWith(".gltf")) return "model/gltf+json";
  return file.type || "application/octet-stream";
}

// A radiance: one number (grey) or R,G,B, each finite and >= 0; null otherwise.
export function parseRadiance(text) {
  const parts = text.split(",").map((p) => p.trim());
  const rgb = (parts.length === 1 ? [parts[0], parts[0], parts[0]] : parts).map((p) => (p === "" ? NaN : Number(p)));
  return rgb.length === 3 && rgb.every((c) => Number.isFinite(c) && c >= 0) ? rgb : null;
}

// POST /v1/scenes parameters: a quality preset or the photon counts, and the light switches.
// "converge" is a frame preset only: its passes run at the default preset, so the upload asks for that.
export function uploadParams() {
  const params = new URLSearchParams();
  const quality = $("quality").value;
  if (quality) params.set("quality", quality === "converge" ? "default" : quality);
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
export function showQuality() {
  const preset = $("quality").value !== "";
  for (const id of ["global-photons", "caustic-photons", "spp"]) $(id).disabled = preset;
  $("environment").disabled = !$("environment-on").checked;
  $("time-budget").disabled = $("quality").value !== "converge" && !$("refine").checked;
}

export async function upload() {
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

export async function refreshScenes(selectId) {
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

export function openScene(id, scene = null) {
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
    // Gone, or refused: polling again would only repeat it (a new token reopens the scene).
    if (err instanceof ApiError && (err.status === 404 || err.status === 401 || err.status === 403)) return;
  }
  state.pollTimer = setTimeout(() => poll(token), POLL_MS);
}
