// ballistic::staircase: adaptive controllers that pick the next level. Levitt transformed up-down
// staircases with their step rules and termination, QUEST+ over a parameter grid, one Controller
// type for either, seeded interleaving with put-back, JSON state and replay, and the simulated
// observers that answer them headless. A pure library: no global state, no I/O. Depends on core.
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/staircase/controller.h"
#include "ballistic/staircase/interleave.h"
#include "ballistic/staircase/observer.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/simulation.h"
#include "ballistic/staircase/staircase.h"
