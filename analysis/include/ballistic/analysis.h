// ballistic::analysis: what the responses say. Maximum-likelihood psychometric fits (Ceres) and
// their thresholds, group fits across participants, parametric bootstrap intervals, the
// likelihood-ratio comparison of two conditions, d' and rating ROCs, Table 1 and Table 2
// regressions, summaries of a study's statistics with a status instead of exceptions, the ballistic
// error metric (eq. 2-8) and plots. No global state; no I/O but the
// explicit plot writer. Depends on core and stimulus (Ceres and Eigen privately); the PNG writer
// of plots is the library ballistic::analysis_png, the only part that links OpenImageIO.
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/data_tsv.h"
#include "ballistic/analysis/detection.h"
#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/group.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/analysis/plot_png.h"
#include "ballistic/analysis/summaries.h"
