#pragma once
// Fixture: shading reaching up into scene, which check_layers.py must report.
#include "../scene/scene_thing.hpp"
