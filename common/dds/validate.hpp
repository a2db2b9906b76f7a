#pragma once
// Validation of received samples: the one home for the ranges a sample from the network must meet before any
// of our code uses it. Any process on the domain can write any bytes that decode as an IDL type (another DDS
// implementation, a fuzzer, a broken peer), so every reader checks every sample here first; a rejected sample is
// counted by the caller and never reaches a model, a controller or a sequence gate.
// Each check returns nullptr when the sample is usable, else a short static reason (no allocation, so the
// checks may run on any thread). The ranges are those our constructors demand (PhysicsWorld::prepare_box and
// add(), the slave's workspace) widened only to what a physical scene allows.
#include "mmt_types.h"

namespace mmt::dds {

namespace limits {
inline constexpr double kMinEdgeM = 0.002;        //!< > 2 × the local model's collision margin (0.5 mm)
inline constexpr double kMaxEdgeM = 10.0;
inline constexpr double kMaxMassKg = 1000.0;
inline constexpr double kMaxFriction = 10.0;
inline constexpr double kMaxPositionM = 100.0;    //!< |p| in the environment frame: further is absurd for a scene
inline constexpr double kMaxSpeedMPerS = 20.0;    //!< a tracked object or a hand faster than this is noise
inline constexpr double kMaxSpinRadPerS = 100.0;
inline constexpr double kUnitTolerance = 0.02;    //!< |q|² within 1 ± this (±1 % on |q|)
inline constexpr double kMaxForceN = 1000.0;
inline constexpr unsigned kMaxObjectId = 2147483647u;  //!< ids are ints in the contact vocabulary; 0 is the floor
}  // namespace limits

const char* check(const mmt::msg::SceneInfo& s);
const char* check(const mmt::msg::ObjectDescriptor& d);
const char* check(const mmt::msg::ObjectPose& p);
const char* check(const mmt::msg::OperatorState& o);
const char* check(const mmt::msg::NodeStatus& s);
const char* check(const mmt::msg::SlaveState& s);

//! Building blocks, shared with the checks of later types.
bool finite(const mmt::msg::Vec3& v);
bool unit(const mmt::msg::Quat& q);
double norm(const mmt::msg::Vec3& v);

}  // namespace mmt::dds
