// Planted: core may not include the trial loop (run/ sits above core/).
#pragma once
#include "engine/core/check.h"
#include "engine/run/trial_runner.h"
