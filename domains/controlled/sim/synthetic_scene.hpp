#pragma once
// Built-in Kinect-v1-like scene: a box resting on a floor, seen by a static depth camera, rendered by ray casting
// each pixel. Noise model: axial σ(z) = 1.5 mm + 2.85e-3·z² (z in m), disparity quantisation to 1/8 px
// (baseline 7.5 cm), random dropouts, no return outside the Kinect range, and edge holes: at a depth
// discontinuity the farther pixel returns nothing (the structured-light pattern is shadowed or smeared there).
// Scenarios move the box (translate, rotate, combined, fast, faster), sweep an occluding bar in front of it
// (occlusion), or add a second, static box (two-objects); teleop renders a live world instead (render_world():
// the remote world's boxes and the slave's tool, a sphere on a thin rod). Everything is seeded: frame i of a
// scene with a given config is always the same. render() does not read clocks; the caller stamps frames.
// World frame: floor z = 0, z up; the camera looks along +y, pitched down, its optical axis meeting the floor at
// the origin, so the environment frame estimated from the floor coincides with this world frame.
#include "domains/controlled/sensing/library_box.hpp"
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/sensing/mesh.hpp"
#include "domains/controlled/sim/mesh_raycaster.hpp"

namespace mmt::controlled {

enum class Scenario { Static, Translate, Rotate, Combined, Fast, Faster, Occlusion, TwoObjects, FiveObjects, Teleop,
                      Hidden };
Scenario parse_scenario(const std::string& name);  //!< ConfigError listing the valid names when unknown
const char* scenario_name(Scenario s);

struct SyntheticConfig {
  Intrinsics intrinsics;                                    //!< Kinect v1
  double camera_height_m = 0.70;                            //!< above the floor
  double camera_pitch_deg = 40.0;                           //!< optical axis below the horizon
  Eigen::Vector3d box_size_m = library_box_size_m();             //!< full edges: x longest, z shortest (height)
  //! The moving object as a mesh instead of the box (its own frame, resting on the floor on its lowest point;
  //! box_size_m is then its bounding box). Ray cast exactly against its triangles.
  std::shared_ptr<const TriangleMesh> object_mesh;
  Eigen::Vector3d box_start_m{-0.125, 0.0, 0.0};            //!< box centre on the floor (z is set to half height)
  double box_start_yaw_deg = 15.0;                          //!< about the floor normal
  Scenario scenario = Scenario::Static;
  double move_distance_m = 0.25;                            //!< translate: along world x
  double move_angle_deg = 25.0;                             //!< rotate: about the floor normal
  double combined_distance_m = 0.15;                        //!< combined: along world x while yawing
  double combined_angle_deg = 40.0;                         //!< combined: about the floor normal
  double fast_distance_m = 0.30;                            //!< fast: along world x in fast_move_s
  double fast_move_s = 0.5;                                 //!< cosine profile: peaks 0.94 m/s, 5.9 m/s²
  double faster_move_s = 0.32;                              //!< faster: the same distance, peaks 1.47 m/s, 14.5 m/s²
  double hold_s = 1.0;                                      //!< still time before each movement
  double move_s = 3.0;                                      //!< duration of each movement (there and back)
  //! occlusion: a vertical bar standing on the floor between camera and box, swept along world x across the
  //! box's line of sight (hiding up to ~40 % of it) with the same hold/move profile.
  Eigen::Vector3d occluder_size_m{0.035, 0.035, 0.45};
  double occluder_y_m = -0.40;                              //!< world y of the bar (camera at y ≈ −0.83)
  double occluder_sweep_m = 0.50;                           //!< bar travel, centred on the box
  //! hidden: the box moves as in translate while a panel between camera and box hides it completely for
  //! hidden_s from hidden_from_s on (lost tracking must be said, and the box found again).
  Eigen::Vector3d panel_size_m{0.7, 0.02, 0.6};
  double hidden_from_s = 2.0;
  double hidden_s = 1.0;
  //! two-objects: a second, static box beside the first (announced as a second object).
  Eigen::Vector3d second_box_size_m{0.12, 0.08, 0.05};
  Eigen::Vector3d second_box_start_m{0.15, 0.22, 0.0};
  double second_box_yaw_deg = -30.0;
  //! five-objects: the still objects behind the moving one (as in translate), each resting on the floor at
  //! (x, y) turned by yaw; a null mesh is a box of size_m. Empty: two boxes, a can and an L bracket. Another
  //! scenario renders the still objects it is given (none by default).
  struct StillObject {
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
    std::shared_ptr<const TriangleMesh> mesh;
    double x_m = 0, y_m = 0, yaw_deg = 0;
    std::string name;
    Symmetry symmetry = Symmetry::Box;
  };
  std::vector<StillObject> still_objects;
  //! Where five-objects puts its four still objects, in order: floor x, y (m) and yaw (deg).
  static constexpr double kStillSlots[4][3] = {{-0.22, 0.26, -30.0}, {0.02, 0.27, 10.0}, {0.22, 0.22, 0.0},
                                              {0.02, 0.45, 20.0}};
  double edge_hole_jump_m = 0.02;                           //!< depth step (m, or 2 % of z if larger) that makes a hole; 0 = none
  double noise_scale = 1.0;                                 //!< 0 disables the depth noise
  double dropout_probability = 0.005;                       //!< per pixel
  double min_range_m = 0.45;                                //!< Kinect v1 near limit
  double max_range_m = 4.0;                                 //!< Kinect v1 far limit
  bool quantize_disparity = true;
  std::uint64_t seed = 1;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const SyntheticConfig& config);

