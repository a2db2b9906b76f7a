#include "common/view/scene_view.hpp"

#include <chrono>
#include <cstring>
#include <mutex>
#include <cstdlib>
#include <filesystem>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/visualization/pcl_visualizer.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkWindowToImageFilter.h>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "common/view/x_display.hpp"

namespace mmt::view {
namespace {

namespace pv = pcl::visualization;

// VTK's messages through our log, less the deprecation notices: VTK 9.1 reports each call PCL 1.13's visualizer
// still makes to a deprecated shader API, some 40 a second, none of which a user can act on.
class QuietVtkOutput final : public vtkOutputWindow {
 public:
  static QuietVtkOutput* New();
  vtkTypeMacro(QuietVtkOutput, vtkOutputWindow);
  void DisplayText(const char* text) override {
    if (text == nullptr || std::strstr(text, "was deprecated") != nullptr) return;
    log::warn("VTK: %s", text);
  }
  void DisplayErrorText(const char* text) override { DisplayText(text); }
  void DisplayWarningText(const char* text) override { DisplayText(text); }
  void DisplayGenericWarningText(const char* text) override { DisplayText(text); }
  void DisplayDebugText(const char*) override {}
};
vtkStandardNewMacro(QuietVtkOutput);

void install_quiet_vtk_output() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto out = vtkSmartPointer<QuietVtkOutput>::New();
    vtkOutputWindow::SetInstance(out);
    // VTK 9 also logs each message through its own logger (coloured, to stderr): the output window above is the
    // one channel left.
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  });
}

pcl::PointXYZ to_pcl(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

void place_camera(pv::PCLVisualizer& viz, const Camera& cam) {
  viz.setCameraPosition(cam.position.x(), cam.position.y(), cam.position.z(), cam.focal_point.x(),
                        cam.focal_point.y(), cam.focal_point.z(), cam.view_up.x(), cam.view_up.y(), cam.view_up.z());
  viz.setCameraFieldOfView(cam.vertical_fov_deg * M_PI / 180.0);
  viz.setCameraClipDistances(0.01, 20.0);
}

// Scenes are small (a few layers and shapes), so each frame replaces everything rather than diffing by id.
void draw(pv::PCLVisualizer& viz, const Scene& scene, int height) {
  viz.removeAllPointClouds();
  viz.removeAllShapes();
  for (const PointLayer& layer : scene.points) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    cloud->reserve(layer.points.size());
    for (const Eigen::Vector3f& p : layer.points) cloud->push_back({p.x(), p.y(), p.z()});
    const auto& c = layer.colour;
    pv::PointCloudColorHandlerCustom<pcl::PointXYZ> colour(cloud, c.r * 255, c.g * 255, c.b * 255);
    viz.addPointCloud<pcl::PointXYZ>(cloud, colour, layer.id);
    viz.setPointCloudRenderingProperties(pv::PCL_VISUALIZER_POINT_SIZE, layer.size_px, layer.id);
  }
  for (const BoxShape& box : scene.boxes) {
    viz.addCube(box.pose.position.cast<float>(), box.pose.orientation.cast<float>(), box.size_m.x(), box.size_m.y(),
                box.size_m.z(), box.id);
    viz.setShapeRenderingProperties(pv::PCL_VISUALIZER_COLOR, box.colour.r, box.colour.g, box.colour.b, box.id);
    if (box.style == BoxStyle::Wireframe) {
      viz.setShapeRenderingProperties(pv::PCL_VISUALIZER_REPRESENTATION, pv::PCL_VISUALIZER_REPRESENTATION_WIREFRAME,
                                      box.id);
      viz.setShapeRenderingProperties(pv::PCL_VISUALIZER_LINE_WIDTH, 2, box.id);
    } else if (box.style == BoxStyle::Ghost) {
      viz.setShapeRenderingProperties(pv::PCL_VISUALIZER_OPACITY, 0.3, box.id);
    }
  }
  for (const Sphere& s : scene.spheres)
    viz.addSphere(to_pcl(s.centre), s.radius_m, s.colour.r, s.colour.g, s.colour.b, s.id);
  for (const Arrow& a : scene.arrows)
    // PCL's arrow points from its second point to its first.
    viz.addArrow(to_pcl(a.to), to_pcl(a.from), a.colour.r, a.colour.g, a.colour.b, false, a.id);
  viz.addText(scene.overlay, 10, height - 28, 16, 1.0, 1.0, 1.0, "overlay");
  if (scene.camera) place_camera(viz, *scene.camera);
}


}  // namespace

void add_view_options(CliParser& cli, ViewOptions& options) {
  cli.flag("view", &options.window, "live 3D view in a window (needs an X display)");
  cli.option("screenshot", "FILE.png", &options.screenshot,
             "render the view (off screen unless --view) and write its last frame at the end of the run");
}

