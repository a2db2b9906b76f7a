#include "common/netem/netem_transport.hpp"

#include <chrono>
#include <condition_variable>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "common/netem/netem_model.hpp"
#include "common/thread.hpp"

namespace mmt::netem {
namespace {

namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::octet;
using SteadyClock = std::chrono::steady_clock;

Nanos steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch()).count();
}

std::shared_ptr<rtps::UDPv4TransportDescriptor> bound_udp(const std::string& address) {
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  // Only the address asked for (another host's interface, --interface), "*" every interface, else never off
  // this host.
  if (address != "*") udp->interfaceWhiteList = {address.empty() ? std::string("127.0.0.1") : address};
  udp->maxInitialPeersRange = kLoopbackPeersRange;  // a chaining transport takes the peers' ports from here
  return udp;
}

struct NetemDescriptor final : rtps::ChainingTransportDescriptor {
  NetemDescriptor(const NetemSpec& s, std::shared_ptr<NetemStats> st, const std::string& address)
      : ChainingTransportDescriptor(bound_udp(address)), spec(s), stats(std::move(st)) {}
  rtps::TransportInterface* create_transport() const override;

  NetemSpec spec;
  std::shared_ptr<NetemStats> stats;
};

class NetemTransport final : public rtps::ChainingTransport {
 public:
  explicit NetemTransport(const NetemDescriptor& d)
      : ChainingTransport(d), descriptor_(d), model_(d.spec, steady_now_ns()), worker_([this] { run(); }) {}

  ~NetemTransport() override {
    {
      std::lock_guard q(queue_mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
    // The low-level receive threads call receive(); stop them while this object is still whole.
    low_level_transport_.reset();
  }

  rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low_sender, const octet* buffer, uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin, eprosima::fastrtps::rtps::LocatorsIterator* end,
            const SteadyClock::time_point& timeout) override {
    return low_sender->send(buffer, size, begin, end, timeout);
  }

  void receive(rtps::TransportReceiverInterface* next, const octet* buffer, uint32_t size, const Locator_t& local,
               const Locator_t& remote) override {
    auto& stats = *descriptor_.stats;
    stats.received.fetch_add(1, std::memory_order_relaxed);
    if (stats.tap) stats.tap(buffer, size);
    if (stats.drop_if && stats.drop_if(buffer, size)) {
      stats.dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    std::lock_guard q(queue_mutex_);
    if (stop_) return;
    const PacketFate fate = model_.next(steady_now_ns(), size);
    if (fate.copies == 0) {
      stats.dropped.fetch_add(1, std::memory_order_relaxed);
      if (fate.outage) stats.outage_dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (fate.copies > 1) stats.duplicated.fetch_add(1, std::memory_order_relaxed);
    if (fate.reordered) stats.reordered.fetch_add(1, std::memory_order_relaxed);
    const bool new_front = queue_.empty() || fate.due_ns < queue_.begin()->first.first;
    for (int i = 0; i < fate.copies; ++i)  // the buffer is only valid during this call: copy it
      queue_.emplace(Key{fate.due_ns, seq_++}, Packet{next, local, remote, std::vector<octet>(buffer, buffer + size)});
    if (new_front) cv_.notify_one();
  }

  bool CloseInputChannel(const Locator_t& locator) override {
    purge(locator);
    const bool closed = ChainingTransport::CloseInputChannel(locator);
    purge(locator);  // anything its receive thread queued while it was stopping
    return closed;
  }

 private:
  using Key = std::pair<Nanos, std::uint64_t>;  // (due, arrival order): FIFO among equal due times
  struct Packet {
    rtps::TransportReceiverInterface* next;
    Locator_t local;
    Locator_t remote;
    std::vector<octet> bytes;
  };

  static bool same_channel(const Locator_t& a, const Locator_t& b) { return a.kind == b.kind && a.port == b.port; }

  void purge(const Locator_t& locator) {
    std::lock_guard d(deliver_mutex_);
    std::lock_guard q(queue_mutex_);
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (same_channel(it->second.local, locator)) {
        it = queue_.erase(it);
        descriptor_.stats->purged.fetch_add(1, std::memory_order_relaxed);
      } else {
        ++it;
      }
    }
  }

  void run() {
    set_thread_name("mmt-netem");
    std::vector<Packet> due;
    while (true) {
      {
        std::unique_lock q(queue_mutex_);
        while (!stop_ && (queue_.empty() || queue_.begin()->first.first > steady_now_ns())) {
          if (queue_.empty()) cv_.wait(q);
          else cv_.wait_until(q, SteadyClock::time_point(std::chrono::nanoseconds(queue_.begin()->first.first)));
        }
        if (stop_) return;
      }
      // Pop under the delivery lock, so a channel closed meanwhile has been purged before we look.
      std::lock_guard d(deliver_mutex_);
      {
        std::lock_guard q(queue_mutex_);
        const Nanos now = steady_now_ns();
        while (!queue_.empty() && queue_.begin()->first.first <= now) {
          due.push_back(std::move(queue_.begin()->second));
          queue_.erase(queue_.begin());
        }
      }
      for (auto& p : due) {
        p.next->OnDataReceived(p.bytes.data(), static_cast<uint32_t>(p.bytes.size()), p.local, p.remote);
        descriptor_.stats->delivered.fetch_add(1, std::memory_order_relaxed);
      }
      due.clear();
    }
  }

  NetemDescriptor descriptor_;
  std::mutex deliver_mutex_;  // held while calling into Fast DDS; taken before queue_mutex_
  std::mutex queue_mutex_;
  std::condition_variable cv_;
  NetemModel model_;                     // guarded by queue_mutex_
  std::map<Key, Packet> queue_;          // guarded by queue_mutex_
  std::uint64_t seq_ = 0;                // guarded by queue_mutex_
  bool stop_ = false;                    // guarded by queue_mutex_
  std::thread worker_;                   // last: starts once everything above exists
};

rtps::TransportInterface* NetemDescriptor::create_transport() const { return new NetemTransport(*this); }

}  // namespace

nlohmann::json netem_json(const NetemSpec& spec, const NetemStats& stats) {
  return {{"spec", spec.describe()},          {"received", stats.received.load()},
          {"dropped", stats.dropped.load()},   {"duplicated", stats.duplicated.load()},
          {"reordered", stats.reordered.load()}, {"delivered", stats.delivered.load()},
          {"purged", stats.purged.load()}, {"outage_dropped", stats.outage_dropped.load()}};
}

std::shared_ptr<rtps::TransportDescriptorInterface> make_netem_transport(const NetemSpec& spec,
                                                                        std::shared_ptr<NetemStats> stats,
                                                                        const std::string& interface_address) {
  return std::make_shared<NetemDescriptor>(spec, std::move(stats), interface_address);
}

}  // namespace mmt::netem
