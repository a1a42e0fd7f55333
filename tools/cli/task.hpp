// The task folder a command works on (--task DIR), shared by every subcommand.
#pragma once

#include <string>

#include "cli.hpp"
#include "strata/domain/world.hpp"

namespace strata::cli {

/// The task folder of a command: --task DIR (a folder holding task.json; --world DIR is an older
/// name of it), else --data D's block_assembly/, else world::default_data_dir()'s block_assembly/.
/// Throws UsageError when DIR is not a folder holding task.json.
std::string task_folder(const Args& a);

/// The loaded task of the command (task_folder's), loaded once per process: the compiled-in
/// block world when no --task, --world or --data is given; with --stages FILE, with that stage
/// list instead of task.json's (domain::with_stages). Throws world::WorldError for a bad task
/// folder or stages file.
const domain::World& task_world(const Args& a);

/// Refuses (std::runtime_error naming the catalogue) a task folder whose catalogue draws no
/// attribute as one of colour, texture and outline (world::Attribute::drawn_as), which the
/// renderer draws and perception classifies; returns the folder.
std::string perceivable_task_folder(const Args& a);

/// The options that name the task folder, for check_known lists.
inline const char* const kTaskOptions[] = {"task", "world", "data"};

}  // namespace strata::cli
