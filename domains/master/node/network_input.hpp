#pragma once
// The master's handling of received samples, without DDS: NetworkThread (network_thread.hpp) takes samples from
// its readers and hands each one here; the fuzz target and the unit tests feed decoded samples the same way.
// Every sample passes dds::check first; a rejected one is counted and goes no further: not into the model, not
// into a PoseGate (so a flood of invalid samples cannot push the real stream out). Discovery builds bodies off
// the haptic thread, a descriptor with a newer model revision carries learned mass and friction to the body it
// has (the geometry must not change), poses go to the mailbox, ground truth (only with a TruthBoard, --evaluate) to the board.
// One thread calls the on_*() methods; the counters may be read from any thread.
#include <atomic>
#include <array>
#include <functional>
#include <string>
#include <cstdint>

#include "common/lockfree.hpp"

#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/node/pose_gate.hpp"
#include "domains/master/node/truth_board.hpp"
#include "mmt_types.h"

namespace mmt::master {

struct NetworkCounters {
  std::atomic<std::uint64_t> poses_received{0};
  std::atomic<std::uint64_t> poses_rejected{0};      // failed dds::check (invalid values)
  std::atomic<std::uint64_t> poses_unknown_object{0};
  std::atomic<std::uint64_t> poses_duplicate{0};     // frame_seq repeated (PoseGate)
  std::atomic<std::uint64_t> poses_out_of_order{0};  // capture stamp not newer than the last accepted
  std::atomic<std::uint64_t> poses_bad_stamp{0};     // capture stamp absurd: <= 0, in the future, too old
  std::atomic<std::uint64_t> poses_lost{0};          // valid poses saying the tracker lost the object
  std::atomic<std::uint64_t> pose_stream_restarts{0};  // frame_seq went back with a newer stamp: a new publisher
  std::atomic<std::uint64_t> truth_received{0};
  std::atomic<std::uint64_t> truth_rejected{0};
  std::atomic<std::uint64_t> objects_received{0};
  std::atomic<std::uint64_t> objects_rejected{0};
  std::atomic<std::uint64_t> scenes_rejected{0};
  std::atomic<bool> scene_received{false};
  std::atomic<bool> detected_start{false};  // some object's first pose came from detection
  std::atomic<bool> truth_start{false};     // some object's first pose came from the truth
  std::atomic<std::uint64_t> model_updates_received{0};  // descriptors with a new model revision, valid
  std::atomic<std::uint64_t> model_updates_rejected{0};  // ... invalid, or changing what an update may not
  std::atomic<std::uint64_t> slave_received{0};
  std::atomic<std::uint64_t> slave_rejected{0};
};

//! A slave state as plain data, network thread → telemetry thread (transparency pairing).
struct SlaveSample {
  std::uint64_t command_seq = 0;
  bool holding = true;
  std::array<double, 3> contact_force{};  //!< the environment's force on the tool, N
  std::array<double, 3> tool_position{};  //!< the tool's centre, environment frame, m
  std::int32_t contact_id = -1;
  std::array<std::uint8_t, 16> following_writer{};  //!< GUID of the operator writer it executes (0: none)
};

class NetworkInput {
 public:
  //! `truth` may be null: ground truth is then ignored (it is not subscribed to without --evaluate).
  NetworkInput(ModelMailbox& mailbox, TruthBoard* truth, NetworkCounters& counters)
      : mailbox_(mailbox), truth_board_(truth), counters_(counters) {}

  //! `found` is called (on the network thread) with the object id of each object named `name` once it is
  //! modelled (--sim-target NAME).
  void aim_at_name(std::string name, std::function<void(std::uint32_t)> found) {
    aim_name_ = std::move(name);
    aim_found_ = std::move(found);
  }
  void on_scene(const mmt::msg::SceneInfo& scene);
  void on_object(const mmt::msg::ObjectDescriptor& d);
  void on_pose(const mmt::msg::ObjectPose& s, bool truth);
  void on_slave(const mmt::msg::SlaveState& s);
  //! Valid slave states, for the telemetry thread (full: the oldest unpaired are dropped, counted by the caller).
  SpscRing<SlaveSample, 1024>& slave_states() { return slave_states_; }

 private:
  void reject_object(const mmt::msg::ObjectDescriptor& d, const char* why);
  void on_update(int slot, const mmt::msg::ObjectDescriptor& d);

  ModelMailbox& mailbox_;
  TruthBoard* truth_board_;
  NetworkCounters& counters_;
  PoseGate pose_gate_, truth_gate_;
  SpscRing<SlaveSample, 1024> slave_states_;
  std::array<std::uint32_t, ModelMailbox::kMaxObjects> revision_{};  // the latest model revision per slot
  std::array<int, ModelMailbox::kMaxObjects> shape_{};  // the shape each slot was modelled with
  std::string aim_name_;
  std::function<void(std::uint32_t)> aim_found_;
};

}  // namespace mmt::master
