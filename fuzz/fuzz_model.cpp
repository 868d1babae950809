// Model files (YAML): parsed and validated.
#include "fuzz_input.hpp"

#include <kcgmm/core/model_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = kcgmm::fuzz::as_text(data, size);
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::parse_model(text, "fuzz.yaml"); });
  return 0;
}
