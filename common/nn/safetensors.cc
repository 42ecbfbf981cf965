#include "common/nn/safetensors.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "nlohmann/json.hpp"

namespace fedec::nn {
namespace {

using nlohmann::json;

constexpr std::string_view kNumBatchesTracked = "num_batches_tracked";

int64_t DtypeSize(const std::string& dtype) {
  static const std::unordered_map<std::string, int64_t> kSizes = {
      {"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8}, {"I32", 4},
      {"I16", 2}, {"I8", 1},  {"U8", 1},  {"BOOL", 1}, {"U16", 2}, {"U32", 4}, {"U64", 8}};
  auto it = kSizes.find(dtype);
  return it == kSizes.end() ? -1 : it->second;
}

Status Invalid(const std::string& what) {
  return Status(StatusCode::kInvalidArgument, "safetensors: " + what);
}

uint64_t ReadU64Le(std::string_view b) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(b[static_cast<size_t>(i)]);
  return v;
}

void AppendU64Le(uint64_t v, std::string* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// Parses one header entry; `begin`/`end` receive its offsets.
Status ParseEntry(const std::string& name, const json& value, SafetensorsEntry* entry,
                  uint64_t* begin, uint64_t* end) {
  if (!value.is_object()) return Invalid("entry '" + name + "' is not an object");
  auto dtype = value.find("dtype");
  auto shape = value.find("shape");
  auto offsets = value.find("data_offsets");
  if (dtype == value.end() || !dtype->is_string()) {
    return Invalid("entry '" + name + "' has no dtype string");
  }
  entry->name = name;
  entry->dtype = dtype->get<std::string>();
  const int64_t elem_size = DtypeSize(entry->dtype);
  if (elem_size < 0) return Invalid("entry '" + name + "' has unknown dtype " + entry->dtype);
  if (shape == value.end() || !shape->is_array()) {
    return Invalid("entry '" + name + "' has no shape array");
  }
  uint64_t elements = 1;
  for (const json& d : *shape) {
    if (!d.is_number_unsigned()) {
      return Invalid("entry '" + name + "' has shape " + shape->dump() +
                     " with a dimension that is not a non-negative integer");
    }
    const uint64_t dim = d.get<uint64_t>();
    if (dim != 0 && elements > (std::numeric_limits<uint64_t>::max() / 16) / dim) {
      return Invalid("entry '" + name + "' shape " + shape->dump() + " overflows");
    }
    elements *= dim;
    entry->shape.push_back(static_cast<int64_t>(dim));
  }
  if (offsets == value.end() || !offsets->is_array() || offsets->size() != 2 ||
      !(*offsets)[0].is_number_unsigned() || !(*offsets)[1].is_number_unsigned()) {
    return Invalid("entry '" + name + "' has no data_offsets [begin, end]");
  }
  *begin = (*offsets)[0].get<uint64_t>();
  *end = (*offsets)[1].get<uint64_t>();
  if (*begin > *end) return Invalid("entry '" + name + "' has offsets " + offsets->dump());
  if (*end - *begin != elements * static_cast<uint64_t>(elem_size)) {
    return Invalid("entry '" + name + "' has " + std::to_string(*end - *begin) +
                   " bytes for shape " + shape->dump() + " of " + entry->dtype);
  }
  return OkStatus();
}

// Puts `entries` (with their byte ranges in the data buffer) in buffer order, checking
// that they tile the buffer of `buffer_bytes`: no gap, no overlap, nothing past the end.
Status SortAndCheckTiling(std::vector<SafetensorsEntry>& entries,
                          const std::vector<std::pair<uint64_t, uint64_t>>& ranges,
                          uint64_t buffer_bytes) {
  std::vector<size_t> order(entries.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ranges[a] < ranges[b]; });
  uint64_t expected = 0;
  std::vector<SafetensorsEntry> sorted;
  for (size_t i : order) {
    if (ranges[i].first != expected) {
      return Invalid("entry '" + entries[i].name + "' starts at " +
                     std::to_string(ranges[i].first) + ", expected " + std::to_string(expected) +
                     " (tensors must tile the buffer)");
    }
    expected = ranges[i].second;
    sorted.push_back(std::move(entries[i]));
  }
  if (expected != buffer_bytes) {
    return Invalid("tensors cover " + std::to_string(expected) + " of " +
                   std::to_string(buffer_bytes) + " data bytes");
  }
  entries = std::move(sorted);
  return OkStatus();
}

}  // namespace

StatusOr<SafetensorsFile> ParseSafetensors(std::string_view file) {
  if (file.size() < 8) {
    return Invalid("file of " + std::to_string(file.size()) + " bytes has no header length");
  }
  const uint64_t header_len = ReadU64Le(file.substr(0, 8));
  if (header_len > kMaxSafetensorsHeaderBytes || header_len > file.size() - 8) {
    return Invalid("header length " + std::to_string(header_len) + " exceeds the file (" +
                   std::to_string(file.size()) + " bytes) or the cap");
  }
  const std::string_view buffer = file.substr(8 + header_len);
  json header;
  try {
    header = json::parse(file.substr(8, header_len));
  } catch (const json::exception& e) {
    return Invalid(std::string("header is not JSON: ") + e.what());
  }
  if (!header.is_object()) return Invalid("header is not a JSON object");
  SafetensorsFile out;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (const auto& [name, value] : header.items()) {
    if (name == "__metadata__") {
      if (!value.is_object()) return Invalid("__metadata__ is not an object");
      for (const auto& [k, v] : value.items()) {
        if (!v.is_string()) return Invalid("__metadata__ value of '" + k + "' is not a string");
        out.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    SafetensorsEntry entry;
    uint64_t begin = 0, end = 0;
    Status s = ParseEntry(name, value, &entry, &begin, &end);
    if (!s.ok()) return s;
    if (end > buffer.size()) {
      return Invalid("entry '" + name + "' ends at " + std::to_string(end) +
                     " beyond the data buffer of " + std::to_string(buffer.size()) + " bytes");
    }
    entry.bytes = buffer.substr(begin, end - begin);
    ranges.push_back({begin, end});
    out.entries.push_back(std::move(entry));
  }
  RETURN_IF_ERROR(SortAndCheckTiling(out.entries, ranges, buffer.size()));
  return out;
}

std::vector<float> SafetensorsFloats(const SafetensorsEntry& entry) {
  CHECK_EQ(entry.dtype, "F32");
  std::vector<float> v(entry.bytes.size() / 4);
  std::memcpy(v.data(), entry.bytes.data(), v.size() * 4);  // Little-endian host.
  return v;
}

std::string WriteSafetensors(const tensor::ModelState& state,
                             const std::map<std::string, std::string>& metadata) {
  json header = json::object();
  uint64_t offset = 0;
  std::vector<std::pair<const tensor::NamedTensor*, std::string>> order;
  for (const tensor::NamedTensor& t : state.tensors) {
    const uint64_t bytes = static_cast<uint64_t>(t.values.size()) * 4;
    header[t.name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
    order.push_back({&t, ""});
    const std::string suffix = "running_var";
    if (t.name.size() >= suffix.size() &&
        t.name.compare(t.name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const std::string nbt =
          t.name.substr(0, t.name.size() - suffix.size()) + std::string(kNumBatchesTracked);
      header[nbt] = {{"dtype", "I64"}, {"shape", json::array()}, {"data_offsets", {offset, offset + 8}}};
      offset += 8;
      order.push_back({nullptr, nbt});
    }
  }
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::string text = header.dump();
  while (text.size() % 8 != 0) text.push_back(' ');
  std::string out;
  out.reserve(8 + text.size() + offset);
  AppendU64Le(text.size(), &out);
  out += text;
  for (const auto& [t, nbt] : order) {
    if (t == nullptr) {
      AppendU64Le(0, &out);
    } else {
      out.append(reinterpret_cast<const char*>(t->values.data()), t->values.size() * 4);
    }
  }
  return out;
}

Status ImportSafetensors(std::string_view file, tensor::ModelState* state) {
  StatusOr<SafetensorsFile> parsed = ParseSafetensors(file);
  if (!parsed.ok()) return parsed.status();
  std::unordered_map<std::string, const SafetensorsEntry*> by_name;
  for (const SafetensorsEntry& e : parsed->entries) {
    const bool nbt = e.name.size() >= kNumBatchesTracked.size() &&
                     e.name.compare(e.name.size() - kNumBatchesTracked.size(),
                                    kNumBatchesTracked.size(), kNumBatchesTracked) == 0;
    if (nbt) continue;
    if (state->Find(e.name) == nullptr) {
      return Invalid("tensor '" + e.name + "' is not in the model");
    }
    by_name[e.name] = &e;
  }
  std::vector<std::vector<float>> values;
  for (const tensor::NamedTensor& t : state->tensors) {
    auto it = by_name.find(t.name);
    if (it == by_name.end()) return Invalid("tensor '" + t.name + "' is missing");
    const SafetensorsEntry& e = *it->second;
    if (e.dtype != "F32") return Invalid("tensor '" + t.name + "' is " + e.dtype + ", not F32");
    if (e.shape != t.shape) {
      return Invalid("tensor '" + t.name + "' has shape " + tensor::ShapeToString(e.shape) +
                     ", the model expects " + tensor::ShapeToString(t.shape));
    }
    values.push_back(SafetensorsFloats(e));
  }
  for (size_t i = 0; i < values.size(); ++i) state->tensors[i].values = std::move(values[i]);
  return OkStatus();
}

}  // namespace fedec::nn
