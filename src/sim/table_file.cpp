#include "unfurl/sim/table_file.hpp"

#include <cstring>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::sim {
namespace {

constexpr char kMagic[8] = {'U', 'N', 'F', 'U', 'R', 'L', 'T', 'B'};
enum class Kind : uint32_t { hanging = 1, pairs = 2 };

uint64_t fnv1a(const void* data, size_t size, uint64_t hash = 1469598103934665603ull) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <class T>
  void put_array(const T* values, size_t count) {
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(T));
  }
  std::string finish() {
    put(fnv1a(bytes_.data(), bytes_.size()));
    return std::move(bytes_);
  }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::string path) : bytes_(bytes), path_(std::move(path)) {}
  template <class T>
  bool get(T& value) {
    if (offset_ + sizeof(T) > bytes_.size()) return false;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  template <class T>
  bool get_array(T* values, size_t count) {
    if (count > (bytes_.size() - offset_) / sizeof(T)) return false;
    std::memcpy(values, bytes_.data() + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return true;
  }
  size_t remaining() const { return bytes_.size() - offset_; }
  Error error(const std::string& what) const { return Error{cat(path_, ": ", what)}; }

 private:
  const std::string& bytes_;
  std::string path_;
  size_t offset_ = 0;
};

void put_header(Writer& w, Kind kind, const ClothModel& model) {
  w.put_array(kMagic, sizeof kMagic);
  w.put(kTableFormatVersion);
  w.put(static_cast<uint32_t>(kind));
  w.put(static_cast<uint32_t>(model.vertex_count()));
  w.put(static_cast<uint32_t>(model.triangle_count()));
  w.put(model.sigma());
  w.put(mesh_fingerprint(model));
}

// Checks checksum, magic, version, kind and fingerprint; leaves the reader after the header.
Status check_header(const std::string& bytes, Reader& r, Kind kind, const ClothModel& model) {
  if (bytes.size() < sizeof kMagic + 8) return r.error("too short to be an unfurl table");
  char magic[8];
  r.get_array(magic, 8);
  if (std::memcmp(magic, kMagic, 8) != 0) return r.error("not an unfurl table (bad magic)");
  uint64_t stored_sum;
  std::memcpy(&stored_sum, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a(bytes.data(), bytes.size() - 8) != stored_sum) {
    return r.error("checksum mismatch: the file is corrupt or truncated");
  }
  uint32_t version, stored_kind, vertices, triangles;
  double sigma;
  uint64_t fingerprint;
  if (!r.get(version) || !r.get(stored_kind) || !r.get(vertices) || !r.get(triangles) ||
      !r.get(sigma) || !r.get(fingerprint)) {
    return r.error("truncated header");
  }
  if (version != kTableFormatVersion) {
    return r.error(cat("format version ", version, ", this build reads version ",
                       kTableFormatVersion, "; recompute the table"));
  }
  if (stored_kind != static_cast<uint32_t>(kind)) {
    return r.error(cat("table kind ", stored_kind, ", expected ", static_cast<uint32_t>(kind)));
  }
  if (fingerprint != mesh_fingerprint(model)) {
    return r.error(cat("computed for another mesh or sigma (", vertices, " vertices, ", triangles,
                       " triangles, sigma ", sigma, "); recompute the table"));
  }
  return {};
}

}  // namespace

uint64_t mesh_fingerprint(const ClothModel& model) {
  uint64_t hash = fnv1a(model.rest_m().data(), sizeof(double) * model.rest_m().size());
  hash =
      fnv1a(model.triangles().data(), sizeof(std::array<int, 3>) * model.triangles().size(), hash);
  const double sigma = model.sigma();
  return fnv1a(&sigma, sizeof sigma, hash);
}

Status write_hanging_table(const std::string& path, const ClothModel& model,
                           const HangingTable& table) {
  Writer w;
  put_header(w, Kind::hanging, model);
  w.put_array(table.status.data(), table.status.size());
  w.put_array(table.height_m.data(), table.height_m.size());
  w.put_array(table.depth_m.data(), table.depth_m.size());
  return write_file_atomic(path, w.finish());
}

Result<HangingTable> read_hanging_table(const std::string& path, const ClothModel& model) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  Reader r(*bytes, path);
  if (auto status = check_header(*bytes, r, Kind::hanging, model); !status) return status.error();
  HangingTable table;
  const int n = model.vertex_count();
  table.vertex_count = n;
  table.status.resize(n);
  table.height_m.resize(n);
  table.depth_m.resize(size_t(n) * n);
  if (!r.get_array(table.status.data(), n) || !r.get_array(table.height_m.data(), n) ||
      !r.get_array(table.depth_m.data(), table.depth_m.size()) || r.remaining() != 8) {
    return r.error("payload size does not match the header");
  }
  return table;
}

Status write_pair_table(const std::string& path, const ClothModel& model, const PairTable& table) {
  Writer w;
  put_header(w, Kind::pairs, model);
  w.put(static_cast<uint32_t>(table.shard_index));
  w.put(static_cast<uint32_t>(table.shard_count));
  w.put(static_cast<uint64_t>(table.records.size()));
  const size_t floats = 3 * size_t(model.vertex_count());
  for (const auto& rec : table.records) {
    w.put(static_cast<uint32_t>(rec.first));
    w.put(static_cast<uint32_t>(rec.second));
    w.put(rec.separation_m);
    w.put(static_cast<uint8_t>(rec.status));
    w.put(static_cast<uint8_t>(rec.positions_m.empty() ? 0 : 1));
    if (!rec.positions_m.empty()) w.put_array(rec.positions_m.data(), floats);
  }
  return write_file_atomic(path, w.finish());
}

Result<PairTable> read_pair_table(const std::string& path, const ClothModel& model) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  Reader r(*bytes, path);
  if (auto status = check_header(*bytes, r, Kind::pairs, model); !status) return status.error();
  PairTable table;
  table.vertex_count = model.vertex_count();
  uint32_t shard_index, shard_count;
  uint64_t count;
  if (!r.get(shard_index) || !r.get(shard_count) || !r.get(count)) {
    return r.error("truncated pair header");
  }
  table.shard_index = static_cast<int>(shard_index);
  table.shard_count = static_cast<int>(shard_count);
  const size_t floats = 3 * size_t(model.vertex_count());
  for (uint64_t k = 0; k < count; ++k) {
    PairRecord rec;
    uint32_t first, second;
    uint8_t status, has_positions;
    if (!r.get(first) || !r.get(second) || !r.get(rec.separation_m) || !r.get(status) ||
        !r.get(has_positions)) {
      return r.error(cat("record ", k, " is truncated"));
    }
    if (first >= second || second >= uint32_t(model.vertex_count()) ||
        status > static_cast<uint8_t>(SolveStatus::invalid_input)) {
      return r.error(
          cat("record ", k, ": bad pair (", first, ", ", second, ") or status ", int(status)));
    }
    rec.first = static_cast<int>(first);
    rec.second = static_cast<int>(second);
    rec.status = static_cast<SolveStatus>(status);
    if (has_positions) {
      rec.positions_m.resize(floats);
      if (!r.get_array(rec.positions_m.data(), floats)) {
        return r.error(cat("record ", k, ": positions truncated"));
      }
    }
    table.records.push_back(std::move(rec));
  }
  if (r.remaining() != 8) return r.error("trailing bytes after the last record");
  return table;
}

}  // namespace unfurl::sim
