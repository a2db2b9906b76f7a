#pragma once
// Likelihood of a rigid object's pose given one depth frame, fast enough for thousands of particles per frame.
// The object is a box (closed-form distance, the vectorised fast path) or a mesh (a precomputed distance field,
// distance_field.hpp, read trilinearly).
//  - Data term (thesis Eq. 3.3): every scene point is moved into the hypothesised object frame and its distance d
//    to the surface is read from the distance field (no search structure, no per-frame rebuild); each point
//    contributes log C = −log(1 + w·d²), with d clamped at max_distance. Summing logs is the log of the product of
//    coherences, a robust (Cauchy) per-point likelihood.
//  - Negative evidence: model surface points that face the camera at the hypothesised pose are projected into the
//    depth image; where the sensor saw *behind* them (free space where the box should be) they cost as much as a
//    scene point at max_distance. Occluded points (something in front) and missing data cost nothing.
// Scene points are held in structure-of-arrays float buffers, reserved once; log_likelihood() never allocates.
#include "domains/controlled/sensing/library_box.hpp"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "common/geometry.hpp"
#include "common/vector_clones.hpp"
#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/sensing/mesh.hpp"
#include "domains/controlled/tracking/distance_field.hpp"

namespace mmt::controlled {

//! What the likelihood needs of a mesh object, built once at start and shared by its trackers: the distance field
//! (2.5 mm cells, exact within the likelihood's 2 cm) and surface samples with normals for the negative evidence.
struct MeshShape {
  DistanceField field;
  std::vector<Eigen::Vector3f> visibility_points, visibility_normals;
  Eigen::Vector3d extent_m;  //!< of the mesh's axis-aligned bounding box in its frame
  std::shared_ptr<const TriangleMesh> mesh;
  //! What the mesh itself hides, found by turning its surface samples and reading the field: axial when turns
  //! about an axis (17°, 41°, 97°) leave 99 % of the samples within 1 mm of the surface, box when the half-turns
  //! about three axes do, else none. The turns are about the mesh's centre and principal axes (principal_frame),
  //! or its own axes through its centre, whatever its origin: `symmetry_frame` is the one found (z the axis of an
  //! axial mesh), in the mesh's frame.
  Symmetry symmetry = Symmetry::None;
  Pose symmetry_frame;
  //! `sample_spacing_m` of the visibility samples; 0: as many as a box's negative evidence has (kVisibilitySamples,
  //! 6 faces × 3 × 3), spread over the surface by area, so a mesh weighs its views at a box's cost.
  static constexpr int kVisibilitySamples = 54;
  static std::shared_ptr<const MeshShape> build(const TriangleMesh& mesh, double cell_m = 0.0025,
                                                double band_m = 0.02, double sample_spacing_m = 0.0);
};

struct ObjectLikelihoodConfig {
  Eigen::Vector3d box_size_m = library_box_size_m();  //!< full edges
  double coherence_weight = 1.0 / (0.006 * 0.006); //!< w of Eq. 3.3, m⁻² (1/σ² with σ ≈ the sensor noise at 1 m)
  double max_distance_m = 0.02;                  //!< distances beyond this count as this
  double visibility_tolerance_m = 0.015;         //!< measured depth this far behind the model surface = free space
  int model_points_per_face = 9;                 //!< negative-evidence samples per face (3 x 3 grid)
  std::size_t max_scene_points = 192;            //!< particles are weighed on at most this many points (refine uses all)
  std::shared_ptr<const MeshShape> mesh;         //!< a mesh object; null: the box of box_size_m
  //! The floor (sensor frame, normal towards the sensor) and the band above it a box's Gauss–Newton fit leaves out:
  //! a point whose camera ray enters the box at the hypothesised pose less than `floor_band_m` above the floor (or,
  //! when the ray misses the box, a point itself that low) does not pull. The floor cut removed the points its
  //! noise (along the ray: down as it goes deeper) took below the cut and kept those it took above, so what is left
  //! of a face near the floor is biased toward the camera; the ray's entry height has no noise, so leaving out a
  //! band above the cut by it leaves the rest unbiased. No floor (the default): nothing left out.
  std::optional<Plane> floor;
  double floor_band_m = 0.015;  //!< above the range-aware floor cut at ~1 m (4σ of the noise along the normal ≈ 11 mm)
};

//! Unsigned distance from a point in the box frame to the surface of a box with half extents h: the float twin of
//! mmt::signed_box_distance (common/geometry.hpp) for the vectorised hot loop; a test keeps the two equal.
inline float box_surface_distance(float x, float y, float z, const Eigen::Vector3f& h) {
  const float qx = std::abs(x) - h.x(), qy = std::abs(y) - h.y(), qz = std::abs(z) - h.z();
  const float ox = qx > 0 ? qx : 0, oy = qy > 0 ? qy : 0, oz = qz > 0 ? qz : 0;
  const float outside2 = ox * ox + oy * oy + oz * oz;
  const float inside = -(qx > qy ? (qx > qz ? qx : qz) : (qy > qz ? qy : qz));
  return outside2 > 0 ? std::sqrt(outside2) : inside;
}

class ObjectLikelihood {
 public:
  explicit ObjectLikelihood(const ObjectLikelihoodConfig& config);

