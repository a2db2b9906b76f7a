#pragma once
// The controlled node's report (internal to mmt::controlled): stage 5, mmt/status during the run; stage 6, the
// summary JSON at its end (README "Summary JSON"), with the estimation and remote-world sections of teleop.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/dds/participant.hpp"
#include "common/histogram.hpp"
#include "domains/controlled/node/acquisition.hpp"
#include "domains/controlled/node/controlled_node.hpp"
#include "domains/controlled/node/tracked_scene.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"
#include "domains/controlled/sim/remote_world.hpp"

namespace mmt::controlled::node {

//! Poses published, of every tracked object.
std::uint64_t poses_published(const TrackedScene& st);

//! Stage 5: mmt/status, every status period and once more after a fault (`fault` names it).
void publish_status(Writers& out, std::uint64_t seq, Nanos start, std::uint64_t tracked, const Histogram& track_ns,
                    const Acquisition& acq, const TrackedScene& st, double quality, const std::string& fault);

//! Stage 6: the summary (README "Summary JSON").
nlohmann::json summary_json(const ControlledConfig& c, const FrameSource& source, const Preprocessor& pre,
                            const TrackedScene& st, const Acquisition& acq, const Histogram& track_ns,
                            const Histogram& particles, std::uint64_t tracked, double elapsed, const Writers& out,
                            const dds::Participant& participant, const Recorder* recorder);

//! The summary's `estimation`: per box of the remote world, what was learned and what was sent.
nlohmann::json estimation_json(const TrackedScene& st, const Slave& slave);

//! Evaluation: how far each box of the remote world moved over the run (its truth, start to end).
nlohmann::json world_json(const RemoteWorld& world, const std::vector<Pose>& start);

}  // namespace mmt::controlled::node
