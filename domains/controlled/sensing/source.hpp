#pragma once
// Depth sources behind one interface (chosen with --source): each yields Frames (organized cloud in the sensor
// frame, capture stamp, optional ground truth) until it ends. Live devices pace themselves (next() blocks until
// the next frame); synthetic and recorded sources are paced by the caller at nominal_fps(), or run as fast as
// the pipeline goes. Only the pipeline's acquisition thread calls next().
#include <memory>
#include <optional>
#include <vector>
#include <string>

#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

//! An object a source knows of beside the first (the synthetic two-objects scene's second box).
struct FurtherObject {
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  //!< full edges, longest first (a mesh: its bounding box)
  std::optional<Pose> truth_in_sensor;                //!< evaluation only; never given to a tracker
  std::shared_ptr<const TriangleMesh> mesh;           //!< set: the object is this mesh, in its frame
  std::string name;                                   //!< empty: "box:LxWxH"
  Symmetry symmetry = Symmetry::Box;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  //! The next frame, or nothing at the end of a finite source. Throws RuntimeError on a device failure.
  virtual std::optional<Frame> next() = 0;
  virtual const Intrinsics& intrinsics() const = 0;
  //! True when next() blocks until the device delivers (no caller pacing needed).
  virtual bool self_paced() const = 0;
  //! e.g. "synthetic:translate", "pcd:/data/seq"
  virtual std::string description() const = 0;
  //! Objects in the scene beside the first that the source knows of (tracked as well); none by default.
  virtual std::vector<FurtherObject> further_objects() const { return {}; }
};

}  // namespace mmt::controlled
