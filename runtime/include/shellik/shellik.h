// Umbrella header of the shellik runtime.
#pragma once

#include "shellik/features.h"
#include "shellik/pose_set.h"
#include "shellik/rigid_fit.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "shellik/status.h"
#include "shellik/topology.h"
#include "shellik/types.h"
