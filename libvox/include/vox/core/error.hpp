// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file Typed exceptions thrown at the library's API boundary. The library never exits or
/// aborts; `main` catches `vox::Error`, prints its message on one line and returns non-zero.

#include <stdexcept>
#include <string>

namespace vox {

/// Base of every libvox exception. `what()` is one line naming the offending file or value.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input that is well-formed but unusable: open or self-intersecting mesh, NaN coordinates,
/// overlapping objects, a camera inside an object, an impossible option value.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be opened, read, parsed or written.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace vox

/// Internal invariant check, always on (cheap checks only; never used for input validation).
#define VOX_ASSERT(cond)                                                                  \
  do {                                                                                    \
    if (!(cond))                                                                          \
      throw ::vox::Error(std::string("internal error: assertion failed: " #cond " at ") + \
                         __FILE__ + ":" + std::to_string(__LINE__));                      \
  } while (0)
