#include "server/connection_cap.h"

#include <algorithm>

namespace fedec::server {

int ConnectionCap(int max_connections, std::optional<int64_t> descriptor_limit,
                  int descriptors_at_start, int file_slots) {
  if (!descriptor_limit) return std::max(1, max_connections);
  const int64_t spare =
      *descriptor_limit - descriptors_at_start - kReservedDescriptors - file_slots;
  const int64_t fit = spare / kDescriptorsPerConnection;
  return static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(max_connections, fit)));
}

int64_t DescriptorsWanted(int max_connections, int descriptors_at_start, int file_slots) {
  return int64_t{descriptors_at_start} + kReservedDescriptors + file_slots +
         int64_t{kDescriptorsPerConnection} * max_connections;
}

}  // namespace fedec::server
