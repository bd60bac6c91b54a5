#include "omniguide/report/html_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "omniguide/core/text_io.h"

namespace omniguide::report {
namespace {

using Json = nlohmann::json;

/// Every summary field the teach and guide missions write, with its unit and meaning. The
/// "log" field is shown as the event log, not here.
/// In the order the tables show them: the verdict, then what a reader checks first.
const std::vector<std::pair<std::string, std::string>>& Meanings() {
  static const std::vector<std::pair<std::string, std::string>> meanings = {
      {"completed",
       "whether the phase reached its end (teach: the finish hand command; guide: "
       "the taught end node)"},
      {"reason", "why the phase ended early (empty when it completed)"},
      {"distance_m", "m driven by the robot (truth)"},
      {"nodes_before_planning", "path nodes recorded while teaching (Table 5.3)"},
      {"nodes_after_planning", "path nodes left after path planning (Alg. 5.11)"},
      {"left_sidewalk",
       "whether any part of the robot left the sidewalk (truth); the target is "
       "no"},
      {"curb_contacts", "cycles with the robot's body over the curb edge (truth); target 0"},
      {"hand_retries",
       "times the simulated teacher touched LEFT + RIGHT again, the robot still driving 2 s "
       "after the last touch (the end of the lesson unread); 0 in a lockstep run"},
      {"min_curb_clearance_m", "m, the closest the robot's body came to the curb edge (truth)"},
      {"lateral_offset_p95_m",
       "m, 95th percentile of |distance to the curb − set distance| on curb stretches (teach)"},
      {"lateral_samples", "cycles in the lateral statistics (straight curb stretches)"},
      {"blind_lateral_drift_m",
       "m, the largest sideways drift on stretches driven blind (no curb; Tables 5.1–5.2)"},
      {"node_error_max_m",
       "m, the largest distance of a recorded node from where the robot truly was, with the "
       "odometer model and the curb anchor (Alg. 4.1 + curb lines)"},
      {"node_error_max_uncorrected_m", "m, the same with raw odometry (no correction)"},
      {"node_error_max_model_only_m", "m, the same with the odometer model alone (no curb anchor)"},
      {"node_error_along_route_max_m", "m, the corrected node error along the route"},
      {"node_error_across_route_max_m", "m, the corrected node error across the route"},
      {"node_guide_distance_error_max_m",
       "m, the largest error of a node's recorded distance to the guide line"},
      {"curb_anchor", "whether the curb lines anchored the odometer (teach --curb-anchor)"},
      {"curb_lines", "straight curb lines fitted and used as anchors"},
      {"anchor_readings_used", "guide-line readings the curb anchor used"},
      {"anchor_readings_rejected", "guide-line readings the anchor's gate rejected as outliers"},
      {"wall_s", "s of wall-clock time the phase took on this machine"},
      {"sim_s", "s of simulated time"},
      {"cycles", "control cycles run (5 Hz: one per camera frame)"},
      {"arrival_error_m", "m from the taught end where the robot stopped (truth)"},
      {"lateral_error_rms_m",
       "m, RMS distance from the taught path on curb stretches (truth; Alg. 6.2 with the curb "
       "as lateral reference)"},
      {"lateral_error_p95_m", "m, its 95th percentile"},
      {"blind_lateral_error_max_m", "m, the largest distance from the taught path driven blind"},
      {"start_settle_distance_m",
       "m driven before the robot first came within 5 cm of the taught path (starts off it)"},
      {"gap_middle_fraction",
       "share of the walking time the person was in the rear sonars' middle region (Alg. 6.1's "
       "target region)"},
      {"gap_max_m", "m, the largest robot–person gap (truth)"},
      {"gap_max_estimated_m", "m, the largest gap the rear sonars measured"},
      {"stop_reaction_max_s", "s, the longest the robot took to stop after the person stopped"},
      {"person_lost_events", "times the rear sonars lost the person (the robot waits)"},
      {"region_changes_per_min", "speed-sync region changes per minute (smoothness)"},
      {"region_changes_max_per_s", "most region changes within one second"},
      {"acceleration_max_mps2", "m/s², the largest acceleration commanded"},
      {"deceleration_max_mps2", "m/s², the largest deceleration commanded"},
      {"safety_stops", "stops by the safety supervisor (sonar too near, person lost, …)"},
      {"obstacles_seen", "obstacles the omni-camera measured in the path (§6.2.2)"},
      {"obstacles_avoided", "obstacles stepped around (Alg. 6.3–6.5)"},
      {"obstacle_stops", "stops by the collision monitor (front sonars)"},
      {"blocked_waits", "waits because the sidewalk was blocked all across"},
      {"min_obstacle_clearance_m", "m, the closest the robot came to an obstacle (truth)"},
      {"min_person_obstacle_clearance_m",
       "m, the closest the guided person came to an obstacle (truth)"},
      {"person_left_sidewalk", "whether the guided person left the sidewalk (truth)"},
      {"empty_frames", "frames with nothing in the sidewalk strip ahead (truth)"},
      {"empty_frames_blocking", "of those, frames the detector called blocked (false alarms)"},
      {"mat_frames", "frames with only a flat mat ahead (truth)"},
      {"mat_frames_blocking", "of those, frames the detector called blocked"},
      {"obstacles",
       "per obstacle of the world: its type and position (m), the robot's and the "
       "person's closest approach (m), and how far past it the robot was back on "
       "the taught path (m)"},
      {"pedestrians",
       "per pedestrian of the world: where it starts (m) and the closest approaches (m)"},
      // Where the run came from, last.
      {"version", "summary file format version"},
      {"world", "the world file the simulator ran"},
      {"map", "the taught map (map.json) written (teach) or followed (guide)"},
      {"seed", "the simulator's noise seed; the guide run uses the teach seed + 100"},
  };
  return meanings;
}

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += two ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

/// A value as a person reads it: numbers to 3 decimals (integers as they are), yes/no, "—"
/// for none.
std::string Value(const Json& value) {
  if (value.is_null()) return "—";
  if (value.is_boolean()) return value.get<bool>() ? "yes" : "no";
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  if (value.is_number()) {
    const double v = value.get<double>();
    return std::isfinite(v) ? fmt::format("{:.3f}", v) : "—";
  }
  if (value.is_string()) return value.get<std::string>().empty() ? "—" : value.get<std::string>();
  if (value.is_array()) {
    std::string out;
    for (const Json& item : value) out += (out.empty() ? "" : ", ") + Value(item);
    return "[" + out + "]";
  }
  return value.dump();
}

/// A list of objects (per obstacle, per pedestrian) as a table of its own.
std::string ObjectsTable(const Json& list) {
  if (list.empty()) return "none";
  std::string html = "<table class=\"inner\"><tr>";
  for (const auto& [key, unused] : list.front().items()) html += "<th>" + Escape(key) + "</th>";
  html += "</tr>";
  for (const Json& item : list) {
    html += "<tr>";
    for (const auto& [key, value] : item.items()) html += "<td>" + Escape(Value(value)) + "</td>";
    html += "</tr>";
  }
  return html + "</table>";
}

const char kStyle[] = R"(
body { font: 15px/1.45 system-ui, sans-serif; margin: 0 auto; max-width: 1180px; padding: 1em 2em;
       color: #1d2327; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #c8d0d8; padding-bottom: 0.2em;
       margin-top: 1.6em; }
code, pre { font: 13px/1.4 ui-monospace, monospace; }
pre { background: #f4f6f8; padding: 0.8em; overflow-x: auto; max-height: 28em; }
table { border-collapse: collapse; margin: 0.6em 0; }
td, th { border: 1px solid #d5dbe1; padding: 0.25em 0.6em; vertical-align: top; text-align: left; }
th { background: #eef1f4; }
td.value { font-variant-numeric: tabular-nums; white-space: nowrap; }
td.meaning { color: #4a5561; }
.verdict { display: inline-block; padding: 0.1em 0.6em; border-radius: 4px; font-weight: 600; }
.ok { background: #d9f2dd; } .stopped { background: #fde2cf; }
figure { margin: 1em 0 1.6em; } figure img { max-width: 100%; border: 1px solid #d5dbe1; }
figcaption { color: #4a5561; margin-top: 0.3em; }
.broken { color: #b00020; font-weight: 600; }
nav a { margin-right: 1em; }
)";

/// Marks every figure that failed to load, visibly, and records the counts on <body> (the
/// page test reads them; a reader sees a red note under a broken figure).
const char kScript[] = R"(
window.addEventListener('load', function () {
  var images = document.querySelectorAll('figure img');
  var broken = 0;
  images.forEach(function (img) {
    if (!(img.complete && img.naturalWidth > 0)) {
      broken += 1;
      var note = document.createElement('p');
      note.className = 'broken';
      note.textContent = 'this figure did not load: ' + img.alt;
      img.parentNode.appendChild(note);
    }
  });
  document.body.setAttribute('data-figures', String(images.length));
  document.body.setAttribute('data-figures-broken', String(broken));
  document.body.setAttribute('data-rendered', 'yes');
});
)";

/// A field's place in Meanings() (unknown fields after all known ones).
std::size_t FieldRank(const std::string& key) {
  const auto& meanings = Meanings();
  for (std::size_t i = 0; i < meanings.size(); ++i) {
    if (meanings[i].first == key) return i;
  }
  return meanings.size();
}

}  // namespace

std::string FieldMeaning(const std::string& key) {
  const std::size_t rank = FieldRank(key);
  return rank < Meanings().size() ? Meanings()[rank].second : "";
}

std::string FigureCaption(const std::string& file_name) {
  static const std::map<std::string, std::string, std::less<>> captions = {
      {"map_recorded.png",
       "The path nodes as recorded while teaching (coloured by type, Table 5.3), over where the "
       "robot truly went and the sidewalk's edges."},
      {"map_planned.png",
       "The nodes left after path planning (Alg. 5.11): what the guide follows."},
      {"map_uncorrected.png", "The nodes as raw odometry placed them: why correction is needed."},
      {"map_model_only.png", "The nodes with the odometer drift model alone (Alg. 4.1)."},
      {"map_errors.png",
       "Each node's distance from the truth along the route, with the curb anchor and with the "
       "odometer model alone; dashed: the 10 cm target."},
      {"guide_path.png", "The guided run: the taught path and where the robot truly drove."},
      {"guide_gap.png",
       "The robot–person gap over time: truth and what the rear sonars measured, with the speed "
       "regions of Alg. 6.1."},
      {"guide_speed.png", "Speeds over time: the target from speed sync, the person, the robot."},
  };
  if (const auto found = captions.find(file_name); found != captions.end()) return found->second;
  if (file_name.rfind("avoidance_", 0) == 0) {
    return "One avoidance, top-down (Alg. 6.3–6.5): the robot's and the person's tracks, the "
           "obstacle's truth and its measured near face, the avoidance points and the pass "
           "point, and the way back to the taught path.";
  }
  return "";
}

Expected<std::string> RenderHtmlReport(const ReportInputs& inputs) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + Escape(inputs.title) + "</title>\n<style>" + kStyle + "</style>\n";
  html += "<script>" + std::string(kScript) + "</script></head>\n<body>\n";
  html += "<h1>" + Escape(inputs.title) + "</h1>\n";
  if (!inputs.command.empty()) html += "<p>Made by <code>" + Escape(inputs.command) + "</code>.";
  html += " World <code>" + Escape(inputs.world_path) + "</code>, camera <code>" +
          Escape(inputs.camera_path) +
          "</code>. Units are SI (m, s) unless a row says "
          "otherwise; <em>truth</em> marks what only the simulator knows.</p>\n<nav>";
  for (std::size_t p = 0; p < inputs.phases.size(); ++p) {
    html += fmt::format("<a href=\"#phase{}\">{}</a>", p, Escape(inputs.phases[p].title));
  }
  html += "<a href=\"#inputs\">World and camera</a></nav>\n";

  for (std::size_t p = 0; p < inputs.phases.size(); ++p) {
    const ReportPhase& phase = inputs.phases[p];
    Json summary;
    try {
      summary = Json::parse(phase.summary_json);
    } catch (const Json::exception& error) {
      return Error::InvalidInput(phase.title + ": the summary is not JSON: " + error.what());
    }
    if (!summary.is_object())
      return Error::InvalidInput(phase.title + ": the summary is not an object");
    html += fmt::format("<h2 id=\"phase{}\">{}</h2>\n", p, Escape(phase.title));
    const bool completed = summary.value("completed", false);
    html += completed ? "<p><span class=\"verdict ok\">completed</span></p>\n"
                      : "<p><span class=\"verdict stopped\">stopped: " +
                            Escape(summary.value("reason", std::string("no reason given"))) +
                            "</span></p>\n";
    html += "<table><tr><th>quantity</th><th>value</th><th>what it means</th></tr>\n";
    std::vector<std::string> keys;
    for (const auto& item : summary.items()) keys.push_back(item.key());
    std::stable_sort(keys.begin(), keys.end(), [](const std::string& a, const std::string& b) {
      return FieldRank(a) < FieldRank(b);
    });
    for (const std::string& key : keys) {
      const Json& value = summary[key];
      if (key == "log") continue;
      const std::string cell =
          value.is_array() && !value.empty() && value.front().is_object()
              ? ObjectsTable(value)
              : Escape(value.is_array() && value.empty() ? "none" : Value(value));
      // A field without a meaning is marked (and the page test fails on it).
      const std::string meaning = FieldMeaning(key);
      html += "<tr><td><code>" + Escape(key) + "</code></td><td class=\"value\">" + cell +
              (meaning.empty() ? "</td><td class=\"meaning unexplained\">not explained"
                               : "</td><td class=\"meaning\">" + Escape(meaning)) +
              "</td></tr>\n";
    }
    html += "</table>\n";
    for (const std::filesystem::path& figure : phase.figures) {
      Expected<std::string> bytes = ReadFile(figure);
      if (!bytes) return bytes.error();
      const std::string name = figure.filename().string();
      const std::string caption = FigureCaption(name);
      html += "<figure><img alt=\"" + Escape(name) + "\" src=\"data:image/png;base64," +
              Base64(*bytes) + "\"><figcaption><code>" + Escape(name) + "</code>" +
              (caption.empty() ? "" : ": " + Escape(caption)) + "</figcaption></figure>\n";
    }
    html += "<h3>Event log</h3>\n<pre>";
    if (summary.contains("log") && summary["log"].is_array()) {
      for (const Json& line : summary["log"]) {
        html += Escape(line.is_string() ? line.get<std::string>() : line.dump()) + "\n";
      }
    }
    html += "</pre>\n";
  }
  html += "<h2 id=\"inputs\">World and camera</h2>\n<h3><code>" + Escape(inputs.world_path) +
          "</code></h3>\n<pre>" + Escape(inputs.world_yaml) + "</pre>\n<h3><code>" +
          Escape(inputs.camera_path) + "</code></h3>\n<pre>" + Escape(inputs.camera_yaml) +
          "</pre>\n</body></html>\n";
  return html;
}

}  // namespace omniguide::report
