#pragma once
// The mission's deliverables (issue 9): voxels.vdb, the merged mesh model.ply (TSDF,
// Curless & Levoy), the merged point cloud cloud.ply, summary.json and report.html.
#include <nlohmann/json.hpp>

#include "mission_context.hpp"

namespace vantage::jobs::mission {

/// Writes every output and moves the state to "done" (checkpointed).
void deliver(Context& ctx);
/// summary.json and report.html from the state: the last step of deliver(), and what
/// --resume of a mission at phase "done" writes again (a run killed, or out of disk
/// space, after the last checkpoint left them missing).
void write_summary_and_report(Context& ctx);
/// summary.json as it stands now (also for a stopped mission).
nlohmann::json summary_json(const Context& ctx);

}  // namespace vantage::jobs::mission
