// rig demo --serve: the live page. One worker thread runs the scene with the
// sliders' latest values; a newer request cancels the run under way. The
// page polls /api/status and fetches /api/result when a new run is ready.
//   GET  /               the page (live mode)
//   POST /api/run?pour_height=&wall_friction=&restitution=&flux=   ask for a run (SI units)
//   GET  /api/status     {"running", "progress", "id" (of the latest finished run), "error"}
//   GET  /api/result     the latest finished run (app/demo.hpp)
//   GET  /<file>         a file under the served directory, nothing outside it
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "common/yaml_reader.hpp"
#include "demo.hpp"

namespace fs = std::filesystem;

namespace rig_app {

namespace {

std::atomic<bool> g_quit{false};

struct Params {
  double pour_height, wall_friction, restitution, flux;
  bool as_preset = false;  // the preset's own values (the first run)
};

// A query value in its allowed range, or a message naming both.
std::optional<std::string> read_param(const httplib::Request& q, const char* key, double lo, double hi, double& out) {
  if (!q.has_param(key)) return std::string("missing ") + key;
  const std::string v = q.get_param_value(key);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(x >= lo && x <= hi)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s = '%s'; allowed: %g to %g", key, v.c_str(), lo, hi);
    return std::string(buf);
  }
  out = x;
  return std::nullopt;
}

// The overrides that put the sliders' values into the preset.
std::vector<std::string> overrides_for(const protocols::Experiment& base, const Params& p) {
  std::ostringstream pairs;
  pairs << "[";
  bool first = true;
  for (int a = 0; a < base.materials.size(); ++a)
    for (int b = a; b < base.materials.size(); ++b) {
      if (!base.materials.has_pair(a, b)) continue;
      pairs << (first ? "" : ", ") << "{between: [" << base.materials.material(a).name << ", "
            << base.materials.material(b).name << "], friction: " << base.materials.pair(a, b).friction
            << ", restitution: " << p.restitution << "}";
      first = false;
    }
  pairs << "]";
  return {"interactions=" + pairs.str(), "protocol.pour_height_above_surface=" + std::to_string(p.pour_height),
          "tube.wall_friction=" + std::to_string(p.wall_friction), "protocol.flux=" + std::to_string(p.flux)};
}

// The sliders' starting values: the preset's own.
std::string preset_values_json(const protocols::Experiment& base) {
  const int glass = base.materials.find(base.particle_material);
  const double pour = base.protocol.pour_height_above_surface ? *base.protocol.pour_height_above_surface : base.protocol.release_height;
  char buf[240];
  std::snprintf(buf, sizeof buf, "{\"pour_height\":%.6g,\"wall_friction\":%.6g,\"restitution\":%.6g,\"flux\":%.6g}", pour,
                base.tube.wall_friction_value(), glass >= 0 ? base.materials.pair(glass, glass).restitution : 0.9, base.flux());
  return buf;
}

// The runs behind the page: the latest request, the run under way (which a
// newer request cancels) and the latest finished result, under one lock.
class LiveRuns {
 public:
  LiveRuns(std::string preset, std::string name, bool quiet)
      : preset_(std::move(preset)), name_(std::move(name)), quiet_(quiet), base_(load_demo(preset_, {}, nullptr)) {
    wanted_ = Params{0, 0, 0, 0, true};  // the first run: the preset as it is
    worker_ = std::thread([this] { work(); });
  }
  ~LiveRuns() { stop(); }
  void stop() {
    cancel_ = true;
    g_quit = true;
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  void request(const Params& p) {
    std::lock_guard<std::mutex> g(m_);
    wanted_ = p;
    cancel_ = true;  // the run under way is superseded
    wake_.notify_all();
  }
  std::string status_json() {
    std::lock_guard<std::mutex> g(m_);
    char buf[96];
    std::snprintf(buf, sizeof buf, "{\"running\":%s,\"progress\":%.3f,\"id\":%d,\"error\":", running_ || wanted_ ? "true" : "false",
                  progress_, id_);
    return buf + (error_.empty() ? std::string("null") : json_string(error_)) + "}";
  }
  std::string result_json() {
    std::lock_guard<std::mutex> g(m_);
    return result_;
  }

 private:
  // One run: the preset with the sliders' values; nullopt when cancelled.
  std::optional<DemoRun> run(const Params& p, std::string& failure) {
    try {
      const auto e = load_demo(preset_, p.as_preset ? std::vector<std::string>{} : overrides_for(base_, p), nullptr);
      // A slider run's title says what it ran.
      char title[200];
      std::snprintf(title, sizeof title, "%s: poured from %.1f cm, wall friction %.2f, restitution %.2f, %.0f g/s", name_.c_str(),
                    100 * p.pour_height, p.wall_friction, p.restitution, 1000 * p.flux);
      return record_demo(e, p.as_preset ? name_ : std::string(title),
                         [&](double f) { std::lock_guard<std::mutex> g(m_); progress_ = f; }, &cancel_);
    } catch (const DemoCancelled&) {
    } catch (const std::exception& ex) {
      failure = ex.what();
    }
    return std::nullopt;
  }
  void work() {
    std::unique_lock<std::mutex> lock(m_);
    while (!g_quit) {
      wake_.wait_for(lock, std::chrono::milliseconds(200), [&] { return wanted_.has_value() || g_quit.load(); });
      if (!wanted_ || g_quit) continue;
      const Params p = *wanted_;
      wanted_.reset();
      cancel_ = false;
      running_ = true;
      progress_ = 0.0;
      error_.clear();
      lock.unlock();
      std::string failure;
      const std::optional<DemoRun> done = run(p, failure);
      lock.lock();
      running_ = false;
      if (done) {
        result_ = done->json;
        ++id_;
        progress_ = 1.0;
        if (!quiet_) std::printf("rig demo: run %d ready (%.1f s)\n", id_, done->run_seconds);
      }
      if (!failure.empty()) error_ = failure;
    }
  }

  std::string preset_, name_;
  bool quiet_;
  protocols::Experiment base_;
  std::mutex m_;
  std::condition_variable wake_;
  std::optional<Params> wanted_;
  std::atomic<bool> cancel_{false};
  bool running_ = false;
  double progress_ = 0.0;
  int id_ = 0;
  std::string result_, error_;
  std::thread worker_;
};

// A file under the served directory: the resolved path must stay inside it.
void serve_file(const fs::path& root, const httplib::Request& q, httplib::Response& res) {
  std::error_code ec;
  const fs::path want = fs::weakly_canonical(root / fs::path(q.path).relative_path(), ec);
  const auto [end, _] = std::mismatch(root.begin(), root.end(), want.begin(), want.end());
  if (ec || end != root.end() || !fs::is_regular_file(want)) {
    res.status = ec || end != root.end() ? 403 : 404;
    res.set_content(res.status == 403 ? "outside the served directory\n" : "no such file\n", "text/plain");
    return;
  }
  std::ifstream f(want, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  res.set_content(ss.str(), want.extension() == ".html" ? "text/html" : "application/octet-stream");
}

void add_routes(httplib::Server& svr, LiveRuns& live, const std::string& page, const fs::path& root) {
  svr.Get("/", [&page](const httplib::Request&, httplib::Response& res) { res.set_content(page, "text/html; charset=utf-8"); });
  // Every refusal says why (cpp-httplib's own, e.g. a POST with no body, come empty).
  svr.set_error_handler([](const httplib::Request& q, httplib::Response& res) {
    if (!res.body.empty()) return;
    res.set_content("{\"error\":" + json_string("HTTP " + std::to_string(res.status) + " for " + q.method + " " + q.path) + "}",
                    "application/json");
  });
  svr.Post("/api/run", [&live](const httplib::Request& q, httplib::Response& res) {
    Params p{};
    for (auto msg : {read_param(q, "pour_height", 0.005, 0.5, p.pour_height), read_param(q, "wall_friction", 0.0, 1.0, p.wall_friction),
                     read_param(q, "restitution", 0.1, 0.99, p.restitution), read_param(q, "flux", 0.001, 0.1, p.flux)})
      if (msg) {
        res.status = 400;
        res.set_content("{\"error\":" + json_string(*msg) + "}", "application/json");
        return;
      }
    live.request(p);
    res.set_content("{\"queued\":true}", "application/json");
  });
  svr.Get("/api/status", [&live](const httplib::Request&, httplib::Response& res) {
    res.set_content(live.status_json(), "application/json");
  });
  svr.Get("/api/result", [&live](const httplib::Request&, httplib::Response& res) {
    const std::string result = live.result_json();
    if (result.empty()) {
      res.status = 404;
      res.set_content("{\"error\":\"no run has finished yet\"}", "application/json");
    } else {
      res.set_content(result, "application/json");
    }
  });
  svr.Get(R"(/(.+))", [&root](const httplib::Request& q, httplib::Response& res) { serve_file(root, q, res); });
  // SO_REUSEADDR alone (a restart may take the port from a closing
  // connection), never cpp-httplib's default SO_REUSEPORT, with which a
  // second server on the same port starts too and takes half the requests.
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<void*>(&yes), sizeof(yes));
  });
}

}  // namespace

