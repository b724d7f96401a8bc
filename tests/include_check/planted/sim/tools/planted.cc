// Planted: only sim/arm/ may reach the model's internals.
#include "sim/arm/fetch_arm.h"
#include "sim/arm/internal/fetch_model.h"
