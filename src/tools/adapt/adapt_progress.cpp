#include "tools/adapt/adapt_progress.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace {
using nlohmann::json;

json MeasuresJson(const AdaptMeasures& m) {
  return {{"frames", m.frames},
          {"lane_frames", m.lane_frames},
          {"stop_frames", m.stop_frames},
          {"heading_change_p95_deg", m.heading_change_p95_deg},
          {"mirror_frames", m.mirror_frames},
          {"mirror_offset_p50", m.mirror_offset_p50},
          {"mirror_heading_p50_deg", m.mirror_heading_p50_deg},
          {"guard_scores", m.guard_scores}};
}

AdaptMeasures MeasuresFrom(const json& j) {
  AdaptMeasures m;
  m.frames = j.at("frames").get<long long>();
  m.lane_frames = j.at("lane_frames").get<long long>();
  m.stop_frames = j.at("stop_frames").get<long long>();
  m.heading_change_p95_deg = j.at("heading_change_p95_deg").get<double>();
  m.mirror_frames = j.at("mirror_frames").get<long long>();
  m.mirror_offset_p50 = j.at("mirror_offset_p50").get<double>();
  m.mirror_heading_p50_deg = j.at("mirror_heading_p50_deg").get<double>();
  m.guard_scores = j.at("guard_scores").get<std::vector<double>>();
  return m;
}

json RoundJson(const AdaptRoundProgress& p) {
  const RowPseudoLabelReport& l = p.round.pseudo;
  return {{"labelled", p.labelled},
          {"finished", p.finished},
          {"pseudo",
           {{"frames", l.frames},
            {"kept", l.kept},
            {"rows_seen", l.rows_seen},
            {"rows_filled", l.rows_filled},
            {"records", l.records},
            {"contact_sheet", l.contact_sheet}}},
          {"trained", p.round.trained},
          {"iterations", p.round.iterations},
          {"train_seconds", p.round.train_seconds}};
}

AdaptRoundProgress RoundFrom(const json& j) {
  AdaptRoundProgress p;
  p.labelled = j.at("labelled").get<bool>();
  p.finished = j.at("finished").get<bool>();
  const json& l = j.at("pseudo");
  p.round.pseudo.frames = l.at("frames").get<int>();
  p.round.pseudo.kept = l.at("kept").get<int>();
  p.round.pseudo.rows_seen = l.at("rows_seen").get<int>();
  p.round.pseudo.rows_filled = l.at("rows_filled").get<int>();
  p.round.pseudo.records = l.at("records").get<std::string>();
  p.round.pseudo.contact_sheet = l.at("contact_sheet").get<std::string>();
  p.round.trained = j.at("trained").get<bool>();
  p.round.iterations = j.at("iterations").get<int>();
  p.round.train_seconds = j.at("train_seconds").get<double>();
  return p;
}

}  // namespace

AdaptProgress ReadAdaptProgress(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read");
  try {
    const json j = json::parse(in);
    AdaptProgress p;
    p.base_model = j.at("base_model").get<std::string>();
    p.input = j.at("input").get<std::string>();
    if (j.contains("base")) p.base = MeasuresFrom(j.at("base"));
    p.annotated_base = j.at("annotated_base").get<std::string>();
    for (const json& r : j.at("rounds")) p.rounds.push_back(RoundFrom(r));
    return p;
  } catch (const json::exception& e) {
    throw InputError(path + ": not an adaptation's progress (" + e.what() + "); start again in another output");
  }
}

void WriteAdaptProgress(const AdaptProgress& p, const std::string& path) {
  json j = {{"base_model", p.base_model}, {"input", p.input}, {"annotated_base", p.annotated_base}};
  if (p.base) j["base"] = MeasuresJson(*p.base);
  j["rounds"] = json::array();
  for (const AdaptRoundProgress& r : p.rounds) j["rounds"].push_back(RoundJson(r));
  WriteTextAtomic(path, j.dump(2) + "\n");
}

}  // namespace agronav
