// The demo's report.html: one self-contained page a researcher opens in a browser.
// The teach and guide summaries as tables with what each number means, every figure (embedded
// as data URIs, so the page needs no network and survives being mailed), each phase's event
// log, and the world and camera files the run used.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::report {

/// One phase of the run (teach or guide).
struct ReportPhase {
  std::string title;         ///< e.g. "Teach: learning the route"
  std::string summary_json;  ///< the phase's summary file's text (teach_summary.json, …)
  /// PNG figures in the order shown; each file's name picks its caption (FigureCaption).
  std::vector<std::filesystem::path> figures;
};

struct ReportInputs {
  std::string title = "omniguide demo";
  std::string command;  ///< the command line that made the run
  std::vector<ReportPhase> phases;
  std::string world_path, world_yaml;    ///< the world file and its text
  std::string camera_path, camera_yaml;  ///< the camera file and its text
};

/// What a summary field means, with its unit ("" for a field this page does not know; the test
/// suite checks every field the missions write is known).
std::string FieldMeaning(const std::string& key);

/// What a figure shows, by its file name (e.g. "map_planned.png"; avoidance_N.png by prefix);
/// "" for an unknown name.
std::string FigureCaption(const std::string& file_name);

/// The page. Fails, naming the file, when a summary is not JSON or a figure cannot be read.
Expected<std::string> RenderHtmlReport(const ReportInputs& inputs);

}  // namespace omniguide::report
