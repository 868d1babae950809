// The --timing file's line of a frame (pipeline.hpp).
#include <kcgmm/pipeline/pipeline.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

namespace kcgmm {

std::string timing_json_line(std::size_t index, const std::string& name, const FrameTiming& t, double written) {
  // Milliseconds to the microsecond: the line stays short.
  auto ms = [](double seconds) { return std::round(seconds * 1e6) / 1e3; };
  nlohmann::ordered_json j;
  j["frame"] = index;
  j["source"] = name;
  j["read_start_ms"] = ms(t.read_start);
  j["decode_ms"] = ms(t.decode);
  j["segment_ms"] = ms(t.segment);
  j["carve_ms"] = ms(t.carve);
  j["write_ms"] = ms(t.write);
  j["ready_ms"] = ms(t.ready);
  j["loaded_ms"] = ms(t.loaded);
  j["written_ms"] = ms(written);
  j["track_ms"] = ms(written - t.loaded);
  j["latency_ms"] = ms(written - t.read_start);
  return j.dump();
}

}  // namespace kcgmm
