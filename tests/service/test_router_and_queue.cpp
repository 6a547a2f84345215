#include "api_error.hpp"
#include "gltf_precheck.hpp"
#include "render_queue.hpp"
#include "router.hpp"
#include "scene_builder.hpp"

#include <photonmap/error.hpp>

#include <gtest/gtest.h>

#include <future>
#include <thread>

namespace {

pmd::HttpResponse call(const pmd::Router& r, const std::string& method, const std::string& path) {
    pmd::HttpRequest req;
    req.method = method;
    req.path = path;
    return r.dispatch(req);
}

TEST(Router, RoutesCapturesAnd404And405) {
    pmd::Metrics metrics;
    pmd::Router r(&metrics);
    r.add("GET", "/v1/scenes/{id}", [](const pmd::HttpRequest& q) {
        return pmd::json_response(200, "\"" + q.param("id") + "\"");
    });
    r.add("DELETE", "/v1/scenes/{id}", [](const pmd::HttpRequest&) { return pmd::json_response(204, ""); });
    EXPECT_EQ(call(r, "GET", "/v1/scenes/abc").body, "\"abc\"");
    EXPECT_EQ(call(r, "HEAD", "/v1/scenes/abc").status, 200);
    EXPECT_EQ(call(r, "GET", "/v1/scenes/").status, 404);
    EXPECT_EQ(call(r, "GET", "/v1/scenes/abc/def").status, 404);
    const pmd::HttpResponse m = call(r, "POST", "/v1/scenes/abc");
    EXPECT_EQ(m.status, 405);
    ASSERT_EQ(m.headers.size(), 1u);
    EXPECT_EQ(m.headers[0].second, "GET, DELETE");
    EXPECT_NE(metrics.prometheus_text().find("endpoint=\"GET /v1/scenes/{id}\""), std::string::npos);
}

TEST(Router, EveryExceptionBecomesAJsonError) {
    pmd::Router r;
    r.add("GET", "/api", [](const pmd::HttpRequest&) -> pmd::HttpResponse {
        throw pmd::ApiError(429, "queue_full", "full", {{"Retry-After", "3"}});
    });
    r.add("GET", "/scene", [](const pmd::HttpRequest&) -> pmd::HttpResponse { throw pm::SceneError("bad"); });
    r.add("GET", "/std", [](const pmd::HttpRequest&) -> pmd::HttpResponse { throw std::logic_error("x"); });
    r.add("GET", "/int", [](const pmd::HttpRequest&) -> pmd::HttpResponse { throw 42; });
    const pmd::HttpResponse a = call(r, "GET", "/api");
    EXPECT_EQ(a.status, 429);
    EXPECT_EQ(a.headers.at(0).first, "Retry-After");
    EXPECT_EQ(call(r, "GET", "/scene").status, 422);
    EXPECT_EQ(call(r, "GET", "/std").status, 500);
    const pmd::HttpResponse i = call(r, "GET", "/int");
    EXPECT_EQ(i.status, 500);
    EXPECT_EQ(i.body, R"({"error":{"code":"internal","message":"internal error"}})");
}

TEST(RenderQueue, RefusesPastItsLengthAndBreaksPromisesOnShutdown) {
    pmd::RenderQueue q(1, 1);
    std::promise<void> release;
    std::shared_future<void> gate = release.get_future().share();
    std::promise<void> started;
    q.submit({[&, gate] { started.set_value(); gate.wait(); }, std::make_shared<pm::CancelToken>()});
    started.get_future().wait(); // the worker is busy
    auto waiting = std::make_shared<std::promise<int>>();
    std::future<int> waiting_result = waiting->get_future();
    q.submit({[waiting] { waiting->set_value(1); }, std::make_shared<pm::CancelToken>()});
    EXPECT_THROW(q.submit({[] {}, std::make_shared<pm::CancelToken>()}), pmd::QueueFull);
    std::thread stopper([&] { q.shutdown(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    release.set_value();
    stopper.join();
    waiting.reset();
    EXPECT_THROW(waiting_result.get(), std::future_error); // dropped unrun
}

TEST(GltfPrecheck, UploadsAreLoadedSelfContainedAndMediaTypesChecked) {
    auto bytes = [](const std::string& s) {
        return std::vector<unsigned char>(s.begin(), s.end());
    };
    // The library owns the uri policy: load_upload refuses any external uri.
    const std::string external = R"({"asset":{"version":"2.0"},"buffers":[{"uri":"/etc/hostname","byteLength":4}]})";
    try {
        pmd::load_upload(bytes(external), "upload");
        ADD_FAILURE() << "an external buffer uri was accepted";
    } catch (const pm::SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
    }
    EXPECT_THROW(pmd::load_upload(bytes(R"({"asset":{"version":"2.0"},"images":[{"uri":"http://x/y.png"}]})"), "upload"),
                 pm::SceneError);
    EXPECT_THROW(pmd::load_upload(bytes("{\"buffers\":"), "upload"), pm::SceneError);
    EXPECT_THROW(pmd::load_upload(bytes("glTF\2\0\0\0"), "upload"), pm::SceneError);
    EXPECT_TRUE(pmd::is_scene_media_type("model/gltf-binary"));
    EXPECT_TRUE(pmd::is_scene_media_type("application/json; charset=utf-8"));
    EXPECT_TRUE(pmd::is_scene_media_type(""));
    EXPECT_FALSE(pmd::is_scene_media_type("text/plain"));
}

} // namespace
