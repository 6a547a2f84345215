// photonmap viewer: upload a scene to photonmapd, follow the photon-map build,
// orbit the camera and switch layers. Talks only to the v1 API of docs/api.md
// (api.js). The entry module: wires the page's inputs to the other modules.
//   api.js      fetch wrapper (with the bearer token) and API errors
//   vec.js      3-vector helpers
//   camera.js   initial pose of a scene, orbit camera
//   state.js    shared state, poses remembered per scene
//   ui.js       status, scene info, layer buttons, camera readout
//   frames.js   frame requests (one in flight), display, downloads
//   scenes.js   upload, list, select, poll the build
//   controls.js pointer, wheel and keyboard orbit
import { api, getToken, setToken } from "./api.js";
import { Orbit, initialView } from "./camera.js";
import { state, $, recallView } from "./state.js";
import { LAYERS, availableLayers, selectLayer, setLayers, showCamera, showError } from "./ui.js";
import { downloadBlob, formatServerTiming, installDownloads, requestFrame } from "./frames.js";
import { openScene, parseRadiance, refreshScenes, showQuality, upload, uploadParams } from "./scenes.js";
import { installViewportControls } from "./controls.js";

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

// A new token applies at once: the list and the open scene are asked for again with it.
function installToken() {
  const input = $("token");
  input.value = getToken();
  input.addEventListener("change", () => {
    try {
      input.value = setToken(input.value);
    } catch (err) {
      input.setAttribute("aria-invalid", "true");
      showError(err);
      return;
    }
    input.removeAttribute("aria-invalid");
    showError(null);
    refreshScenes();
    if (state.sceneId) openScene(state.sceneId);
  });
}

function init() {
  installToken();
  $("scene-file").addEventListener("change", () => { $("upload").disabled = !$("scene-file").files.length; });
  $("upload").addEventListener("click", upload);
  $("refresh-scenes").addEventListener("click", () => refreshScenes());
  $("scene-select").addEventListener("change", (e) => openScene(e.target.value || null));
  for (const button of document.querySelectorAll("#layers button"))
    button.addEventListener("click", () => { if (!button.disabled) selectLayer(button.dataset.layer); });
  for (const id of ["width", "height", "spp", "filmic", "progressive", "time-budget"]) $(id).addEventListener("change", () => requestFrame());
  $("refine").addEventListener("change", () => { showQuality(); requestFrame(); });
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
  installDownloads();
  setLayers(null);
  showCamera();
  checkHealth();
  refreshScenes();
}

// Module scripts run deferred, before DOMContentLoaded.
document.addEventListener("DOMContentLoaded", init);

// For tests and the console. LAYERS is a getter: ui.js replaces the table when
// the server sends it.
window.photonmapViewer = {
  state, Orbit, initialView, availableLayers, formatServerTiming, parseRadiance, uploadParams, downloadBlob,
  get LAYERS() { return LAYERS; },
};
