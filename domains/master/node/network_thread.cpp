#include "domains/master/node/network_thread.hpp"

#include "common/dds/names.hpp"
#include "common/thread.hpp"

namespace mmt::master {

NetworkThread::NetworkThread(dds::Participant& participant, ModelMailbox& mailbox, TruthBoard* truth,
                             NetworkCounters& counters)
    : input_(mailbox, truth, counters),
      scene_(participant.make_reader<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneReader)),
      objects_(participant.make_reader<mmt::msg::ObjectDescriptor>(dds::topic::kObjects,
                                                                   dds::profile::kObjectsReader)),
      poses_(participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesReader)),
      slave_(participant.make_reader<mmt::msg::SlaveState>(dds::topic::kSlave, dds::profile::kSlaveReader)) {
  if (truth)
    truth_ = participant.make_reader<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesReader);
  ready_.attach(*scene_);
  ready_.attach(*objects_);
  ready_.attach(*poses_);
  ready_.attach(*slave_);
  if (truth_) ready_.attach(*truth_);
}

void NetworkThread::run(const std::atomic<bool>& stop) {
  set_thread_name("mmt-network");
  try {
    while (!stop.load()) {
      ready_.wait(0.02);
      drain();
    }
  } catch (const std::exception& e) {
    fault_reason_ = std::string("network thread: ") + e.what();
    failed_.store(true, std::memory_order_release);
  }
}

void NetworkThread::drain() {
  mmt::msg::SceneInfo scene;
  while (scene_->take(scene)) input_.on_scene(scene);
  mmt::msg::ObjectDescriptor d;
  while (objects_->take(d)) input_.on_object(d);
  mmt::msg::ObjectPose p;
  while (poses_->take(p)) input_.on_pose(p, false);
  while (truth_ && truth_->take(p)) input_.on_pose(p, true);
  mmt::msg::SlaveState st;
  while (slave_->take(st)) input_.on_slave(st);
}

}  // namespace mmt::master
