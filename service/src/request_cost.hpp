#pragma once
// What a request will cost before it runs, and the budgets it must fit.
// The library's model (pm::estimate) predicts from the scene's work profile,
// taken once at upload (a pilot trace) and stored in the scene's summary;
// a scene's frame predictions are then calibrated by the frames it has
// rendered: measured over predicted seconds, and the error those frames
// estimated of themselves (Frame::error).
#include "scene_store.hpp"
#include "service_config.hpp"

#include <photonmap/cost.hpp>
#include <photonmap/frame.hpp>

#include <nlohmann/json.hpp>

#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace pmd {

// The model's predictions as the service uses them: seconds times the
// --cost-scale factor (1 on the machine the model was fit on; an operator
// sets it for faster or slower machines, tests to force an overrun).
void set_cost_scale(double scale);
double cost_scale();
pm::BuildCost predict_build(const pm::WorkProfile& work, const pm::PhotonSettings& photons,
                            pm::ThreadSettings threads = {});
pm::FrameCost predict_frame_model(const pm::WorkProfile& work, const pm::PhotonSettings& photons,
                                  const pm::RenderSettings& render);

nlohmann::json work_json(const pm::WorkProfile& work);
// The profile stored with the scene; nullopt for scenes stored before profiles were kept.
std::optional<pm::WorkProfile> stored_work(const StoredScene& stored);

// The budgets, with defaults filled from the cache budget and the request
// timeout where the flags were left at 0.
struct CostBudgets {
    std::size_t max_build_bytes = 0;
    double max_build_seconds = 0.0;
    double max_frame_seconds = 0.0;
};
CostBudgets cost_budgets(const ServiceConfig& config);

// 413 naming the flag, the predicted figure and the limit, when a build
// would pass a budget.
void admit_build(const CostBudgets& budgets, const pm::BuildCost& predicted);
// 413 naming the flag, the frame's parameters, the predicted seconds and the limit.
void admit_frame(const CostBudgets& budgets, const pm::FrameCost& predicted, const pm::RenderSettings& render);

// Bytes the kernel could give this process now (MemAvailable); 0 when unknown.
std::size_t available_memory_bytes();

// The build's prediction as the scene resource shows it.
nlohmann::json build_cost_json(const pm::BuildCost& cost);
nlohmann::json frame_cost_json(const pm::FrameCost& cost, bool calibrated);

class CostCalibration {
public:
    struct Prediction {
        pm::FrameCost cost;
        bool calibrated = false; // from this scene's own frames, not the model alone
    };
    Prediction frame(const std::string& id, const pm::WorkProfile& work, const pm::PhotonSettings& photons,
                     const pm::RenderSettings& render) const;
    // A frame of scene `id` took `seconds` (the model alone predicted
    // `model_seconds`) and estimated its error as `error` at `samples_per_pixel`.
    void observe(const std::string& id, double model_seconds, double seconds, const pm::ErrorEstimate& error,
                 double samples_per_pixel);
    void forget(const std::string& id);

private:
    struct Observed {
        double seconds_ratio = 1.0; // measured / model, moving average
        int frames = 0;
        double noise = 0.0, photon_map = 0.0, samples_per_pixel = 1.0; // the last frame's error parts
    };
    mutable std::mutex m_mutex;
    std::map<std::string, Observed> m_scenes;
};

} // namespace pmd
