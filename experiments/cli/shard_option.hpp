// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file `--shard I/N` of `vox run` and `vox conjecture`: one CLI11 validator, one parser
/// (harness::Shard::parse). A bad value is a usage error naming the value; the program exits
/// non-zero before any work.

#include <CLI/CLI.hpp>

#include <string>

#include "sweep_dir.hpp"

namespace vox::cli {

/// Accepts exactly what harness::Shard::parse accepts.
inline const CLI::Validator& shard_validator() {
  static const CLI::Validator v(
      [](std::string& text) -> std::string {
        return harness::Shard::parse(text)
                   ? std::string()
                   : std::string(harness::Shard::kSyntax) + ", got '" + text + "'";
      },
      "I/N", "SHARD");
  return v;
}

/// Add `--shard I/N` to `app`: the validated value is stored in `shard` ({0, 1} when absent).
inline CLI::Option* add_shard_option(CLI::App& app, harness::Shard& shard,
                                     const std::string& help) {
  return app
      .add_option_function<std::string>(
          "--shard", [&shard](const std::string& text) { shard = *harness::Shard::parse(text); },
          help)
      ->check(shard_validator());
}

}  // namespace vox::cli
