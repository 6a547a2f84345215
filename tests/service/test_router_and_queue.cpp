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

// read_upload's refusals (the same input then loads: its JSON is parsed once).
TEST(GltfPrecheck, ReadUploadRefusesWhatWouldCostTooMuchNamingTheFlag) {
    auto span = [](const std::string& s) {
        return std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(s.data()), s.size());
    };
    auto refusal = [&](const std::string& body, const std::string& type, const pmd::Limits& limits) {
        try {
            (void)pmd::read_upload(span(body), type, pmd::upload_options("upload", {}, limits.json), limits);
        } catch (const pmd::ApiError& e) {
            return std::to_string(e.status()) + " " + e.code() + ": " + e.what();
        }
        return std::string("accepted");
    };
    const pmd::Limits limits;
    const std::string deep = std::string(200, '[') + std::string(200, ']');
    const std::string deep_refusal = refusal(deep, "model/gltf+json", limits);
    EXPECT_EQ(deep_refusal.rfind("422 invalid_scene: ", 0), 0u) << deep_refusal;
    EXPECT_NE(deep_refusal.find("nested deeper than 128 levels (--max-json-depth)"), std::string::npos) << deep_refusal;

    pmd::Limits few = limits;
    few.json.max_values = 10;
    const std::string doc = R"({"asset": {"version": "2.0"}, "nodes": [{}, {}, {}, {}, {}, {}, {}, {}, {}, {}]})";
    const std::string many = refusal(doc, "model/gltf+json", few);
    EXPECT_NE(many.find("more than 10 values (--max-json-values)"), std::string::npos) << many;
    EXPECT_EQ(refusal(doc, "model/gltf+json", limits), "accepted");

    // A mesh of 4 triangles on 3 nodes: 12 once instanced.
    const std::string instanced = R"({"asset": {"version": "2.0"}, "accessors": [{"count": 12}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}, {"mesh": 0}, {"mesh": 0}]})";
    pmd::Limits eleven = limits;
    eleven.max_triangles = 11;
    const std::string triangles = refusal(instanced, "model/gltf+json", eleven);
    EXPECT_EQ(triangles.rfind("422 limit_exceeded: the scene has 12 triangles", 0), 0u) << triangles;
    EXPECT_NE(triangles.find("(--max-triangles)"), std::string::npos) << triangles;
    eleven.max_triangles = 12;
    EXPECT_EQ(refusal(instanced, "model/gltf+json", eleven), "accepted");

    // Invalid JSON is the library's SceneError (422 invalid_scene at the router).
    EXPECT_THROW((void)pmd::read_upload(span("{\"asset\": "), "", pmd::upload_options("upload", {}), limits),
                 pm::SceneError);
}

} // namespace
