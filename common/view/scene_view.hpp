#pragma once
// A live 3D view on its own thread (VTK through PCL's visualizer), for mmt-controlled --view and mmt-master
// --view. The view thread owns every VTK object: each frame it asks the owner's SceneSource for a fresh Scene
// (plain data, built on the view thread from a LatestValue the owner fills without ever waiting), renders it in
// a window (--view) and/or off screen, and at stop() writes the last frame as a PNG (--screenshot). Debian's VTK
// renders through GLX only, so either needs an X display (Xvfb is enough).
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/cli.hpp"
#include "common/geometry.hpp"

namespace mmt::view {

struct Rgb {
  double r = 1, g = 1, b = 1;  //!< 0..1
};

struct PointLayer {
  std::string id;
  std::vector<Eigen::Vector3f> points;
  Rgb colour;
  double size_px = 2;
};

enum class BoxStyle { Solid, Wireframe, Ghost };

struct BoxShape {
  std::string id;
  Pose pose;                 //!< the box centre
  Eigen::Vector3d size_m;    //!< full edges along the pose's x, y, z
  Rgb colour;
  BoxStyle style = BoxStyle::Solid;
};

struct Sphere {
  std::string id;
  Eigen::Vector3d centre;
  double radius_m = 0.01;
  Rgb colour;
};

struct Arrow {
  std::string id;
  Eigen::Vector3d from, to;
  Rgb colour;
};

struct Camera {
  Eigen::Vector3d position{0, 0, 0};
  Eigen::Vector3d focal_point{0, 0, 1};
  Eigen::Vector3d view_up{0, -1, 0};
  double vertical_fov_deg = 45;
};

//! One frame of a view, in the view's world frame.
struct Scene {
  std::vector<PointLayer> points;
  std::vector<BoxShape> boxes;
  std::vector<Sphere> spheres;
  std::vector<Arrow> arrows;
  std::string overlay;                     //!< one line of text, top left
  std::optional<Eigen::Vector3d> marker;   //!< a world point whose pixel the stats report (tests find the box there)
  std::optional<Camera> camera;            //!< moves the camera (e.g. once, onto the first object); else it stays
};

//! --view and --screenshot, the same on both executables.
struct ViewOptions {
  bool window = false;     //!< --view: an on-screen window, live
  std::string screenshot;  //!< --screenshot FILE.png: the last frame, written at the end of the run
  bool enabled() const { return window || !screenshot.empty(); }
};

//! Adds --view and --screenshot to `cli`.
void add_view_options(CliParser& cli, ViewOptions& options);
//! Throws ConfigError when a view is asked for without an X display, or a screenshot without a run limit.
void validate(const ViewOptions& options, bool run_is_limited);

struct ViewConfig {
  std::string title;
  ViewOptions options;
  int width = 960, height = 720;
  double rate_hz = 15;
  Camera camera;
  Rgb background{0.08, 0.09, 0.11};
};

struct ViewStats {
  std::uint64_t frames_rendered = 0;
  std::string screenshot;                      //!< written file, empty when none
  std::optional<Eigen::Vector2d> marker_px;    //!< the last scene's marker in the image (x right, y down)
};

//! Called on the view thread once a frame: fills `scene`, returns false when nothing changed since the last call.
using SceneSource = std::function<bool(Scene& scene)>;

//! Latest-value hand-off whose producer never waits: offer() drops the value (and says so) when the view thread
//! is taking the previous one at that instant; the next offer, a frame later, goes through.
template <typename T>
class LatestValue {
 public:
  bool offer(T value) {
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return false;
    value_ = std::move(value);
    return true;
  }
  std::optional<T> take() {
    std::lock_guard lock(mutex_);
    std::optional<T> out;
    out.swap(value_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::optional<T> value_;
};

class SceneView {
 public:
  //! Starts the view thread.
  SceneView(ViewConfig config, SceneSource source);
  //! Stops without a screenshot error surfacing (use stop() for that).
  ~SceneView();
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;

  //! Renders the latest scene, writes the screenshot, joins; throws RuntimeError when the view failed.
  ViewStats stop();

 private:
  void run();

  ViewConfig config_;
  SceneSource source_;
  std::atomic<bool> stop_{false};
  ViewStats stats_;  // written by the view thread, read after join
  std::exception_ptr error_;
  std::thread thread_;
};

//! The stats as the summary's "view" object: frames_rendered, screenshot, marker_px.
nlohmann::json view_json(const ViewStats& stats);

}  // namespace mmt::view
