// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target; VOX_FUZZ_TARGET names the reader (see fuzz_entry.hpp).
#include "fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vox::fuzz::run_one(VOX_FUZZ_TARGET, data, size);
  return 0;
}
