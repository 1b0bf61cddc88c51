#pragma once
// Keys of the [catalyst] section: which in-situ pipelines a run drives and how often.
// They live in the core schema so that every case validates the same way, whether or
// not this build has the Catalyst adaptor.
#include <string>
#include <vector>

#include "case/schema.hpp"

namespace demvof {

/// The pipelines shipped in catalyst/pipelines/ (file NAME.py each).
const std::vector<std::string>& builtin_pipelines();

void register_catalyst_keys(Schema& schema);

}  // namespace demvof