  //! Loads the frame: the preprocessed points and, optionally, the organized depth image for visibility.
  void set_frame(const Cloud& object_points, const Cloud* organized, const Intrinsics* intrinsics);

  //! Log-likelihood (≤ 0, up to a constant) of the box centre frame at `box_in_sensor`.
  double log_likelihood(const Eigen::Isometry3f& box_in_sensor) const;
  //! The data term only, per point: fraction of scene points within `tol` of the surface at `pose`.
  double inlier_fraction(const Pose& box_in_sensor, double tol) const;
  //! How well the box at `pose` explains the points around it: of the scene points within `near_m` of its
  //! surface, the share within `tol`; 0 when fewer than `min_near` are near. Clutter farther away (another
  //! object, an occluder) does not lower it, a pose a centimetre off or an object gone from view does.
  double local_fit(const Pose& box_in_sensor, double tol, double near_m, std::size_t min_near) const;

  //! Gauss–Newton refinement of a pose on the data term (robust weights from Eq. 3.3), `iterations` steps with a
  //! Levenberg damping that keeps directions the visible faces do not constrain where they were. Points farther
  //! than the outlier distance do not pull; it starts at `reach_m` (0: max_distance_m) and shrinks linearly to
  //! max_distance_m over the steps, so a start a few centimetres off is pulled in and the end is as robust.
  //! `which`: every point, or the subsample the particles are weighed on (a quarter of the cost; for a proposal).
  enum class RefinePoints { All, Subsample };
  Pose refine(const Pose& start, int iterations, double reach_m = 0.0, RefinePoints which = RefinePoints::All) const;

  //! Negative evidence alone: how many of the model's samples facing the camera at `box_in_sensor` have free
  //! space measured behind them (0 without a depth image).
  int free_space_misses(const Eigen::Isometry3f& box_in_sensor) const;

  std::size_t scene_points() const { return count_; }
  const ObjectLikelihoodConfig& config() const { return config_; }

 private:
  float surface_distance(float x, float y, float z) const {  // unsigned, object frame
    return mesh_ ? std::abs(mesh_->field.signed_distance(x, y, z)) : box_surface_distance(x, y, z, half_);
  }
  // log_likelihood's terms: the data term of the box's closed form or of the mesh's field, and the negative
  // evidence of model surface seen in front of the measured depth.
  MMT_VECTOR_CLONES double box_data_term(const Eigen::Isometry3f& t) const;
  MMT_VECTOR_CLONES double mesh_data_term(const Eigen::Isometry3f& t) const;
  double visibility_term(const Eigen::Isometry3f& t) const;
  //! One Gauss–Newton step's normal equations (upper triangle of JᵀWJ, and JᵀWr) over `n` points (a multiple of
  //! kBlock, padding masked out) at `pose`, points farther than `cutoff` left out. Float, in blocks the compiler
  //! vectorises: a box's signed distance and gradient in closed form, a mesh's read from its field.
  MMT_VECTOR_CLONES void accumulate_normal_equations(const float* xs, const float* ys, const float* zs, const float* mask,
                                   std::size_t n, const Pose& pose, float cutoff,
                                   Eigen::Matrix<double, 6, 6>& jtj, Eigen::Matrix<double, 6, 1>& jtr) const;

  ObjectLikelihoodConfig config_;
  const MeshShape* mesh_ = nullptr;  // config_.mesh.get()
  Eigen::Vector3f half_;
  Eigen::Vector3f centre_ = Eigen::Vector3f::Zero();  // of a mesh's principal box, its frame; zero for a box
  Eigen::Matrix3f box_axes_ = Eigen::Matrix3f::Identity();  // that box's axes in the object frame
  float w_ = 0, d_max_ = 0, log_c_max_ = 0;
  Eigen::Vector3f floor_n_ = Eigen::Vector3f::Zero();  // config_.floor; zero: none
  float floor_d_ = 0, floor_band_ = -1e30f;
  static constexpr std::size_t kBlock = 16;  // points per vectorised block
  std::vector<float> xs_, ys_, zs_;  // the (subsampled) points the particles are weighed on, padded to kBlock
  std::vector<float> mask_;          // 1 for a point, 0 for padding
  std::size_t count_ = 0;            // points before padding
  std::size_t all_count_ = 0;        // every point, before padding
  std::vector<float> axs_, ays_, azs_, amask_;  // every point, for refine(), padded to kBlock as the subsample
  // Negative evidence: model samples (box frame) with outward normals, and a depth image.
  std::vector<Eigen::Vector3f> model_points_, model_normals_;
  // The organized frame of the latest set_frame() (not owned: it outlives the frame's updates).
  const pcl::PointXYZ* organized_ = nullptr;
  int image_w_ = 0, image_h_ = 0;
  bool have_depth_ = false;
  Intrinsics intrinsics_;
};

}  // namespace mmt::controlled
