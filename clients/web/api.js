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

// The bearer token for a photonmapd started with --auth-tokens, kept in this
// browser's localStorage. Every request goes through api(), so every one
// carries it; images are fetched and shown as blob URLs for the same reason
// (an <img src> or a link cannot send a header).
const TOKEN_KEY = "photonmap.token";

export function getToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ""; } catch (_) { return ""; }
}

// "" removes the token. A token is one word of visible ASCII (what a header value can carry).
export function setToken(token) {
  const t = token.trim();
  if (t && !/^[\x21-\x7e]+$/.test(t)) throw new Error("token: one word of visible ASCII characters, no spaces");
  try {
    if (t) localStorage.setItem(TOKEN_KEY, t);
    else localStorage.removeItem(TOKEN_KEY);
  } catch (_) { /* private mode: nothing kept */ }
  return t;
}

function withToken(options) {
  const token = getToken();
  if (!token) return options;
  const headers = new Headers(options.headers || {});
  headers.set("Authorization", `Bearer ${token}`);
  return { ...options, headers };
}

export async function api(path, options = {}) {
  let response;
  try {
    response = await fetch(path, withToken(options));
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
