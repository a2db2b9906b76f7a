#pragma once
// Topic and QoS profile names: the one place code names what qos/*.xml defines. Every participant profiles file
// (qos/mmt.xml, lan, wan, compose, secure) provides kParticipant; qos/endpoints.xml, loaded beside it, provides
// every endpoint profile.
#include <array>

namespace mmt::dds {

namespace topic {
inline constexpr const char* kScene = "mmt/scene";
inline constexpr const char* kObjects = "mmt/objects";
inline constexpr const char* kPoses = "mmt/poses";
inline constexpr const char* kGroundTruth = "mmt/ground_truth";
inline constexpr const char* kOperator = "mmt/operator";
inline constexpr const char* kSlave = "mmt/slave";
inline constexpr const char* kStatus = "mmt/status";
}  // namespace topic

namespace profile {
inline constexpr const char* kParticipant = "mmt_participant";
inline constexpr const char* kSceneWriter = "scene_writer";
inline constexpr const char* kSceneReader = "scene_reader";
inline constexpr const char* kObjectsWriter = "objects_writer";
inline constexpr const char* kObjectsReader = "objects_reader";
inline constexpr const char* kPosesWriter = "poses_writer";  // also mmt/ground_truth
inline constexpr const char* kPosesReader = "poses_reader";
inline constexpr const char* kOperatorWriter = "operator_writer";
inline constexpr const char* kOperatorReader = "operator_reader";
inline constexpr const char* kSlaveWriter = "slave_writer";
inline constexpr const char* kSlaveReader = "slave_reader";
inline constexpr const char* kStatusWriter = "status_writer";
inline constexpr const char* kStatusReader = "status_reader";
//! Every endpoint profile above, writers and readers (for the checks that every profile file provides them).
inline constexpr std::array<const char*, 6> kWriters = {kSceneWriter,    kObjectsWriter, kPosesWriter,
                                                        kOperatorWriter, kSlaveWriter,   kStatusWriter};
inline constexpr std::array<const char*, 6> kReaders = {kSceneReader,    kObjectsReader, kPosesReader,
                                                        kOperatorReader, kSlaveReader,   kStatusReader};
}  // namespace profile

}  // namespace mmt::dds
