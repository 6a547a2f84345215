#pragma once
// The noise term of a frame's error estimate (Frame::error.noise). At probe
// pixels (error_estimate.hpp says which) a second, independent estimate with
// the same structure as the pixel's own (its first pass, its adaptive batch
// if it was refined, its rounds) is taken from streams of its own. The two
// are independent draws of one estimator, so half their squared difference
// estimates the variance of the pixel's value, stratification included
// (which the spread of a pixel's samples would overstate); each probe counts
// with the inverse of its probability.
#include "frame_sampler.hpp"

#include <cstdint>
#include <vector>

namespace pm::detail {

class NoiseProbes {
public:
    // Picks the probes from the frame the sampler has drawn so far.
    explicit NoiseProbes(FrameSampler& sampler);

    struct Estimate {
        double noise = 0.0;      // RMS of the sampling noise over the region
        std::uint64_t pixels = 0; // probes that had a finite estimate on both sides
    };
    // Brings every probe up to the batches its pixel has taken, then
    // estimates; probes keep their sums, so a later call after more rounds
    // only adds those rounds' batches.
    Estimate estimate();

private:
    struct Probe {
        int x = 0, y = 0;
        double weight = 1.0; // 1 / the probability it was probed with
        PixelSum b{};        // the second estimate's sums
        int batches = 0;     // sample batches replicated so far
        double d2 = 0.0;     // mean over channels of (pixel - second estimate)^2
        bool valid = false;
    };
    void take_batch(Probe& pr, int batch, ComponentClock& clock);
    void update(Probe& pr);

    FrameSampler& m_sampler;
    std::vector<Probe> m_probes;
};

} // namespace pm::detail
