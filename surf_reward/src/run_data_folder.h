// An in-process run folder's data log (<run>/data/, written by surf_run --record-data; surf/loop/run_data_log.h)
// read into the RecordedRuns the bag reader fills, so export_dataset and train_offline treat it as a bag. What a
// bag has and the log has not: message times (shown / answered / model times are 0) and teachers other than the
// run's scripted one (teacher_kind scripted, teacher_id = the config's feedback.teacher).
#pragma once

#include <string>

#include "bag_dataset.h"
#include "recorded_run.h"

namespace surf_reward {

// True when `run_folder` holds data/run.log.
bool has_run_data_log(const std::string& run_folder);

// Reads <run_folder>/data/config.yaml and data/run.log (options.keep_states: the transitions' states, when the
// log has them). Segments are rebuilt from the logged episodes. Throws std::runtime_error naming the file for a
// missing or damaged log (a torn last record included), a configuration that does not parse, dimensions other
// than the task's, a query whose segment is not in a logged episode, or an answer to an unknown query.
RecordedRuns read_run_data_folder(const std::string& run_folder, const BagDatasetOptions& options = {});

}  // namespace surf_reward
