#pragma once
// Constants of the cost model (cost_model.cpp), fit by bench/fit_cost_model.py
// to bench/cost_grid runs on the reference machine (2 cores): builds-empty-8cb152c.json, builds-glass-8cb152c.json, frames-glass-8cb152c.json, frames-refs-8cb152c.json, triangles-8cb152c.json.
// docs/cost-model.md shows the fit; regenerate with the command there.
namespace pm::detail::fit {
constexpr double kFitThreads = 2;
constexpr double kRayLogTriangles = 0;
constexpr double kTraceEmitted = 2.06295e-07;
constexpr double kTraceStored = 0;
constexpr double kTreeNLogN = 7.7752e-08;
constexpr double kIrradianceQuery = 1.99262e-07;
constexpr double kBuildFixed = 0.000699335;
constexpr double kMapBytesFixed = 5171.1;
constexpr double kMapBytesGlobal = 40.2829;
constexpr double kMapBytesCaustic = 36.6022;
constexpr double kPeakBytesPerTraced = 76.4717;
constexpr double kRefinedShare = 0.174479;
constexpr double kRefinedExponent = 1.22953;
constexpr double kSampleSeconds = 3.9242e-07;
constexpr double kSampleGloss = 2.49203;
constexpr double kSampleSpecular = 10.1757;
constexpr double kSampleLight = 2.51166;
constexpr double kSampleEnvironment = 5.16943;
constexpr double kFrameFixed = 0.060171;
constexpr double kRecordFill = 1.80785e-06;
constexpr double kRmseNoise = 0.00272931;
constexpr double kRmseMaps = 2.73602e-05;
constexpr double kBoundBuildSeconds = 1.4;
constexpr double kBoundBuildBytes = 1.3;
constexpr double kBoundFrameSeconds = 1.85;
constexpr double kBoundRmse = 1.75;
} // namespace pm::detail::fit
