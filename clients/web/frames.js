// Frames: at most one request in flight; the newest wish wins, so a fast drag
// never queues a backlog of stale frames on the server.
// stage "preview": half size, 1 spp (while dragging); "quick": full size, 1 spp
// (progressive refinement shows it first); "full": what the inputs ask for.
import { ApiError, api, getToken, sceneUrl } from "./api.js";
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
  // A converged frame runs progressive passes until its time budget, then answers the last.
  if (stage === "full" && quality === "converge") setTimeBudget(params);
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

// time_budget: the seconds typed, else none (the server's default applies).
function setTimeBudget(params) {
  const budget = Number($("time-budget").value);
  if ($("time-budget").value.trim() !== "" && Number.isFinite(budget) && budget > 0)
    params.set("time_budget", String(budget));
}

// The full frame's request: with "refine", the server's progressive stream
// (pass 1 is that same frame, then passes of fresh photons averaged in).
function wishUrl(stage) {
  const url = frameUrl(stage);
  if (stage !== "full" || !$("refine").checked) return url;
  const extra = new URLSearchParams();
  if ($("quality").value !== "converge") setTimeBudget(extra); // converge has set it already
  extra.set("progressive", "1");
  return `${url}&${extra}`;
}

export function requestFrame({ preview = false } = {}) {
  if (!state.sceneId || !state.scene || state.scene.status !== "ready") return;
  const progressive = $("progressive").checked && ($("quality").value !== "" || intInput("spp", 4) > 1);
  const stage = preview && $("preview").checked ? "preview" : progressive ? "quick" : "full";
  state.pending = { stage };
  // A new view ends the refinements of the old one: aborting the fetch
  // closes the connection, and the server stops the passes.
  if (state.stream && wishUrl(stage) !== state.stream.url) state.stream.controller.abort();
  showCamera();
  pump();
}

async function pump() {
  if (state.inFlight || !state.pending) return;
  const wish = state.pending;
  state.pending = null;
  const url = wishUrl(wish.stage);
  if (url === state.lastUrl) {
    if (wish.stage === "quick") { state.pending = state.pending || { stage: "full" }; pump(); }
    return;
  }
  state.inFlight = true;
  $("busy").hidden = false;
  const t0 = performance.now();
  const layer = state.layer;
  try {
    if (url.endsWith("&progressive=1")) {
      await streamRefinements(url, layer, t0);
      return;
    }
    $("refinement").textContent = "–";
    const response = await api(url);
    const blob = await response.blob();
    const roundTrip = performance.now() - t0;
    await showFrame(blob, layer, response.headers, roundTrip, wish.stage, url);
    showConverged(response.headers);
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
    // After a stream, pump() runs again here: a wish that aborted it is next.
    pump();
  }
}

// Shows each refinement of a progressive stream as it arrives, until the
// stream ends or requestFrame aborts it for a newer view.
async function streamRefinements(url, layer, t0) {
  const controller = new AbortController();
  state.stream = { controller, url, parts: 0 };
  try {
    const response = await api(url, { signal: controller.signal });
    const boundary = multipartBoundary(response.headers.get("Content-Type") || "");
    for await (const part of multipartParts(response.body.getReader(), boundary)) {
      const type = part.headers["content-type"] || "image/png";
      await showFrame(new Blob([part.body], { type }), layer, response.headers, performance.now() - t0, "full", url);
      state.stream.parts += 1;
      showRefinement(part.headers);
      if (state.stream.parts === 1) {
        // The first refinement is the full frame itself.
        state.lastUrl = url;
        showError(null);
        setDownloads();
        $("busy").hidden = true;
      }
    }
  } catch (err) {
    if (controller.signal.aborted) return; // a newer view: stopped on purpose
    throw err;
  } finally {
    state.stream = null;
  }
}

// A converged frame (quality=converge) says how many passes it averaged.
function showConverged(headers) {
  const passes = headers.get("X-Photonmap-Passes");
  if (!passes) return;
  showRefinement({ "x-photonmap-pass": passes, "x-photonmap-error": headers.get("X-Photonmap-Error"),
                   "x-photonmap-stopped-by": headers.get("X-Photonmap-Stopped-By") });
}

function showRefinement(headers) {
  const pass = headers["x-photonmap-pass"] || "?";
  const error = parseFloat(headers["x-photonmap-error"]);
  const img = $("frame");
  img.dataset.pass = pass;
  const stopped = headers["x-photonmap-stopped-by"];
  $("refinement").textContent = `pass ${pass} · error ${Number.isFinite(error) ? error.toFixed(4) : "?"}` +
    (stopped ? ` · done (${stopped.replace("_", " ")})` : "");
}

export function multipartBoundary(contentType) {
  const m = /boundary="?([^";]+)"?/i.exec(contentType);
  if (!/^multipart\//i.test(contentType) || !m) throw new Error(`not a multipart stream: ${contentType}`);
  return m[1];
}

function indexOf(haystack, needle, from = 0) {
  outer: for (let i = from; i + needle.length <= haystack.length; i++) {
    for (let j = 0; j < needle.length; j++) if (haystack[i + j] !== needle[j]) continue outer;
    return i;
  }
  return -1;
}

// The parts of a multipart body read from a ReadableStream reader, each
// {headers (lower-case names), body (Uint8Array)}, by each part's
// Content-Length (which the server always sends).
export async function* multipartParts(reader, boundary) {
  const delim = new TextEncoder().encode(`--${boundary}`);
  const blank = new Uint8Array([13, 10, 13, 10]);
  let buf = new Uint8Array(0);
  const more = async () => {
    const { done, value } = await reader.read();
    if (done) return false;
    const joined = new Uint8Array(buf.length + value.length);
    joined.set(buf);
    joined.set(value, buf.length);
    buf = joined;
    return true;
  };
  for (;;) {
    let i;
    while ((i = indexOf(buf, delim)) < 0 || buf.length < i + delim.length + 2) if (!(await more())) return;
    buf = buf.subarray(i + delim.length);
    if (buf[0] === 45 && buf[1] === 45) return; // "--": the closing delimiter
    let end;
    while ((end = indexOf(buf, blank)) < 0) if (!(await more())) return;
    const headers = {};
    for (const line of new TextDecoder().decode(buf.subarray(0, end)).split("\r\n")) {
      const colon = line.indexOf(":");
      if (colon > 0) headers[line.slice(0, colon).trim().toLowerCase()] = line.slice(colon + 1).trim();
    }
    buf = buf.subarray(end + 4);
    const n = parseInt(headers["content-length"], 10);
    if (!Number.isFinite(n)) throw new Error("a refinement without Content-Length");
    while (buf.length < n) if (!(await more())) return;
    yield { headers, body: buf.slice(0, n) };
    buf = buf.subarray(n);
  }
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

// A download link's file, fetched through api() so it carries the token.
export async function downloadBlob(link) {
  return (await api(link.getAttribute("href"))).blob();
}

// With a token a plain link would be refused (it sends no header): fetch the
// file and save it from a blob URL instead.
export function installDownloads() {
  for (const id of ["download-png", "download-exr"]) {
    $(id).addEventListener("click", async (e) => {
      const link = e.currentTarget;
      if (!getToken() || !link.getAttribute("href")) return;
      e.preventDefault();
      try {
        const url = URL.createObjectURL(await downloadBlob(link));
        const save = document.createElement("a");
        save.href = url;
        save.download = link.download;
        document.body.append(save);
        save.click();
        save.remove();
        setTimeout(() => URL.revokeObjectURL(url), 60_000);
      } catch (err) {
        showError(err);
      }
    });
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
