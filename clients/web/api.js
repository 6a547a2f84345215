// The v1 API of docs/api.md, through URLs relative to the page, so the viewer
// works wherever photonmapd serves it.

export class ApiError extends Error {
  constructor(status, code, message, retryAfter) {
    super(`${code}: ${message}`);
    this.status = status;
    this.code = code;
    this.serverMessage = message;
    this.retryAfter = retryAfter;
  }
}

export async function api(path, options = {}) {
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

export const sceneUrl = (id) => `v1/scenes/${encodeURIComponent(id)}`;