int serve_demo(const std::string& preset, const std::string& dir, int port, bool quiet) {
  std::string name;
  const protocols::Experiment base = load_demo(preset, {}, &name);
  const std::string page = demo_page({}, true, preset_values_json(base));
  fs::create_directories(dir);
  const fs::path root = fs::canonical(dir);
  LiveRuns live(preset, name, quiet);
  httplib::Server svr;
  add_routes(svr, live, page, root);
  if (!svr.bind_to_port("127.0.0.1", port)) {
    live.stop();
    throw common::InputError("rig demo --serve: port " + std::to_string(port) + " on 127.0.0.1 is in use (another server?); "
                             "stop it, or choose another with --port");
  }
  std::signal(SIGINT, [](int) { g_quit = true; });
  std::signal(SIGTERM, [](int) { g_quit = true; });
  std::thread listener([&] { svr.listen_after_bind(); });
  if (!quiet) {
    std::printf("rig demo: serving %s live on http://127.0.0.1:%d/ (this machine only; Ctrl-C stops)\n", name.c_str(), port);
    std::fflush(stdout);
  }
  while (!g_quit) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  svr.stop();
  listener.join();
  live.stop();
  if (!quiet) std::printf("rig demo: stopped\n");
  return 0;
}

}  // namespace rig_app
