#include "common/dds/qos_check.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <string_view>
#include <vector>

#include "common/error.hpp"

namespace mmt::dds {
namespace {

// The children Fast DDS 2.9's XML parser reads (XMLParser::fillParticipantAttributes and its caller).
const std::vector<std::string_view> kParticipantChildren = {"domainId", "rtps"};
const std::vector<std::string_view> kRtpsChildren = {
    "name",           "defaultUnicastLocatorList", "defaultMulticastLocatorList", "default_external_unicast_locators",
    "ignore_non_matching_locators", "sendSocketBufferSize", "listenSocketBufferSize", "builtin", "port",
    "userData",       "participantID",           "throughputController",        "userTransports",
    "useBuiltinTransports", "propertiesPolicy",  "allocation",                  "prefix"};

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (const auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

void check_children(const std::string& path, const tinyxml2::XMLElement& parent, const std::string& what,
                    const std::vector<std::string_view>& known) {
  for (const tinyxml2::XMLElement* e = parent.FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    if (std::find(known.begin(), known.end(), std::string_view(e->Name())) != known.end()) continue;
    throw ConfigError("QoS file '" + path + "', line " + std::to_string(e->GetLineNum()) + ": " + what +
                      " has an unknown element <" + e->Name() + ">; Fast DDS 2.9 reads there: " + join(known));
  }
}

// <dds><profiles>…</profiles></dds>, or <profiles> as the root (both are accepted by Fast DDS); null when none.
const tinyxml2::XMLElement* first_profiles(const tinyxml2::XMLDocument& doc) {
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) return nullptr;
  return std::string_view(root->Name()) == "profiles" ? root : root->FirstChildElement("profiles");
}

}  // namespace

bool defines_endpoint_profiles(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) return false;
  const tinyxml2::XMLElement* profiles = first_profiles(doc);
  for (; profiles != nullptr; profiles = profiles->NextSiblingElement("profiles")) {
    if (profiles->FirstChildElement("data_writer") != nullptr || profiles->FirstChildElement("data_reader") != nullptr)
      return true;
    if (profiles == doc.RootElement()) break;
  }
  return false;
}

void check_qos_elements(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) return;  // the loader says what is wrong
  const tinyxml2::XMLElement* root = doc.RootElement();
  const tinyxml2::XMLElement* profiles = first_profiles(doc);
  for (; profiles != nullptr; profiles = profiles->NextSiblingElement("profiles")) {
    for (const tinyxml2::XMLElement* p = profiles->FirstChildElement("participant"); p != nullptr;
         p = p->NextSiblingElement("participant")) {
      const char* name = p->Attribute("profile_name");
      const std::string what = std::string("<participant profile_name=\"") + (name != nullptr ? name : "") + "\">";
      check_children(path, *p, what, kParticipantChildren);
      for (const tinyxml2::XMLElement* r = p->FirstChildElement("rtps"); r != nullptr; r = r->NextSiblingElement("rtps"))
        check_children(path, *r, what + "'s <rtps>", kRtpsChildren);
    }
    if (profiles == root) break;
  }
}

}  // namespace mmt::dds
