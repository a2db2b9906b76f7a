#pragma once
// Telemetry: the master's telemetry thread, one step() per period (250 Hz), each job in its own home: the
// haptic loop's samples drained (and logged to haptic.csv), the view fed, the operator's commands sent and the
// slave's states read (CommandChannel), where the slave met a face handed to the model (FaceObserver), force transparency and pushes (TransparencyMeter, PushMeter), the model
// against the truth with --evaluate (ModelErrorMeter), mmt/status (StatusPublisher). The clock is read here,
// once per step, and handed on: the meters never read it.
#include <memory>
#include <optional>
#include <string>

#include "common/csv_log.hpp"
#include "common/dds/participant.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/node/command_channel.hpp"
#include "domains/master/node/face_observer.hpp"
#include "domains/master/node/master_node.hpp"
#include "domains/master/node/model_error.hpp"
#include "domains/master/node/network_thread.hpp"
#include "domains/master/node/status_publisher.hpp"
#include "domains/master/node/transparency.hpp"
#include "domains/master/node/view.hpp"

namespace mmt::master {

class Telemetry {
 public:
  //! `truth` and `view` may be null (no --evaluate, no --view).
  Telemetry(const MasterConfig& c, dds::Participant& participant, HapticLoop& loop, ModelMailbox& mailbox,
            const TruthBoard* truth, const NetworkCounters& counters, NetworkThread& network, MasterView* view);

  void step();
  //! mmt/status; `start` is the node's start (monotonic), `fault` names a fault (empty: none).
  void publish_status(Nanos start, const std::string& fault);
  //! At the end of the run: the last push's real distance is measured against the truth now.
  void finish() { pushes_.finish(truth_); }

  const CommandChannel& commands() const { return commands_; }
  const TransparencyMeter& transparency() const { return transparency_; }
  nlohmann::json pushes_json() const { return pushes_.summary(transparency_); }
  //! The model against the truth; null without --evaluate.
  const ModelErrorMeter* model_error() const { return model_error_.get(); }

 private:
  void drain_haptic();
  void send_operator();
  void place_face(const SlaveSample& s);

  HapticLoop& loop_;
  ModelMailbox& mailbox_;
  const TruthBoard* truth_;
  const NetworkCounters& counters_;
  NetworkThread& network_;
  MasterView* view_;
  CommandChannel commands_;
  StatusPublisher status_;
  CsvLog haptic_log_;
  TransparencyMeter transparency_;
  PushMeter pushes_;
  FaceObserver faces_;
  bool use_faces_;
  std::unique_ptr<ModelErrorMeter> model_error_;  // --evaluate only
  std::optional<TelemetrySample> latest_;
  std::optional<TelemetrySample> view_haptic_;  // the newest tick, kept for the view across quiet periods
  int touching_ = -1;                           // the contact of the latest operator sample
};

}  // namespace mmt::master
