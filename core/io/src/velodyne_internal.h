#pragma once
// Shared between the Velodyne decoder and its users inside tm_io (scan assembly, pcap reader).
#include <vector>

#include "thermomap/io/velodyne.h"

namespace thermomap::detail {

// decode() plus, when marks != nullptr, one FiringMark per firing in time order.
PacketInfo decodePacket(const VelodyneDecoder& decoder, const std::uint8_t* payload, std::size_t size,
                        std::int64_t packet_stamp_ns, std::vector<LidarPoint>& out, std::vector<FiringMark>* marks);

}  // namespace thermomap::detail
