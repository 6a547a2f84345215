// The viewer's state, shared by the modules, and the poses remembered per scene.

export const state = {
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
  stream: null,         // {controller, url, parts} of the progressive stream being shown
};

export const $ = (id) => document.getElementById(id);

const viewKey = (id) => `photonmap.view.${id}`;

export function rememberView(id, view) {
  try { localStorage.setItem(viewKey(id), JSON.stringify(view)); } catch (_) { /* private mode */ }
}

export function recallView(id) {
  try { return JSON.parse(localStorage.getItem(viewKey(id)) || "null"); } catch (_) { return null; }
}
