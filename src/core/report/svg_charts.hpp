// The report's charts as inline SVG elements (html_report.hpp).
#pragma once

#include <string>

#include "agronav/html_report.hpp"

namespace agronav::svg {

std::string Chart(const LineChart& chart);
std::string Chart(const StateTimeline& timeline);
std::string Chart(const BarChart& chart);
std::string Chart(const HeatMap& map);

}  // namespace agronav::svg
