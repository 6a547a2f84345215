#pragma once
// Constants of the cost model (cost_model.cpp), fit by bench/fit_cost_model.py
// to bench/cost_grid runs on the reference machine (2 cores): builds-empty-8cb152c.json, builds-glass-8cb152c.json, frames-glass-8cb152c.json, frames-refs-8cb152c.json, triangles-8cb152c.json.
// docs/cost-model.md shows the fit; regenerate with the command there.
namespace pm::detail::fit {
constexpr double kFitThreads = 2;
constexpr double kRayLogTriangles = 0.26;
constexpr double kTraceEmitted = 7.18034e-08;
constexpr double kTraceStored = 0;
constexpr double kTreeNLogN = 8.01672e-08;
constexpr double kIrradianceQuery = 0;
constexpr double kBuildFixed = 0.00253098;
constexpr double kMapBytesFixed = 5171.1;
constexpr double kMapBytesGlobal = 40.2829;
constexpr double kMapBytesCaustic = 36.6022;
constexpr double kPeakBytesPerTraced = 76.4717;
constexpr double kRefinedShare = 0.174479;
constexpr double kRefinedExponent = 1.22953;
constexpr double kSampleSeconds = 1.33291e-07;
constexpr double kSampleGloss = 6.98748;
constexpr double kSampleSpecular = 14.1613;
constexpr double kSampleLight = 2.72334;
constexpr double kFrameFixed = 0.0798478;
constexpr double kRecordFill = 6.92175e-07;
constexpr double kRmseNoise = 0.00272931;
constexpr double kRmseMaps = 2.73602e-05;
constexpr double kBoundBuildSeconds = 1.35;
constexpr double kBoundBuildBytes = 1.3;
constexpr double kBoundFrameSeconds = 2.3;
constexpr double kBoundRmse = 1.75;
} // namespace pm::detail::fit
