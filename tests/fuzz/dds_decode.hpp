#pragma once
// Decodes fuzz bytes as a DDS payload of type T exactly as our readers do (SafeTypeSupport: the generated CDR
// decoder that never throws), so the DDS input targets see what a hostile peer's sample would become.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/dds/participant.hpp"

namespace mmt::fuzz {

template <typename T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  if (size > 65000) return false;  // samples stay below the 64 KB fragmentation limit (mmt_types.idl)
  dds::SafeTypeSupport<T> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&payload, &out);
}

}  // namespace mmt::fuzz
