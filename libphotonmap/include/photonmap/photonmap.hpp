#pragma once
// Everything a user of libphotonmap needs.
#include <photonmap/camera.hpp>
#include <photonmap/effects.hpp>
#include <photonmap/error.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/image_io.hpp>
#include <photonmap/image_metrics.hpp>
#include <photonmap/light.hpp>
#include <photonmap/material.hpp>
#include <photonmap/photon_maps.hpp>
#include <photonmap/progress.hpp>
#include <photonmap/quality.hpp>
#include <photonmap/render.hpp>
#include <photonmap/scene.hpp>
#include <photonmap/settings.hpp>
#include <photonmap/settings_io.hpp>
#include <photonmap/version.hpp>
