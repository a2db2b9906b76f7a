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
  const tinyxml2::XMLError loaded = doc.LoadFile(path.c_str());
  // A missing file is the loader's to name; a file that is there but not XML made Fast DDS say "Error opening".
  if (loaded == tinyxml2::XML_ERROR_FILE_NOT_FOUND || loaded == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED) return;
  if (loaded != tinyxml2::XML_SUCCESS)
    throw ConfigError("QoS file '" + path + "' is not well-formed XML (" + (doc.ErrorStr() ? doc.ErrorStr() : "?") +
                      "); mend it (is it cut short?) or give another --qos file");
  const tinyxml2::XMLElement* root = doc.RootElement();
  // qos/secure.xml itself is a template: its certificate paths read @SECURITY_DIR@ until make-security.sh fills them.
  tinyxml2::XMLPrinter text;
  doc.Print(&text);
  if (std::string_view(text.CStr()).find("file://@SECURITY_DIR@") != std::string_view::npos)
    throw ConfigError("QoS file '" + path + "' is the secured profile's template (its certificates are "
                      "@SECURITY_DIR@/...): run scripts/make-security.sh DIR, then give --qos DIR/master.xml, "
                      "DIR/controlled.xml or DIR/observer.xml");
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
