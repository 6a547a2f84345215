// Frames: at most one request in flight; the newest wish wins, so a fast drag
// never queues a backlog of stale frames on the server.
// stage "preview": half size, 1 spp (while dragging); "quick": full size, 1 spp
// (progressive refinement shows it first); "full": what the inputs ask for.
import { ApiError, api, sceneUrl } from "./api.js";
import { WORLD_UP } from "./camera.js";
import { state, $ } from "./state.js";
import { fmt } from "./vec.js";
import { intInput, selectLayer, showCamera, showError } from "./ui.js";
import { openScene } from "./scenes.js";

export function frameUrl(stage, format = "png") {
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

export function requestFrame({ preview = false } = {}) {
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
export function clearView() {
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

export function formatServerTiming(value) {
  if (!value) return "–";
  return value.split(",").map((entry) => {
    const [name, ...params] = entry.trim().split(";");
    const dur = params.map((p) => p.trim()).find((p) => p.startsWith("dur="));
    return dur ? `${name} ${(+dur.slice(4)).toFixed(1)} ms` : name;
  }).join(" · ");
}
