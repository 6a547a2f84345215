#pragma once
// Constants of the cost model (cost_model.cpp): provisional until fit.
namespace pm::detail::fit {
constexpr double kFitThreads = 2;
constexpr double kRayLogTriangles = 0.1;
constexpr double kTraceEmitted = 4e-7;
constexpr double kTraceStored = 4e-7;
constexpr double kTreeNLogN = 5e-9;
constexpr double kIrradianceQuery = 4e-6;
constexpr double kBuildFixed = 0.01;
constexpr double kMapBytesFixed = 4096;
constexpr double kMapBytesGlobal = 40;
constexpr double kMapBytesCaustic = 30;
constexpr double kPeakBytesPerTraced = 96;
constexpr double kRefinedShare = 0.1;
constexpr double kSampleSeconds = 2e-6;
constexpr double kSampleGloss = 0.2;
constexpr double kFrameFixed = 0.01;
constexpr double kRecordFill = 1e-5;
constexpr double kRmseNoise = 5e-4;
constexpr double kRmseMaps = 2e-4;
constexpr double kBoundBuildSeconds = 2;
constexpr double kBoundBuildBytes = 2;
constexpr double kBoundFrameSeconds = 2;
constexpr double kBoundRmse = 2;
} // namespace pm::detail::fit
