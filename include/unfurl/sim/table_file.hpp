// On-disk format of the simulation tables (docs/table-format.md). Little-endian, versioned,
// with the mesh's fingerprint and an FNV-1a 64 checksum over every byte before it; written
// atomically. A file whose magic, version, kind, fingerprint or checksum does not match is
// rejected with a message that says which.
#pragma once

#include <cstdint>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::sim {

inline constexpr uint32_t kTableFormatVersion = 1;

// Identifies the mesh and σ a table was computed for (rest positions, triangles, sigma).
uint64_t mesh_fingerprint(const ClothModel& model);

Status write_hanging_table(const std::string& path, const ClothModel& model,
                           const HangingTable& table);
Result<HangingTable> read_hanging_table(const std::string& path, const ClothModel& model);

Status write_pair_table(const std::string& path, const ClothModel& model, const PairTable& table);
Result<PairTable> read_pair_table(const std::string& path, const ClothModel& model);

}  // namespace unfurl::sim
