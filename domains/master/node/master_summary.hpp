#pragma once
// The master's summary JSON at the end of a run (README "Summary JSON"): what was received and refused, the
// haptic loop's timing, corrections and model updates, transparency and pushes, the model error (--evaluate),
// the DDS and netem figures. Read after every thread has stopped.
#include <nlohmann/json.hpp>

#include "common/dds/participant.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/node/master_node.hpp"
#include "domains/master/node/network_thread.hpp"
#include "domains/master/node/telemetry.hpp"

namespace mmt::master {

nlohmann::json summary_json(const MasterConfig& c, const HapticLoop& loop, const PhysicsWorld& world,
                            const ModelMailbox& mailbox, const NetworkCounters& counters,
                            const NetworkThread& network, const Telemetry& tel, const dds::Participant& participant,
                            double duration_s);

}  // namespace mmt::master
