// FuzzInput: carves a fuzzer's byte string into the few choices a target makes (mode,
// feed sizes) and the bytes it feeds on, so that one input format serves libFuzzer and
// the corpus replay driver alike.
#ifndef FEDEC_TESTS_FUZZ_FUZZ_INPUT_H_
#define FEDEC_TESTS_FUZZ_FUZZ_INPUT_H_

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace fedec::fuzz {

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size)
      : rest_(reinterpret_cast<const char*>(data), size) {}
  // The next byte (0 when exhausted).
  uint8_t Byte() {
    if (rest_.empty()) return 0;
    uint8_t b = static_cast<uint8_t>(rest_[0]);
    rest_.remove_prefix(1);
    return b;
  }
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
};

}  // namespace fedec::fuzz

#endif  // FEDEC_TESTS_FUZZ_FUZZ_INPUT_H_
