// ballistic::core: what every module shares and no module owns. The psychometric families and
// tasks with their one formula, the trial vocabulary (kinds, render modes), the normal
// distribution, portable random draws and seed derivation, physical constants and the paper's
// defaults, the paper's Table 1 conditions, enum name tables, the FNV-1a hash, atomic file
// writes and reads with limits. It depends on the standard library alone.
//
// The namespace scheme, the same in every module: module M's public names live in
// ballistic::M and its headers in ballistic/M/, its umbrella header is ballistic/M.h (this
// page for core), and what is private to a module stays in its src/ folder, in an anonymous
// namespace or in ballistic::M::detail. Modules, bottom to top: core; stimulus, staircase,
// logging; analysis; display; experiment (the program). A module uses only modules below it.
#pragma once

#include "ballistic/core/atomic_file.h"
#include "ballistic/core/constants.h"
#include "ballistic/core/file_read.h"
#include "ballistic/core/hash.h"
#include "ballistic/core/names.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/numbers.h"
#include "ballistic/core/paper.h"
#include "ballistic/core/psychometric.h"
#include "ballistic/core/random.h"
#include "ballistic/core/trial.h"