void validate(const ViewOptions& o, bool run_is_limited) {
  if (!o.enabled()) return;
  // The file is written at the end: what can be known of it is checked first, before the run and the display.
  if (!o.screenshot.empty() && !run_is_limited)
    throw ConfigError("--screenshot: the image is written at the end of the run; give --duration S");
  if (!o.screenshot.empty() && std::filesystem::path(o.screenshot).extension() != ".png")
    throw ConfigError("--screenshot '" + o.screenshot + "': the file must end in .png");
  check_writable_file("--screenshot", o.screenshot);
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0')
    throw ConfigError(std::string(o.window ? "--view" : "--screenshot") +
                      ": no X display (DISPLAY is not set); run on a desktop, or headless under Xvfb: "
                      "xvfb-run -a <command>");
  // VTK aborts (exit 134) on a display that does not answer: it is opened once here first, and closed.
  if (!x_display_answers(display))
    throw ConfigError(std::string(o.window ? "--view" : "--screenshot") + ": the X display DISPLAY=" + display +
                      " does not answer (no X server there, or no access to it); start one, or run headless "
                      "under Xvfb: xvfb-run -a <command> (off-screen rendering needs an X display too)");
}

SceneView::SceneView(ViewConfig config, SceneSource source)
    : config_(std::move(config)), source_(std::move(source)), thread_([this] { run(); }) {}

SceneView::~SceneView() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

ViewStats SceneView::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  return stats_;
}

void SceneView::run() {
  set_thread_name("mmt-view");
  // Lowest CPU share for this thread and the renderer's worker threads it spawns (they inherit it): on a small
  // machine the view must yield to the tracker and the haptic loop, never the other way round.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
  try {
    install_quiet_vtk_output();
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    auto window = vtkSmartPointer<vtkRenderWindow>::New();
    window->AddRenderer(renderer);
    // A screenshot-only run draws into an off-screen buffer: nothing appears on the display.
    window->SetOffScreenRendering(config_.options.window ? 0 : 1);
    pv::PCLVisualizer viz(renderer, window, config_.title, config_.options.window);
    viz.setSize(config_.width, config_.height);
    viz.setShowFPS(false);  // the overlay says what matters
    viz.setBackgroundColor(config_.background.r, config_.background.g, config_.background.b);
    place_camera(viz, config_.camera);

    Scene scene;
    bool closed = false;
    const auto period = std::chrono::duration<double>(1.0 / config_.rate_hz);
    while (!stop_.load()) {
      const auto next = std::chrono::steady_clock::now() + period;
      if (!closed && source_(scene)) draw(viz, scene, config_.height);
      if (config_.options.window && !closed) {
        viz.spinOnce(1, true);
        closed = viz.wasStopped();  // the user closed the window: the run goes on without it
      } else {
        window->Render();
      }
      ++stats_.frames_rendered;
      std::this_thread::sleep_until(next);
    }
    if (source_(scene)) draw(viz, scene, config_.height);
    window->Render();
    if (scene.marker) {
      renderer->SetWorldPoint(scene.marker->x(), scene.marker->y(), scene.marker->z(), 1.0);
      renderer->WorldToDisplay();
      const double* d = renderer->GetDisplayPoint();
      stats_.marker_px = Eigen::Vector2d(d[0], window->GetSize()[1] - 1 - d[1]);
    }
    if (!config_.options.screenshot.empty()) {
      // PCL's saveScreenshot goes through the interactor, which an off-screen view does not have.
      auto image = vtkSmartPointer<vtkWindowToImageFilter>::New();
      image->SetInput(window);
      image->ReadFrontBufferOff();
      image->Update();
      auto png = vtkSmartPointer<vtkPNGWriter>::New();
      png->SetFileName(config_.options.screenshot.c_str());
      png->SetInputConnection(image->GetOutputPort());
      png->Write();
      std::error_code ec;
      if (std::filesystem::file_size(config_.options.screenshot, ec) == 0 || ec)
        throw RuntimeError("--screenshot: could not write '" + config_.options.screenshot + "'");
      stats_.screenshot = config_.options.screenshot;
      log::info("view: wrote %s", config_.options.screenshot.c_str());
    }
  } catch (...) {
    error_ = std::current_exception();
  }
}

nlohmann::json view_json(const ViewStats& s) {
  nlohmann::json j = {{"frames_rendered", s.frames_rendered}, {"screenshot", s.screenshot}};
  if (s.marker_px) j["marker_px"] = {s.marker_px->x(), s.marker_px->y()};
  return j;
}

}  // namespace mmt::view
