#pragma once
// What Fast DDS 2.9 does not say about a QoS file: it ignores an element it does not know directly under
// <participant>, and refuses one inside <rtps> without naming it. check_qos_elements names it first: each
// <participant>'s children and its <rtps>'s children must be elements Fast DDS 2.9 reads there.
#include <string>

namespace mmt::dds {

//! ConfigError "QoS file 'PATH', line N: <participant profile_name="P"> has an unknown element <X>; Fast DDS 2.9
//! reads there: …" for the first such element. A file that is missing or is not well-formed XML passes (the
//! loader reports those, with Fast DDS's words).
void check_qos_elements(const std::string& path);

//! Whether the file defines a <data_writer> or <data_reader> profile (false when missing or not well-formed).
bool defines_endpoint_profiles(const std::string& path);

}  // namespace mmt::dds