  //! Renders frame `index` (time index / fps): organized cloud plus the true box pose in the sensor frame.
  Frame render(std::uint64_t index) const;
  //! Renders frame `index` of a live world (world frame): its objects (the first is the frame's truth, the others
  //! its more_truth, in order) and the tool, a sphere of `tool_radius_m` at `tool` on a vertical rod of
  //! `rod_width_m` up to `rod_top_m`; they occlude one another.
  struct LiveObject {
    Pose pose;                                   //!< of the object's frame
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  //!< a box's full edges (unused for a mesh)
    std::shared_ptr<const MeshRaycaster> mesh;   //!< set: the object is this mesh (its own frame)
  };
  struct LiveWorld {
    std::vector<LiveObject> objects;
    std::optional<Eigen::Vector3d> tool;
    double tool_radius_m = 0.005;
    double rod_width_m = 0.008;
    double rod_top_m = 0.6;
  };
  Frame render_world(std::uint64_t index, const LiveWorld& world) const;

  //! True box pose in the world frame at time t (s): the scenario's motion, smooth (cosine) profile, periodic.
  Pose box_in_world(double t_s) const;
  //! five-objects: the still objects (the configured ones, or the default four) and their poses in the world.
  const std::vector<SyntheticConfig::StillObject>& still_objects() const { return still_; }
  Pose still_object_in_world(std::size_t k) const;
  //! The second box's pose in the world frame (two-objects scenario only).
  std::optional<Pose> second_box_in_world() const;
  //! The occluding bar's pose in the world frame at time t (occlusion scenario only).
  std::optional<Pose> occluder_in_world(double t_s) const;
  //! The hiding panel's pose at time t (hidden scenario, while it hides the box).
  std::optional<Pose> panel_in_world(double t_s) const;
  //! True camera pose in the world frame (T_world<-sensor).
  const Pose& sensor_in_world() const { return sensor_in_world_; }
  const SyntheticConfig& config() const { return config_; }

 private:
  struct SceneBox {
    Pose pose;
    Eigen::Vector3d size;
    const MeshRaycaster* mesh = nullptr;  // set: this shape is the mesh, `size` unused
  };
  double rest_height() const;  // height of the moving object's frame above the floor
  struct SceneSphere {
    Eigen::Vector3d centre;
    double radius;
  };
  Frame render_shapes(std::uint64_t index, const std::vector<SceneBox>& boxes,
                      const std::vector<SceneSphere>& spheres) const;
  std::vector<float> noiseless_depth(const std::vector<SceneBox>& boxes, const std::vector<SceneSphere>& spheres) const;

  SyntheticConfig config_;
  Pose sensor_in_world_;
  std::vector<Eigen::Vector3d> rays_;        // per pixel, sensor frame, z = 1
  std::vector<Eigen::Vector3d> rays_world_;  // the same directions in the world frame
  std::vector<float> floor_depth_;           // per pixel depth of the (static) floor, +inf when not seen
  std::vector<float> normal_table_;          // standard-normal quantiles: fast seeded Gaussian noise
  std::shared_ptr<const MeshRaycaster> raycaster_;  // of config_.object_mesh
  std::vector<SyntheticConfig::StillObject> still_;  // five-objects
  std::vector<std::shared_ptr<const MeshRaycaster>> still_raycasters_;  // one per still object (null: a box)
};

}  // namespace mmt::controlled
