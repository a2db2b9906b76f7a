#pragma once
// NetworkThread: all of the master's DDS input on one thread it owns, one WaitSet over the readers (scene,
// objects, poses, slave states and, with --evaluate, the truth); each sample goes to NetworkInput (validation,
// gates, the mailbox). An exception ends the thread and is reported through failed()/fault_reason(), so the
// node stops its other threads and says why.
#include <atomic>
#include <memory>
#include <string>

#include "common/dds/participant.hpp"
#include "domains/master/node/network_input.hpp"

namespace mmt::master {

class NetworkThread {
 public:
  //! `truth` may be null (no --evaluate): mmt/ground_truth is then not subscribed to at all.
  NetworkThread(dds::Participant& participant, ModelMailbox& mailbox, TruthBoard* truth, NetworkCounters& counters);

  //! A slave executes the operator's commands: its mmt/slave writer is matched (any thread).
  bool slave_present() const { return slave_->matched() > 0; }
  NetworkInput& input() { return input_; }

  //! Deadline misses and liveliness losses of the pose stream (QoS in the poses profiles).
  dds::EndpointHealth pose_health() const { return poses_->health(); }
  //! The thread stopped on an exception (any thread); why, after failed().
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  const std::string& fault_reason() const { return fault_reason_; }

  //! The thread's body: waits on the readers (20 ms at most) and drains them until `stop`.
  void run(const std::atomic<bool>& stop);

 private:
  void drain();

  NetworkInput input_;
  std::unique_ptr<dds::Reader<mmt::msg::SceneInfo>> scene_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectDescriptor>> objects_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> poses_;
  std::unique_ptr<dds::Reader<mmt::msg::ObjectPose>> truth_;  // --evaluate only
  std::unique_ptr<dds::Reader<mmt::msg::SlaveState>> slave_;
  dds::ReadySet ready_;
  std::atomic<bool> failed_{false};
  std::string fault_reason_;  // written before failed_ (release)
};

}  // namespace mmt::master
