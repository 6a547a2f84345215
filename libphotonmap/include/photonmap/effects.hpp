#pragma once
#include <string>
#include <vector>

namespace pm {

// Whether the scene calls for one effect, and why.
struct EffectDecision {
    bool enabled = false;
    std::string reason;
};

// The scene analysis, done once per scene: only the effects it finds are simulated.
struct Effects {
    bool point_lights = false;
    bool spot_lights = false;
    bool directional_lights = false;
    bool area_lights = false;
    bool environment_light = false;      // environment.hpp (constant, image or the default light)
    EffectDecision light_reaches_scene;  // any light can hit any geometry
    EffectDecision caustics;             // specular/transmissive surface lit directly by a light
    EffectDecision refraction;           // any transmissive surface
    EffectDecision glossy;               // any rough specular surface
    EffectDecision diffuse;              // any diffuse surface lit (global map + final gather)
    EffectDecision specular;             // any mirror/glossy/dielectric surface (I2)
    EffectDecision emission;             // emissive geometry (area-light sampling)
    EffectDecision environment;          // an environment light: sampled, and seen where rays escape
    EffectDecision media;                // an absorbing volume (KHR_materials_volume): paths track their medium
};

} // namespace pm
