// libFuzzer targets for everything the program reads from users: experiment
// files, scene files and LabVIEW measurement logs. The contract under test:
// any input either parses or is refused with the input error of its parser
// (common::InputError, formats::LvmError); any other exception, a crash, a hang
// or a sanitizer report is a defect. Built by scripts/fuzz (clang, libFuzzer,
// AddressSanitizer, UndefinedBehaviorSanitizer); one binary per target,
// selected by RIG_FUZZ_TARGET at compile time.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const rigfuzz::Outcome o = rigfuzz::feed(RIG_FUZZ_TARGET, text);
  if (o == rigfuzz::Outcome::Defect) std::abort();  // the message is printed by feed()
  return 0;
}
