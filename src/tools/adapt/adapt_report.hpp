// Internal: what `agronav adapt` writes for a person: the card (model.md)
// and the page (report.html) of one adaptation.
#pragma once

#include <string>
#include <vector>

#include "agronav/tools/adaptation.hpp"

namespace agronav {

// A candidate's name, of its check/ and guards/ folders: "adapted" for the
// stage's model, "blend-0.50" for a blend with the base.
std::string CandidateName(double share);

// model.md: the base, the frames, the time, the settings, every number and the decision.
void WriteAdaptCard(const AdaptOptions& options, const std::vector<std::string>& guard_names,
                    const AdaptReport& report, const std::string& path);

// report.html: the measures before / after and the check frames annotated
// by both models side by side (`annotated_*`: a check run's annotated video
// or folder; empty where that model did not run).
void WriteAdaptPage(const AdaptOptions& options, const std::vector<std::string>& guard_names,
                    const AdaptReport& report, const std::string& annotated_base,
                    const std::string& annotated_adapted, const std::string& path);

}  // namespace agronav
