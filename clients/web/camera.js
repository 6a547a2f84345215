// The initial orbit pose of a scene and the orbit camera.
import { add, sub, scale, dot, length, normalize } from "./vec.js";

const ORBIT_RAD_PER_PX = 0.01;
const ZOOM_PER_WHEEL_UNIT = 0.0015;
export const WORLD_UP = [0, 1, 0];
export const DEFAULT_YFOV = 0.8; // the server's default

// The initial orbit pose {eye, target, yfov} of a scene resource: its camera 0
// (camera_poses) and its bounds ({min, max}), both from the server, so the
// viewer never reads glTF itself. With a camera, the orbit pivots about the
// point of the view ray nearest the scene's centre; without one, it looks at
// the centre from one diagonal away.
export function initialView(scene) {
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

// Orbit camera: spherical coordinates about the target, world Y up.
export class Orbit {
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
