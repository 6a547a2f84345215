#pragma once
// The second pass: ray tracing that reads the photon maps. Never mutates the
// scene or the maps; any number of renders may run at once.
#include <photonmap/camera.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/progress.hpp>
#include <photonmap/settings.hpp>

namespace pm {

class Scene;
class PhotonMaps;

struct RenderOptions {
    ProgressCallback progress;
    const CancelToken* cancel = nullptr;
    ThreadSettings threads;
};

// L = emitted + I1 direct + I2 specular/glossy + I3 caustics + I4 indirect
// (final gather); plus the `photons` view of the global map. Layers the
// scene does not call for are absent from the frame.
// Throws SettingsError, Cancelled.
Frame render(const Scene& scene, const PhotonMaps& maps, const Camera& camera,
             const RenderSettings& settings, const RenderOptions& options = {});

} // namespace pm
