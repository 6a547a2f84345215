#pragma once
// Points per leaf of each FLANN kd-tree, chosen by how the tree is queried
// and by memory. A query scans every leaf it reaches whole, so small leaves
// suit the 1- and 9-nearest lookups made at every camera sample and gather
// ray; but FLANN's 40-byte nodes cost about 140 / leaf bytes a point, and
// the maps are meant to stay within 40 bytes per stored photon.

namespace pm::detail {

// Global photons: k = 64 estimates when the maps are built.
constexpr int kGlobalLeafSize = 64;
// Caustic photons (a third of the photons): k = 64 estimates when a caustic
// record is filled, or at every camera sample without the records.
constexpr int kCausticLeafSize = 64;
// Caustic records (at a quarter as many photons of their own trace): the
// 9-nearest blend at every camera sample.
constexpr int kCausticRecordLeafSize = 16;
// Precomputed irradiance points (a quarter of the global photons): the
// nearest one at every final-gather ray.
constexpr int kIrradianceLeafSize = 32;
// Final-gather records (a sixteenth of the global photons): the 9-nearest
// blend at every camera sample.
constexpr int kGatherRecordLeafSize = 10;

} // namespace pm::detail
