// Orbit with the pointer, zoom with the wheel, arrow keys orbit too.
import { DEFAULT_YFOV, Orbit } from "./camera.js";
import { state, $ } from "./state.js";
import { requestFrame } from "./frames.js";

function ensureOrbit() {
  if (!state.orbit) {
    // No pose known for this scene (the server lists neither camera_poses
    // nor bounds): orbit a default view of the origin.
    state.orbit = new Orbit({ eye: [0, 0, 4], target: [0, 0, 0], yfov: DEFAULT_YFOV });
  }
  state.useSceneCamera = false;
}

export function installViewportControls() {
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
