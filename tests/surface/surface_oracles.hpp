// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Moved to tests/support/surface_oracles.hpp; this forwarder stays only until every suite
// includes "support/surface_oracles.hpp" (then delete it).
#include "support/surface_oracles.hpp"
