// ballistic::experiment: the wiring. Study configs (TOML) checked by file, line and key, the trial
// loop and its sessions, simulated and human responders, reports, design checks over simulated
// studies, and the `ballistic` program's subcommands. It computes nothing the libraries below it own. Depends on every module.
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/experiment/commands.h"
#include "ballistic/experiment/condition_data.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/design_check.h"
#include "ballistic/experiment/engine.h"
#include "ballistic/experiment/participant_texts.h"
#include "ballistic/experiment/report.h"
#include "ballistic/experiment/session.h"
