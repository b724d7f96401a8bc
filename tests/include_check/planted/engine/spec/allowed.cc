// Allowed: spec/ may include core/ and toml++.
#include <toml++/toml.hpp>

#include "engine/core/check.h"
#include "engine/spec/spec.h"
