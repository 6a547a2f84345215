// The method's d/s/t Russian roulette: event frequencies and unbiased power.
#include "sampling/rng.hpp"
#include "shading/scatter.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pm::detail;

namespace {

struct Case {
    Coefficients c;
    glm::vec3 power;
};

void check(const Case& cs, const char* name) {
    constexpr int n = 400'000;
    const float pmax = max_component(cs.power);
    double pd = max_component(cs.c.d * cs.power) / pmax, ps = max_component(cs.c.s * cs.power) / pmax,
           pt = max_component(cs.c.t * cs.power) / pmax;
    const double sum = pd + ps + pt;
    if (sum > 1.0) pd /= sum, ps /= sum, pt /= sum;
    int counts[4] = {0, 0, 0, 0};
    glm::dvec3 carried[3] = {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
    Rng rng(1, RngDomain::tests, std::hash<std::string>{}(name));
    for (int i = 0; i < n; ++i) {
        const EventChoice ch = choose_event(cs.c, cs.power, rng.uniform());
        ++counts[int(ch.event)];
        if (ch.event != Event::absorb) carried[int(ch.event)] += glm::dvec3(ch.weight * cs.power);
    }
    const double p[3] = {pd, ps, pt};
    const glm::vec3 coef[3] = {cs.c.d, cs.c.s, cs.c.t};
    for (int e = 0; e < 3; ++e) {
        const double sigma = std::sqrt(p[e] * (1 - p[e]) / n);
        EXPECT_NEAR(double(counts[e]) / n, p[e], 5 * sigma) << name << " event " << e;
        // Expected carried power of each event = coefficient x incoming power.
        for (int ch = 0; ch < 3; ++ch) {
            const double expected = double(coef[e][ch]) * double(cs.power[ch]);
            const double mean = carried[e][ch] / n;
            const double w = p[e] > 0 ? expected / p[e] : 0.0;
            const double sd = w * std::sqrt(p[e] * (1 - p[e]) / n);
            EXPECT_NEAR(mean, expected, 5 * sd + 1e-9) << name << " event " << e << " channel " << ch;
        }
    }
    EXPECT_NEAR(double(counts[3]) / n, std::max(0.0, 1.0 - pd - ps - pt), 5 * std::sqrt(0.25 / n)) << name;
}

} // namespace

TEST(RussianRoulette, GreyPowerMatchesDst) {
    check({{glm::vec3(0.4f), glm::vec3(0.25f), glm::vec3(0.2f)}, glm::vec3(1.0f)}, "grey");
}

TEST(RussianRoulette, ColouredCoefficientsUseTheMaxChannel) {
    check({{{0.57f, 0.04f, 0.04f}, {0.1f, 0.2f, 0.05f}, {0.0f, 0.1f, 0.3f}}, glm::vec3(1.0f)}, "coloured");
}

TEST(RussianRoulette, ColouredPowerStaysUnbiased) {
    check({{{0.2f, 0.7f, 0.1f}, {0.3f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.6f}}, {0.05f, 1.0f, 0.4f}}, "power");
}

TEST(RussianRoulette, ProbabilitiesAboveOneAreRenormalised) {
    // Channels peak in different events: max-channel probabilities sum to 1.8.
    check({{{0.9f, 0.0f, 0.0f}, {0.0f, 0.9f, 0.0f}, {0.0f, 0.0f, 0.0f}}, glm::vec3(1.0f)}, "renormalised");
}

TEST(RussianRoulette, BlackPowerIsAbsorbed) {
    const EventChoice ch = choose_event({glm::vec3(0.5f), glm::vec3(0.5f), glm::vec3(0.0f)}, glm::vec3(0.0f), 0.1f);
    EXPECT_EQ(ch.event, Event::absorb);
}
