#pragma once
// The set of tracks of a run: every tracked object from start-up to the end, through its losses. One detection
// (detect_object) places an object wherever one is placed — at start-up in mmt-controlled and mmt-track-eval, and
// again after a loss: the box detection (sensing/detection.hpp) finds the cluster of the object's edges, sorted
// longest first as it reports them, and a mesh object is then placed by its own fit (mesh_detection.hpp), so its
// tracker restarts at the mesh's pose, never at the cluster's box. Per frame, step() gives each object its share
// of the points (those outside the other tracked objects), re-detects it while it is lost, else updates its
// tracker and its LossMonitor, which says when it is lost (the last good pose is then held, quality 0).
// Knows no ground truth and no DDS: the node publishes, the evaluation scores.
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "domains/controlled/sensing/detection.hpp"
#include "domains/controlled/sensing/object_library.hpp"
#include "domains/controlled/tracking/loss_monitor.hpp"
#include "domains/controlled/tracking/mesh_detection.hpp"
#include "domains/controlled/tracking/tracker_factory.hpp"

namespace mmt::controlled {

//! What detection knows of the scene besides the points: the floor, and the organized frame for a mesh's fit.
struct DetectionScene {
  Plane floor;
  double floor_cut_m = 0.0;                //!< points at most this far above the floor are floor
  const Cloud* organized = nullptr;        //!< the organized frame (a mesh fit's negative evidence), or null
  const Intrinsics* intrinsics = nullptr;  //!< with `organized`
};

//! An object found: the cluster and its box, and the object's own pose (the box's, or the mesh's fit).
struct ObjectDetection {
  Detection detection;  //!< box frame: x along the longest edge
  Pose pose;            //!< the object's frame in the sensor frame
};

//! Detects the object of edges `edges_m` (any order) among `points` (sensor frame); a `mesh` object is then
//! placed by its own fit. Nothing when no cluster qualifies; a cluster of another size is returned with
//! `detection.size_matches` false (the caller decides).
std::optional<ObjectDetection> detect_object(const Cloud& points, const DetectionScene& scene, DetectionConfig config,
                                             const Eigen::Vector3d& edges_m,
                                             const std::shared_ptr<const MeshShape>& mesh);

//! One tracked object of the run.
struct Track {
  std::uint32_t id = 0;
  ObjectEntry entry;                        //!< name, edges, material; a mesh's symmetry resolved
  std::shared_ptr<const MeshShape> shape;   //!< a mesh's distance field (null for a box)
  std::unique_ptr<Tracker> tracker;
  Pose start_in_sensor;                     //!< its first pose
  const char* init = "detection";           //!< how the first pose was found: "detection" or "truth"
  LossMonitor loss;                         //!< says when it is lost
  Pose held_in_sensor;                      //!< the last pose tracked with support
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  //!< the tracker's latest, m/s (zero while lost)
  Cloud input;                              //!< its share of the frame (capacity reused)
  PrincipalBox box;                         //!< its box in its frame: a mesh's object_box, else its edges
  //! What its rotation error leaves out: a box's half-turns, a mesh's own symmetry.
  Symmetry symmetry() const { return entry.geometry ? entry.symmetry : Symmetry::Box; }
  //! Where that symmetry lies in the object's frame (identity for a box).
  Pose symmetry_frame() const { return entry.geometry ? entry.symmetry_frame : Pose{}; }
};

struct TrackSetConfig {
  TrackerSettings tracker;           //!< every object's; its edges, mesh, symmetry and seed (+ index) per object
  DetectionConfig detection;         //!< start-up and re-detection
  double other_object_margin_m = 0.02;  //!< around another tracked object, points are that object's
  std::uint32_t first_id = 1;        //!< the first track's id; the others follow
};

//! One object's frame, as step() leaves it.
struct TrackStep {
  TrackResult result;            //!< the tracker's; while lost the held pose with quality 0
  const Cloud* points = nullptr;  //!< the object's share of the frame
  bool lost = false;
  bool updated = false;          //!< the tracker ran (it does not while the object is lost)
  Nanos update_ns = 0;           //!< the tracker's update, when it ran
};

class TrackSet {
 public:
  //! `floor`, `floor_cut_m`: the floor learned on the first frame (preprocess.hpp).
  TrackSet(TrackSetConfig config, const Plane& floor, double floor_cut_m);

  //! Adds a track that starts at `start_in_sensor` (a truth start, or a pose detect_start found).
  Track& add(const ObjectEntry& entry, const Pose& start_in_sensor, const char* init);
  //! Start-up: detects `entry` in `frame` among the points outside the tracks added so far, places it and adds
  //! its track (the last of tracks()). RuntimeError when nothing is found, or a cluster of another size (the
  //! first object only: allowed with DetectionConfig::accept_size_mismatch, said with a warning).
  ObjectDetection detect_start(const ObjectEntry& entry, const Cloud& frame, const Intrinsics& intrinsics);

  //! One frame of object `k`: `all` are the frame's preprocessed points (sensor frame), `organized` the frame.
  TrackStep step(std::size_t k, const Cloud& all, const Cloud* organized, const Intrinsics& intrinsics,
                 Nanos capture_ns, std::uint64_t seq, bool touched = false);

  std::vector<Track>& tracks() { return tracks_; }
  const std::vector<Track>& tracks() const { return tracks_; }
  std::size_t size() const { return tracks_.size(); }
  //! Where each object is (its latest pose and its edges): the others' points are left out of its input.
  const std::vector<BoxRegion>& regions() const { return regions_; }
  //! The image window the next frame's preprocessing needs (object_window of every track, `margin_m` around each,
  //! swept by its velocity over `dt_s`, united); empty — the whole image — while any object is lost (re-detection
  //! looks everywhere) or before the first track.
  PixelWindow window(const Intrinsics& intrinsics, double dt_s, double margin_m) const;

 private:
  std::shared_ptr<const MeshShape> shape_of(const std::shared_ptr<const TriangleMesh>& mesh);
  bool redetect(Track& t, const Cloud& points, const Cloud* organized, const Intrinsics& intrinsics,
                std::uint64_t seq);

  TrackSetConfig config_;
  Plane floor_;
  double floor_cut_m_;
  std::vector<Track> tracks_;  // references stay valid until the next add
  std::vector<BoxRegion> regions_;
  // Each mesh's distance field is built once: detection places the mesh with the field its tracker then reads.
  std::vector<std::pair<const TriangleMesh*, std::shared_ptr<const MeshShape>>> shapes_;
};

}  // namespace mmt::controlled
