// The depth source named on the command line: the synthetic Kinect scene, a recording (pcd:DIR), an OpenNI2
// device or file, or a Kinect v1 through libfreenect.
#include <memory>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/node/controlled_node.hpp"
#include "domains/controlled/sensing/sources/freenect_source.hpp"
#include "domains/controlled/sensing/sources/openni_source.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"

namespace mmt::controlled {

std::unique_ptr<FrameSource> make_source(const ControlledConfig& c, SyntheticSource::LiveWorld live) {
  const auto after = [&](const char* prefix) { return c.source.substr(std::string(prefix).size()); };
  if (c.source == "synthetic") return std::make_unique<SyntheticSource>(c.synthetic, std::move(live));
  if (c.source.rfind("pcd:", 0) == 0 && c.source.size() > 4)
    return std::make_unique<PcdSource>(PcdSourceConfig{after("pcd:")});
  if (c.source == "openni") return std::make_unique<OpenNiSource>(OpenNiConfig{});
  if (c.source.rfind("openni:", 0) == 0) return std::make_unique<OpenNiSource>(OpenNiConfig{after("openni:")});
  if (c.source == "freenect") return std::make_unique<FreenectSource>(FreenectConfig{});
  throw ConfigError("unknown source '" + c.source + "'; use synthetic, pcd:DIR, openni[:URI] or freenect");
}

}  // namespace mmt::controlled
