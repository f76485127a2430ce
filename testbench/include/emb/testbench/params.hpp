#pragma once
// The bench works on a brake's parameters as the params library reads them; these names are the
// bench's vocabulary for them.
#include "emb/params/brake_params.hpp"
#include "emb/params/json_reader.hpp"

namespace emb::testbench {

using params::applyOverrides;
using params::BrakeParams;
using params::escapeControl;
using params::InputError;
using params::kMaxJsonFileBytes;
using params::loadNamedParams;
using params::loadParamFile;
using params::ObjectReader;
using params::paramsDir;
using params::parseJsonText;
using params::readJsonFile;
using params::toJson;

}  // namespace emb::testbench
